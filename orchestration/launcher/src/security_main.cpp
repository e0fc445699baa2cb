// `ascento security`: the DDS Security files of a deployment (components/framework/include/
// ascento/framework/security.hpp says where each goes), made with openssl.
//
//   ascento security init DIR --deployment FILE... [--identity NAME]... [--days N]
//                          [--data-protection encrypt|none]
//   ascento security revoke DIR NAME
//
// init: a CA (kept in DIR/ca/, once), then one identity per process of every deployment, with
// permissions to publish and subscribe exactly what that process's nodes declare (`--describe`,
// as `ascento graph` draws them), plus `operator` (publishes operator_command, jump_params and
// goal; reads everything), `observer` (reads everything) and `launcher` (heartbeats), and any
// `--identity NAME` (publishes and reads everything: for tools and benchmarks on a bench); the
// governance: no unauthenticated participant, discovery encrypted, every topic
// access-controlled, commands encrypted and signed, every other topic encrypted (or, with
// --data-protection none, access-controlled only). revoke: the identity's certificate into the CRL
// every participant loads (DIR/crl.pem); processes started after it refuse that identity.
#include <sys/stat.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "ascento/framework/cli.hpp"
#include "ascento/framework/manifest.hpp"
#include "ascento/framework/process.hpp"
#include "ascento/launch/deployment.hpp"
#include "ascento/launch/graph.hpp"

namespace {

namespace fs = std::filesystem;
namespace process = ascento::process;
using namespace ascento::launch;

// The topics whose data is always encrypted and whose submessages are signed (operator inputs
// and motor commands). Every other topic's data is encrypted too unless --data-protection none
// (Fast DDS 2.9.1's SIGN data protection fails at every receiver: "Error decoding encoded
// payload"). README.md, "Security", gives the latency of each choice.
const std::set<std::string> kEncrypted = {"operator_command", "jump_params", "goal",
                                          "actuator_command"};
const std::set<std::string> kOperatorWrites = {"operator_command", "jump_params", "goal"};

void usage() {
  std::cout
      << R"(usage: ascento security init DIR --deployment FILE... [--identity NAME]... [--days N]
                             [--data-protection encrypt|none]
       ascento security revoke DIR NAME
DDS Security (authentication, access control, encryption) for deployments: init writes a CA,
one identity per process with permissions to publish and subscribe what its nodes declare, the
identities operator, observer and launcher, and the governance; revoke puts an identity's
certificate into the revocation list. A deployment with `security: DIR` runs every process
with its identity.

  --deployment FILE        a deployment whose processes get identities (repeatable)
  --identity NAME          an identity that may publish and read every topic (tools and
                           benchmarks on a bench; repeatable)
  --data-protection KIND   encrypt (default) or none: the data of every topic but the commands
                           (operator_command, jump_params, goal, actuator_command: always
                           encrypted)
  --days N                 validity of the certificates and permissions (default 365)
)";
}

// Runs openssl with `args`; throws with its output on failure.
void openssl(const std::vector<std::string>& args, const fs::path& log) {
  process::SpawnSpec s;
  s.argv = {"/usr/bin/openssl"};
  s.argv.insert(s.argv.end(), args.begin(), args.end());
  s.out = process::Stream::file(log.string());
  s.err_to_out = true;
  s.stdin_null = true;
  const auto p = process::spawn(s);
  if (!p.started()) throw std::runtime_error("cannot run openssl: " + p.error);
  const auto code = process::wait_for_exit(p.pid, 60);
  if (!code || *code != 0) {
    std::string cmd = "openssl";
    for (const auto& a : args) cmd += " " + a;
    throw std::runtime_error(cmd + " failed:\n" + process::read_text_file(log.string()));
  }
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream out(p);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + p.string());
}

std::string iso_utc(std::chrono::system_clock::time_point t) {
  const std::time_t s = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%S", &tm);
  return b;
}

struct Identity {
  std::set<std::string> publish, subscribe;  // DDS topic names or patterns
};

// The subject of an identity's certificate request.
std::string subject_of(const std::string& name) { return "/C=CH/O=Ascento/CN=" + name; }

// The subject of a certificate as Fast DDS compares it with a grant's subject_name (RFC 2253,
// the order the CA wrote it in).
std::string rfc2253_subject(const fs::path& cert, const fs::path& out) {
  openssl({"x509", "-in", cert.string(), "-noout", "-subject", "-nameopt", "RFC2253"}, out);
  std::string s = process::read_text_file(out.string());
  if (s.rfind("subject=", 0) == 0) s = s.substr(8);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  if (s.empty()) throw std::runtime_error("no subject in " + cert.string());
  return s;
}

std::string topics_xml(const std::set<std::string>& topics) {
  std::string s;
  for (const auto& t : topics) s += "            <topic>" + t + "</topic>\n";
  return s;
}

std::string permissions_xml(const std::string& name, const std::string& subject, const Identity& id,
                            int days) {
  const auto now = std::chrono::system_clock::now();
  std::string s =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
      "xsi:noNamespaceSchemaLocation=\"omg_shared_ca_permissions.xsd\">\n"
      "  <permissions>\n"
      "    <grant name=\"" +
      name +
      "\">\n"
      "      <subject_name>" +
      subject +
      "</subject_name>\n"
      "      <validity>\n"
      "        <not_before>" +
      iso_utc(now - std::chrono::hours(1)) +
      "</not_before>\n"
      "        <not_after>" +
      iso_utc(now + std::chrono::hours(24) * days) +
      "</not_after>\n"
      "      </validity>\n"
      "      <allow_rule>\n"
      "        <domains><id_range><min>0</min><max>232</max></id_range></domains>\n";
  if (!id.publish.empty())
    s += "        <publish>\n          <topics>\n" + topics_xml(id.publish) +
         "          </topics>\n        </publish>\n";
  if (!id.subscribe.empty())
    s += "        <subscribe>\n          <topics>\n" + topics_xml(id.subscribe) +
         "          </topics>\n        </subscribe>\n";
  s += "      </allow_rule>\n"
       "      <default>DENY</default>\n"
       "    </grant>\n"
       "  </permissions>\n"
       "</dds>\n";
  return s;
}

std::string governance_xml(const ascento::fw::TopicManifest& m, bool encrypt_all) {
  std::string rules;
  auto rule = [&](const std::string& expr, bool encrypt) {
    rules +=
        "        <topic_rule>\n"
        "          <topic_expression>" +
        expr +
        "</topic_expression>\n"
        "          <enable_discovery_protection>" +
        (encrypt ? "true" : "false") +
        "</enable_discovery_protection>\n"
        "          <enable_liveliness_protection>false</enable_liveliness_protection>\n"
        "          <enable_read_access_control>true</enable_read_access_control>\n"
        "          <enable_write_access_control>true</enable_write_access_control>\n"
        "          <metadata_protection_kind>" +
        (encrypt ? "SIGN" : "NONE") +
        "</metadata_protection_kind>\n"
        "          <data_protection_kind>" +
        (encrypt || encrypt_all ? "ENCRYPT" : "NONE") +
        "</data_protection_kind>\n"
        "        </topic_rule>\n";
  };
  for (const auto& t : m.topics())
    if (kEncrypted.count(t.name)) rule(t.dds_name, true);
  rule("*", false);  // the first rule that matches applies: this one to every other topic
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"omg_shared_ca_governance.xsd\">\n"
         "  <domain_access_rules>\n"
         "    <domain_rule>\n"
         "      <domains><id_range><min>0</min><max>232</max></id_range></domains>\n"
         "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
         "      <enable_join_access_control>true</enable_join_access_control>\n"
         "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
         "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
         "      <rtps_protection_kind>NONE</rtps_protection_kind>\n"
         "      <topic_access_rules>\n" +
         rules +
         "      </topic_access_rules>\n"
         "    </domain_rule>\n"
         "  </domain_access_rules>\n"
         "</dds>\n";
}

// The DDS name of a topic a node declares ("tm/NAME": the telemetry copy).
std::string dds_name_of(const ascento::fw::TopicManifest& m, const std::string& declared) {
  if (declared.rfind("tm/", 0) == 0) {
    const auto* t = m.find(declared.substr(3));
    if (t && !t->telemetry_dds_name.empty()) return t->telemetry_dds_name;
  }
  const auto* t = m.find(declared);
  return t ? t->dds_name : declared;
}

void ca_config(const fs::path& ca, int days) {
  write(
      ca / "openssl.cnf",
      "[ ca ]\ndefault_ca = ascento\n"
      "[ ascento ]\n"
      "dir = " +
          ca.string() +
          "\n"
          "database = $dir/index.txt\nserial = $dir/serial\ncrlnumber = $dir/crlnumber\n"
          "new_certs_dir = $dir/issued\ncertificate = $dir/../ca.pem\nprivate_key = $dir/ca.key\n"
          "default_md = sha256\ndefault_days = " +
          std::to_string(days) +
          "\n"
          "default_crl_days = " +
          std::to_string(days) +
          "\n"
          "policy = any\nunique_subject = no\ncopy_extensions = none\n"
          "[ any ]\ncommonName = supplied\norganizationName = optional\ncountryName = optional\n");
}

int init(const fs::path& dir, const std::vector<std::string>& deployments,
         const std::vector<std::string>& extra, int days, bool encrypt_all) {
  const auto& manifest = ascento::fw::TopicManifest::embedded();
  std::map<std::string, Identity> ids;
  for (const auto& file : deployments) {
    const Deployment d = load_deployment(file, ASCENTO_SOURCE_ROOT);
    for (const auto& p : describe_deployment(d, ascento::cli::executable_dir())) {
      Identity& id = ids[p.process];
      for (const auto& n : p.nodes) {
        for (const auto& t : n.publishes) {
          id.publish.insert(dds_name_of(manifest, t));
          // A writer also publishes every n-th sample as the topic's telemetry copy.
          if (const auto* info = manifest.find(t); info && !info->telemetry_dds_name.empty())
            id.publish.insert(info->telemetry_dds_name);
        }
        for (const auto& t : n.subscribes) id.subscribe.insert(dds_name_of(manifest, t));
      }
    }
  }
  const std::string heartbeat = manifest.at("heartbeat").dds_name;
  for (const char* builtin : {"operator", "observer", "launcher"}) {
    if (ids.count(builtin))
      throw std::runtime_error(std::string("a deployment names a process '") + builtin +
                               "', the name of a built-in identity");
  }
  for (const auto& name : extra) {
    if (ids.count(name) || name == "operator" || name == "observer" || name == "launcher")
      throw std::runtime_error("--identity " + name + ": that identity exists already");
    ids[name].publish.insert("*");
    ids[name].subscribe.insert("*");
  }
  for (const auto& t : kOperatorWrites) ids["operator"].publish.insert(manifest.at(t).dds_name);
  ids["operator"].subscribe.insert("*");
  ids["observer"].subscribe.insert("*");
  ids["launcher"].subscribe.insert(heartbeat);
  ids["launcher"].publish.insert(heartbeat);  // its watcher is a node, with a heartbeat

  const fs::path ca = dir / "ca";
  fs::create_directories(ca / "issued");
  fs::create_directories(dir / "identities");
  fs::permissions(ca, fs::perms::owner_all, fs::perm_options::replace);
  const fs::path log = ca / "openssl.log";
  if (!fs::exists(ca / "ca.key")) {
    ca_config(ca, days);
    write(ca / "index.txt", "");
    write(ca / "serial", "1000\n");
    write(ca / "crlnumber", "1000\n");
    openssl(
        {"ecparam", "-name", "prime256v1", "-genkey", "-noout", "-out", (ca / "ca.key").string()},
        log);
    openssl({"req", "-x509", "-new", "-key", (ca / "ca.key").string(), "-sha256", "-days",
             std::to_string(days), "-subj", "/C=CH/O=Ascento/CN=Ascento CA", "-out",
             (dir / "ca.pem").string()},
            log);
    std::cout << "ascento security: a new CA in " << ca.string()
              << " (keep ca.key off the robot)\n";
  }
  const std::string cnf = (ca / "openssl.cnf").string();
  for (const auto& [name, id] : ids) {
    const fs::path d = dir / "identities" / name;
    fs::create_directories(d);
    openssl(
        {"ecparam", "-name", "prime256v1", "-genkey", "-noout", "-out", (d / "key.pem").string()},
        log);
    ::chmod((d / "key.pem").c_str(), 0600);
    openssl({"req", "-new", "-key", (d / "key.pem").string(), "-subj", subject_of(name), "-out",
             (d / "request.csr").string()},
            log);
    openssl({"ca", "-batch", "-config", cnf, "-notext", "-days", std::to_string(days), "-in",
             (d / "request.csr").string(), "-out", (d / "cert.pem").string()},
            log);
    fs::remove(d / "request.csr");
    write(d / "permissions.xml",
          permissions_xml(name, rfc2253_subject(d / "cert.pem", ca / "subject.txt"), id, days));
    openssl({"smime", "-sign", "-in", (d / "permissions.xml").string(), "-text", "-out",
             (d / "permissions.p7s").string(), "-signer", (dir / "ca.pem").string(), "-inkey",
             (ca / "ca.key").string()},
            log);
  }
  write(dir / "governance.xml", governance_xml(manifest, encrypt_all));
  openssl({"smime", "-sign", "-in", (dir / "governance.xml").string(), "-text", "-out",
           (dir / "governance.p7s").string(), "-signer", (dir / "ca.pem").string(), "-inkey",
           (ca / "ca.key").string()},
          log);
  openssl({"ca", "-config", cnf, "-gencrl", "-out", (dir / "crl.pem").string()}, log);
  std::cout << "ascento security: " << ids.size() << " identities in "
            << (dir / "identities").string() << ", valid " << days << " days:";
  for (const auto& [name, id] : ids) std::cout << " " << name;
  std::cout << "\n";
  return 0;
}

int revoke(const fs::path& dir, const std::string& name) {
  const fs::path ca = dir / "ca", cert = dir / "identities" / name / "cert.pem";
  if (!fs::exists(ca / "ca.key")) throw std::runtime_error("no CA in " + ca.string());
  if (!fs::exists(cert)) throw std::runtime_error("no identity '" + name + "': " + cert.string());
  const std::string cnf = (ca / "openssl.cnf").string();
  openssl({"ca", "-config", cnf, "-revoke", cert.string()}, ca / "openssl.log");
  openssl({"ca", "-config", cnf, "-gencrl", "-out", (dir / "crl.pem").string()},
          ca / "openssl.log");
  std::cout << "ascento security: '" << name << "' revoked (" << (dir / "crl.pem").string()
            << "); participants started from now on refuse it\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // The processes described for the permissions run without security.
  ::unsetenv("ASCENTO_SECURITY_DIR");
  std::vector<std::string> positional, deployments, extra;
  int days = 365;
  std::string protection = "encrypt";
  ascento::cli::Parser cli("ascento security",
                           "make and revoke the DDS Security identities of deployments", usage);
  cli.value({"--deployment"}, "FILE", [&](const std::string& v) { deployments.push_back(v); })
      .value({"--identity"}, "NAME", [&](const std::string& v) { extra.push_back(v); })
      .value({"--data-protection"}, "KIND", [&](const std::string& v) { protection = v; })
      .value({"--days"}, "N",
             [&](const std::string& v) {
               char* end = nullptr;
               const long n = std::strtol(v.c_str(), &end, 10);
               days = (*end || n < 1 || n > 36500) ? -1 : static_cast<int>(n);
             })
      .positional(
          "init DIR or revoke DIR NAME", [&](const std::string& v) { positional.push_back(v); }, 2,
          3);
  if (const int rc = cli.parse(argc, argv); rc >= 0) return rc;
  try {
    if (days < 1) return cli.usage_error("--days takes a whole number of days, 1..36500");
    if (positional[0] == "init" && fs::exists(fs::path(positional[1]) / "identities") &&
        !fs::is_empty(fs::path(positional[1]) / "identities"))
      std::cout << "ascento security: " << positional[1]
                << " has identities already: they get new keys and certificates\n";
    if (positional[0] == "init" && positional.size() == 2) {
      if (deployments.empty() && extra.empty())
        return cli.usage_error("init needs --deployment FILE or --identity NAME");
      if (protection != "encrypt" && protection != "none")
        return cli.usage_error("--data-protection is encrypt or none, not '" + protection + "'");
      return init(positional[1], deployments, extra, days, protection == "encrypt");
    }
    if (positional[0] == "revoke" && positional.size() == 3)
      return revoke(positional[1], positional[2]);
    return cli.usage_error("expected `init DIR` or `revoke DIR NAME`");
  } catch (const std::exception& e) {
    std::cerr << "ascento security: " << e.what() << "\n";
    return 1;
  }
}
