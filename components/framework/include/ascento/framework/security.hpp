// DDS Security for a process's participant: Fast DDS's built-in plugins (PKI-DH
// authentication, Access-Permissions, AES-GCM-GMAC crypto) configured from a folder that
// `ascento security init` wrote (orchestration/launcher/README.md, "Security"):
//
//   DIR/ca.pem                          identity and permissions CA certificate
//   DIR/governance.p7s                  the domain's governance, signed by the CA
//   DIR/identities/NAME/cert.pem        the identity's certificate (CN=NAME), signed by the CA
//   DIR/identities/NAME/key.pem         its private key
//   DIR/identities/NAME/permissions.p7s what NAME may publish and subscribe, signed by the CA
//   DIR/crl.pem                         revoked certificates (optional)
//
// The folder comes from $ASCENTO_SECURITY_DIR (the launcher sets it for every process of a
// deployment with `security: DIR`), the identity from $ASCENTO_SECURITY_IDENTITY, else the
// launcher's $ASCENTO_PROCESS_NAME, else the process name.
#pragma once

#include <optional>
#include <string>

namespace eprosima::fastdds::dds {
class DomainParticipantQos;
}

namespace ascento::fw {

struct SecurityFiles {
  std::string identity;
  std::string ca, governance, certificate, private_key, permissions;
  std::string crl;  // "" without DIR/crl.pem
};

// The files of `identity` in `dir`. Throws std::runtime_error naming the first missing or
// unreadable file and the command that makes it.
SecurityFiles security_files(const std::string& dir, const std::string& identity);

// The folder and identity the environment asks for (nullopt: security off), with `fallback`
// as the identity when neither variable names one.
std::optional<SecurityFiles> security_from_environment(const std::string& fallback_identity);

// Sets the participant properties that turn the plugins on with these files.
void apply_security(eprosima::fastdds::dds::DomainParticipantQos& qos, const SecurityFiles& f);

}  // namespace ascento::fw
