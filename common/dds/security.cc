#include "common/dds/security.h"

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "common/config/config.h"

namespace dtd3::dds {

const char* SecurityRoleName(SecurityRole role) {
  switch (role) {
    case SecurityRole::kLearner:
      return "learner";
    case SecurityRole::kReplay:
      return "replay";
    case SecurityRole::kActor:
      return "actor";
    case SecurityRole::kObserver:
      break;
  }
  return "observer";
}

void ApplySecurity(const std::string& security_dir, SecurityRole role,
                   eprosima::fastdds::dds::DomainParticipantQos* qos) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path dir = fs::absolute(security_dir, ec);
  const std::string role_dir = std::string(SecurityRoleName(role)) + "/";
  auto file = [&](const std::string& name) {
    const fs::path path = dir / name;
    std::ifstream in(path);
    if (!in) {
      throw config::ConfigError("transport.security_dir (" + security_dir + ") has no readable " + name + " (for the " +
                                SecurityRoleName(role) +
                                " role); create the directory with deploy/security/make_pki.sh DIR");
    }
    return "file://" + path.string();
  };
  const std::string auth = "dds.sec.auth.builtin.PKI-DH.";
  const std::string access = "dds.sec.access.builtin.Access-Permissions.";
  const std::vector<std::pair<std::string, std::string>> properties = {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {auth + "identity_ca", file("identity_ca.pem")},
      {auth + "identity_certificate", file(role_dir + "cert.pem")},
      {auth + "private_key", file(role_dir + "key.pem")},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {access + "permissions_ca", file("permissions_ca.pem")},
      {access + "governance", file("governance.p7s")},
      {access + "permissions", file(role_dir + "permissions.p7s")},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
  for (const auto& [name, value] : properties) qos->properties().properties().emplace_back(name, value);
}

}  // namespace dtd3::dds
