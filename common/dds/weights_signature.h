// Signed weights without DDS Security (docs/SECURITY.md, "Signed weights").
// Each run has a secret key (`dtd3 launch` writes <run_dir>/weights.key,
// mode 0600; roles started by hand name it in transport.weights_key_file).
// The learner puts an HMAC-SHA256 over a bundle's header and every part
// into Weights.signature; an actor with the key applies only bundles whose
// signature verifies. Without a key (transport.weights_key_file empty) the
// bundles go unsigned and are taken unsigned, as before.
#ifndef DTD3_COMMON_DDS_WEIGHTS_SIGNATURE_H_
#define DTD3_COMMON_DDS_WEIGHTS_SIGNATURE_H_

#include <cstdint>
#include <string>
#include <vector>

#include "idl/dds/wire.h"

namespace dtd3::dds {

class WeightsKey {
 public:
  static constexpr size_t kMinBytes = 32;
  static constexpr size_t kSignatureBytes = 32;  // HMAC-SHA256

  // The key in `path` (its raw bytes, at least kMinBytes). Throws
  // config::ConfigError naming transport.weights_key_file if it cannot be
  // read, is too short, or can be read by others than its owner.
  static WeightsKey FromFile(const std::string& path);
  // A new random key written to `path` (mode 0600; the file must not exist).
  // Throws std::runtime_error if it cannot be written.
  static void Create(const std::string& path);
  explicit WeightsKey(std::vector<uint8_t> bytes);

  // Sets w.signature() over everything else in `w`.
  void Sign(wire::Weights* w) const;
  // Whether w.signature() is this key's over the rest of `w` (constant time).
  bool Verifies(const wire::Weights& w) const;

 private:
  void Mac(const wire::Weights& w, uint8_t out[kSignatureBytes]) const;
  std::vector<uint8_t> key_;
};

}  // namespace dtd3::dds

#endif  // DTD3_COMMON_DDS_WEIGHTS_SIGNATURE_H_
