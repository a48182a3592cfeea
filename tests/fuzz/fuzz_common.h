// Shared by the fuzz targets (tests/fuzz/*_fuzzer.cc) and the seed
// generator (make_seeds.cc): the fixed receiver every wire target checks
// messages against, and CDR decoding / encoding through the same
// PubSubType the DDS endpoints register (common/dds/checked_type.h).
#ifndef DTD3_TESTS_FUZZ_FUZZ_COMMON_H_
#define DTD3_TESTS_FUZZ_FUZZ_COMMON_H_

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "common/dds/checked_type.h"
#include "common/dds/layout.h"
#include "idl/config.pb.h"

namespace dtd3::fuzz {

// The replay server under test: 4-dim observations, 2 actions, 1-step
// returns; a 64-item table (small, so eviction and wrap-around are reached).
inline dds::TransitionLayout FuzzLayout() { return dds::TransitionLayout{4, 2, 1, 0.99}; }
inline constexpr int64_t kFuzzCapacity = 64;

inline config::ReplayConfig FuzzReplayConfig(config::ReplayConfig::Sampler sampler) {
  config::ReplayConfig c;
  c.set_sampler(sampler);
  c.set_capacity(kFuzzCapacity);
  c.set_alpha(0.6);
  c.set_min_size_to_sample(1);
  c.set_samples_per_insert(0.0);  // no rate limiting: a sample never waits
  c.set_seed(1);
  return c;
}

// The actor under test runs (incarnation, version) = (10, 5) of a network
// with this hash and size.
inline constexpr uint64_t kFuzzPolicyHash = 0x706f6c6963790001ull;
inline constexpr size_t kFuzzPolicyFloats = 16;
inline constexpr uint64_t kFuzzPolicyIncarnation = 10;
inline constexpr uint64_t kFuzzPolicyVersion = 5;
inline constexpr uint64_t kFuzzAtremHash = 0x617472656d000001ull;
inline constexpr size_t kFuzzAtremFloats = 8;

// Decodes a serialized payload (4-byte encapsulation header, then CDR) as
// a DataReader would. False when it is not a whole sample.
template <typename PubSubType, typename T>
bool DecodeCdr(const uint8_t* data, size_t size, T* out) {
  if (size > UINT32_MAX) return false;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);
  payload.length = static_cast<uint32_t>(size);
  dds::CheckedPubSubType<PubSubType> type;
  return type.deserialize(&payload, out);
}

// The serialized payload a DataWriter would send for `msg`.
template <typename PubSubType, typename T>
std::string EncodeCdr(T& msg) {
  dds::CheckedPubSubType<PubSubType> type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&msg)());
  if (!type.serialize(&msg, &payload)) std::abort();
  return std::string(reinterpret_cast<const char*>(payload.data), payload.length);
}

// Stops a target on a broken contract (libFuzzer reports it as a crash).
#define DTD3_FUZZ_ASSERT(cond)                                                               \
  do {                                                                                       \
    if (!(cond)) {                                                                           \
      std::fprintf(stderr, "fuzz contract broken: %s (%s:%d)\n", #cond, __FILE__, __LINE__); \
      std::abort();                                                                          \
    }                                                                                        \
  } while (0)

}  // namespace dtd3::fuzz

#endif  // DTD3_TESTS_FUZZ_FUZZ_COMMON_H_
