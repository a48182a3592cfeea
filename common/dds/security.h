// DDS Security for a participant (docs/SECURITY.md): which certificate,
// key and permissions a process of each role presents, from the directory
// `deploy/security/make_pki.sh DIR` writes (transport.security_dir).
//
//   DIR/identity_ca.pem, DIR/permissions_ca.pem, DIR/governance.p7s
//   DIR/<role>/cert.pem, DIR/<role>/key.pem, DIR/<role>/permissions.p7s
// with <role> one of learner, replay, actor, observer. The builtin plugins
// of Fast DDS are used: PKI-DH authentication, Access-Permissions and
// AES-GCM-GMAC cryptography. What each role may publish and subscribe, and
// what is encrypted or signed, is in the signed documents, not here.
#ifndef DTD3_COMMON_DDS_SECURITY_H_
#define DTD3_COMMON_DDS_SECURITY_H_

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <string>

namespace dtd3::dds {

// The identity a process presents. Observers (dtd3 monitor, the status
// reader of dtd3 launch, benchmark monitors, test watchers) read only.
enum class SecurityRole { kLearner, kReplay, kActor, kObserver };

const char* SecurityRoleName(SecurityRole role);

// Adds the security properties for `role` to `qos`, with absolute file://
// paths. Throws std::invalid_argument naming transport.security_dir and the
// missing file (every file is checked to exist and be readable: Fast DDS
// itself says only "Cannot create participant" for any problem).
void ApplySecurity(const std::string& security_dir, SecurityRole role,
                   eprosima::fastdds::dds::DomainParticipantQos* qos);

}  // namespace dtd3::dds

#endif  // DTD3_COMMON_DDS_SECURITY_H_
