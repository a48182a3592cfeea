// The transition batch layout shared by actors, the replay server and the
// learner (struct of arrays, see idl/wire.idl), and its hash. Its blocks
// follow the field list in transition_fields.h.
#ifndef DTD3_COMMON_DDS_LAYOUT_H_
#define DTD3_COMMON_DDS_LAYOUT_H_

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "common/dds/transition_fields.h"

namespace dtd3::dds {

struct TransitionLayout {
  int obs_dim = 0;
  int act_dim = 0;
  // What the reward and cost fields hold: the discounted sums over n_step
  // env steps (agent.n_step, agent.gamma). Part of the hash, so an actor
  // configured with another n or gamma than the learner is rejected at the
  // replay server instead of training the learner on wrong returns.
  int n_step = 1;
  double gamma = 0.99;
  // The teacher block (actor.teacher_fraction > 0): each action row is
  // followed by the teacher's action (act_dim values) and a labelled flag
  // (1: the teacher acted on this state, 0: it did not, and its action
  // values are 0), so expert_dim is 0 or act_dim + 1. The replay server
  // stores and samples the action row of action_width() values as one.
  int expert_dim = 0;

  // Floats of one action row: the action, then the teacher block.
  int action_width() const { return act_dim + expert_dim; }
  // Values of field `f` per transition.
  int Width(Field f) const { return WidthOf(InfoOf(f).width, obs_dim, action_width()); }
  // Floats per transition in `data`, and octets in `flags`.
  int floats_per_item() const {
    int n = 0;
    for (int i = 0; i < kNumTransitionFields; ++i) n += kTransitionFields[i].flag ? 0 : Width(static_cast<Field>(i));
    return n;
  }
  static constexpr int kFlagsPerItem = [] {
    int n = 0;
    for (const FieldInfo& f : kTransitionFields) n += f.flag ? 1 : 0;  // one octet each (transition_fields.h)
    return n;
  }();
  // Offset of field `f`'s block in `data` (float fields) or `flags` (flag
  // fields) of a batch of `count`: the blocks of its kind before it, each
  // count * width values, row by row.
  size_t Block(Field f, size_t count) const {
    size_t at = 0;
    for (int i = 0; i < static_cast<int>(f); ++i) {
      if (kTransitionFields[i].flag == InfoOf(f).flag) at += count * static_cast<size_t>(Width(static_cast<Field>(i)));
    }
    return at;
  }
  // One transition as a row of floats (the actor's pending records: the
  // fields in list order, flags as 0.0f / 1.0f): where field `f` starts,
  // and the row's length.
  int RowOffset(Field f) const {
    int at = 0;
    for (int i = 0; i < static_cast<int>(f); ++i) at += Width(static_cast<Field>(i));
    return at;
  }
  int row_floats() const { return floats_per_item() + kFlagsPerItem; }
  // Block offsets by name: obs(count), action(count), ..., truncated(count).
#define DTD3_X(name, type, width) \
  size_t name(size_t count) const { return Block(Field::name, count); }
  DTD3_TRANSITION_FIELDS(DTD3_X)
#undef DTD3_X

  // FNV-1a over a tag, the layout version, the dimensions and the return's
  // n and gamma (its bits): a receiver rejects a batch whose hash differs
  // from its own.
  uint64_t Hash() const {
    uint64_t h = 1469598103934665603ull;
    uint64_t gamma_bits = 0;
    std::memcpy(&gamma_bits, &gamma, sizeof gamma_bits);
    const uint64_t parts[] = {0x647464337472616eull /* "dtd3tran" */, 3 /* layout version: SoA, n-step */,
                              static_cast<uint64_t>(obs_dim), static_cast<uint64_t>(act_dim),
                              static_cast<uint64_t>(n_step), gamma_bits};
    auto mix = [&h](uint64_t p) {
      for (int i = 0; i < 8; ++i) {
        h ^= (p >> (8 * i)) & 0xff;
        h *= 1099511628211ull;
      }
    };
    for (uint64_t p : parts) mix(p);
    // Only a layout with a teacher block mixes it in, so the hash of one
    // without it is the one every earlier build computed.
    if (expert_dim != 0) mix(0x6578706572740000ull /* "expert" */ + static_cast<uint64_t>(expert_dim));
    return h;
  }
};

// The teacher block's size for `act_dim` when a teacher labels (0 when not).
inline int ExpertDim(bool teacher, int act_dim) { return teacher ? act_dim + 1 : 0; }

// Version tag of the EpisodeReport fields; a receiver ignores (and counts)
// reports of another version.
inline constexpr uint64_t kEpisodeReportVersion = 0x6474643365700001ull;  // "dtd3ep" v1
inline constexpr uint64_t kInsertCreditVersion = 0x6474643363720001ull;   // "dtd3cr" v1

}  // namespace dtd3::dds

#endif  // DTD3_COMMON_DDS_LAYOUT_H_
