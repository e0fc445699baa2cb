#include "ascento/framework/security.hpp"

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace ascento::fw {

namespace {

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

std::string checked(const std::filesystem::path& p, const std::string& identity) {
  std::ifstream in(p);
  if (!in) {
    throw std::runtime_error("DDS Security: " + p.string() + ": missing or unreadable (identity '" +
                             identity + "'; `ascento security init` writes it)");
  }
  return "file://" + std::filesystem::absolute(p).string();
}

}  // namespace

SecurityFiles security_files(const std::string& dir, const std::string& identity) {
  if (identity.empty() || identity.find('/') != std::string::npos || identity[0] == '.')
    throw std::runtime_error("DDS Security: identity '" + identity + "' is not a plain name");
  const std::filesystem::path d(dir), id = d / "identities" / identity;
  SecurityFiles f;
  f.identity = identity;
  f.ca = checked(d / "ca.pem", identity);
  f.governance = checked(d / "governance.p7s", identity);
  f.certificate = checked(id / "cert.pem", identity);
  f.private_key = checked(id / "key.pem", identity);
  f.permissions = checked(id / "permissions.p7s", identity);
  if (std::filesystem::exists(d / "crl.pem")) f.crl = checked(d / "crl.pem", identity);
  return f;
}

std::optional<SecurityFiles> security_from_environment(const std::string& fallback_identity) {
  const std::string dir = env("ASCENTO_SECURITY_DIR");
  if (dir.empty()) return std::nullopt;
  std::string identity = env("ASCENTO_SECURITY_IDENTITY");
  if (identity.empty()) identity = env("ASCENTO_PROCESS_NAME");
  if (identity.empty()) identity = fallback_identity;
  return security_files(dir, identity);
}

void apply_security(eprosima::fastdds::dds::DomainParticipantQos& qos, const SecurityFiles& f) {
  auto& p = qos.properties().properties();
  auto set = [&](const char* name, const std::string& value) { p.emplace_back(name, value); };
  set("dds.sec.auth.plugin", "builtin.PKI-DH");
  set("dds.sec.auth.builtin.PKI-DH.identity_ca", f.ca);
  set("dds.sec.auth.builtin.PKI-DH.identity_certificate", f.certificate);
  set("dds.sec.auth.builtin.PKI-DH.private_key", f.private_key);
  if (!f.crl.empty()) set("dds.sec.auth.builtin.PKI-DH.identity_crl", f.crl);
  set("dds.sec.access.plugin", "builtin.Access-Permissions");
  set("dds.sec.access.builtin.Access-Permissions.permissions_ca", f.ca);
  set("dds.sec.access.builtin.Access-Permissions.governance", f.governance);
  set("dds.sec.access.builtin.Access-Permissions.permissions", f.permissions);
  set("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

}  // namespace ascento::fw
