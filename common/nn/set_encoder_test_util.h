// Test-only: EGOCENTRIC policy states with a structure the set encoder
// reads (present and empty slots), and slot permutations of them.
// Header-only, torch-free; used by common/nn and learner/ tests.
#ifndef DTD3_COMMON_NN_SET_ENCODER_TEST_UTIL_H_
#define DTD3_COMMON_NN_SET_ENCODER_TEST_UTIL_H_

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "common/env/types.h"

namespace dtd3::nn::testing {

inline constexpr int kFusedExtra = 3 * env::kDynamicSlots;  // policy::kFusedExtraDim
inline constexpr float kSentinel = 2.0f;                    // env.sentinel's default

inline int EncoderStateDim(bool fused) { return env::kObsDimEgocentric + (fused ? kFusedExtra : 0); }

// `batch` states of EncoderStateDim(fused) values. Each slot is present
// with probability 0.7 (row 0: every slot empty; row 1: every slot
// present): unit bearing, proximity in (0, 1], ego relative velocity,
// world relative position, radius / fused future position and confidence.
// An empty slot holds what the observation builder writes: the sentinel in
// its world (and future) position, 0 everywhere else. The non-slot values
// are N(0, 1).
inline std::vector<float> RandomEncoderStates(int batch, bool fused, uint32_t seed) {
  const int dim = EncoderStateDim(fused), d = env::kObsDimEgocentric;
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::vector<float> states(static_cast<size_t>(batch) * dim, 0.0f);
  for (int r = 0; r < batch; ++r) {
    float* s = states.data() + static_cast<size_t>(r) * dim;
    for (int c = 0; c < env::kObsStatic; ++c) s[c] = normal(rng);
    for (int c = env::kObsNearestVelAcc; c < env::kObsStaticRadius; ++c) s[c] = normal(rng);
    for (int c = env::kObsEgoGoalDir; c < env::kObsEgoStatic; ++c) s[c] = normal(rng);
    auto present = [&] { return r == 1 || (r != 0 && unit(rng) < 0.7f); };
    for (int i = 0; i < env::kStaticSlots; ++i) {
      float* world = s + env::kObsStatic + 2 * i;
      float* ego = s + env::kObsEgoStatic + env::kEgoStaticStride * i;
      if (!present()) {
        world[0] = world[1] = kSentinel;
        continue;
      }
      const float angle = 6.2831853f * unit(rng);
      ego[0] = std::cos(angle);
      ego[1] = std::sin(angle);
      ego[2] = 0.05f + 0.95f * unit(rng);
      world[0] = unit(rng) - 0.5f;
      world[1] = unit(rng) - 0.5f;
      s[env::kObsStaticRadius + i] = 0.04f + 0.04f * unit(rng);
    }
    for (int j = 0; j < env::kDynamicSlots; ++j) {
      float* world = s + env::kObsDynamic + 2 * j;
      float* ego = s + env::kObsEgoDynamic + env::kEgoDynamicStride * j;
      float* future = fused ? s + d + 2 * j : nullptr;
      if (!present()) {
        world[0] = world[1] = kSentinel;
        if (fused) future[0] = future[1] = kSentinel;
        continue;
      }
      const float angle = 6.2831853f * unit(rng);
      ego[0] = std::cos(angle);
      ego[1] = std::sin(angle);
      ego[2] = 0.02f + 0.98f * unit(rng);
      ego[3] = 3.0f * (unit(rng) - 0.5f);
      ego[4] = 3.0f * (unit(rng) - 0.5f);
      world[0] = unit(rng) - 0.5f;
      world[1] = unit(rng) - 0.5f;
      if (fused) {
        future[0] = world[0] + 0.1f * (unit(rng) - 0.5f);
        future[1] = world[1] + 0.1f * (unit(rng) - 0.5f);
        s[d + 2 * env::kDynamicSlots + j] = 0.05f + 0.95f * unit(rng);
      }
    }
  }
  return states;
}

// Moves slot p[i] of `row` to slot i, for the static slots (`statics`) and
// the threat slots (`threats`): every field of a slot moves together (world
// position, radius; ego bearing, proximity, velocity; fused future position
// and confidence). The non-slot values (the nearest threat's velocity and
// acceleration at 25 included) stay.
inline void PermuteSlots(float* row, bool fused, const std::array<int, env::kStaticSlots>& statics,
                         const std::array<int, env::kDynamicSlots>& threats) {
  const int dim = EncoderStateDim(fused), d = env::kObsDimEgocentric;
  const std::vector<float> old(row, row + dim);
  for (int i = 0; i < env::kStaticSlots; ++i) {
    const int k = statics[i];
    for (int c = 0; c < 2; ++c) row[env::kObsStatic + 2 * i + c] = old[env::kObsStatic + 2 * k + c];
    row[env::kObsStaticRadius + i] = old[env::kObsStaticRadius + k];
    for (int c = 0; c < env::kEgoStaticStride; ++c) {
      row[env::kObsEgoStatic + env::kEgoStaticStride * i + c] = old[env::kObsEgoStatic + env::kEgoStaticStride * k + c];
    }
  }
  for (int j = 0; j < env::kDynamicSlots; ++j) {
    const int k = threats[j];
    for (int c = 0; c < 2; ++c) row[env::kObsDynamic + 2 * j + c] = old[env::kObsDynamic + 2 * k + c];
    for (int c = 0; c < env::kEgoDynamicStride; ++c) {
      row[env::kObsEgoDynamic + env::kEgoDynamicStride * j + c] =
          old[env::kObsEgoDynamic + env::kEgoDynamicStride * k + c];
    }
    if (fused) {
      for (int c = 0; c < 2; ++c) row[d + 2 * j + c] = old[d + 2 * k + c];
      row[d + 2 * env::kDynamicSlots + j] = old[d + 2 * env::kDynamicSlots + k];
    }
  }
}

// Every row of `states` with its own random (non-identity) permutation.
inline std::vector<float> PermutedStates(const std::vector<float>& states, bool fused, uint32_t seed) {
  const int dim = EncoderStateDim(fused);
  std::mt19937 rng(seed);
  std::vector<float> out = states;
  for (size_t r = 0; r * dim < out.size(); ++r) {
    std::array<int, env::kStaticSlots> statics{0, 1, 2};
    std::array<int, env::kDynamicSlots> threats{0, 1, 2, 3, 4};
    while (statics == std::array<int, env::kStaticSlots>{0, 1, 2}) std::shuffle(statics.begin(), statics.end(), rng);
    while (threats == std::array<int, env::kDynamicSlots>{0, 1, 2, 3, 4}) {
      std::shuffle(threats.begin(), threats.end(), rng);
    }
    PermuteSlots(out.data() + r * dim, fused, statics, threats);
  }
  return out;
}

}  // namespace dtd3::nn::testing

#endif  // DTD3_COMMON_NN_SET_ENCODER_TEST_UTIL_H_
