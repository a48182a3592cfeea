// The transition's fields, declared once (docs/ARCHITECTURE.md, "The
// transition's fields"). Every place that lays transitions out is generated
// from this list or checked against it: the wire batch's blocks and the
// actor's records (dds::TransitionLayout, layout.h), the replay core's views
// and owning batches (replay_server/transition.h), the table's ring
// (table.h), the snapshot's column blocks (snapshot.cc) and the span over a
// received batch (batch_span.h). Adding a field is one line here plus the
// code that fills and reads it, and a new layout version in
// TransitionLayout::Hash (layout.h): the list is the wire format, and a
// peer built with another list must be refused by its hash. The snapshot
// format (replay_server/snapshot.cc) names its columns after the fields.
//
// X(name, element type, width), width one of
//   kObs  obs_dim values (the policy's state),
//   kAct  the action row: act_dim values, plus the teacher block when the
//         layout has one (TransitionLayout::action_width()),
//   kOne  one value.
// Float fields travel in a batch's `data`, uint8_t fields (0 or 1) in its
// `flags`, each block in list order (idl/wire.idl, TransitionBatch).
#ifndef DTD3_COMMON_DDS_TRANSITION_FIELDS_H_
#define DTD3_COMMON_DDS_TRANSITION_FIELDS_H_

#include <cstddef>
#include <cstdint>
#include <type_traits>

#define DTD3_TRANSITION_FIELDS(X) \
  X(obs, float, kObs)             \
  X(action, float, kAct)          \
  X(reward, float, kOne)          \
  X(cost, float, kOne)            \
  X(next_obs, float, kObs)        \
  X(terminated, uint8_t, kOne)    \
  X(truncated, uint8_t, kOne)

// What the replay server keeps beside each transition, from the batch it
// came in (one value per item; not in the batch's blocks).
#define DTD3_TRANSITION_META_FIELDS(X) \
  X(actor_id, int32_t, kOne)           \
  X(policy_version, int64_t, kOne)

// Both lists, in the replay's storage and snapshot order.
#define DTD3_TRANSITION_STORED_FIELDS(X) DTD3_TRANSITION_FIELDS(X) DTD3_TRANSITION_META_FIELDS(X)

namespace dtd3::dds {

enum class FieldWidth { kObs, kAct, kOne };

// Values of a field per transition.
constexpr int WidthOf(FieldWidth w, int obs_dim, int act_dim) {
  return w == FieldWidth::kObs ? obs_dim : w == FieldWidth::kAct ? act_dim : 1;
}

// The batch fields by index, in list order.
enum class Field : int {
#define DTD3_X(name, type, width) name,
  DTD3_TRANSITION_FIELDS(DTD3_X)
#undef DTD3_X
};

struct FieldInfo {
  const char* name;
  FieldWidth width;
  bool flag;  // uint8_t in `flags`, else float in `data`
};

inline constexpr FieldInfo kTransitionFields[] = {
#define DTD3_X(name, type, width) {#name, FieldWidth::width, std::is_same_v<type, uint8_t>},
    DTD3_TRANSITION_FIELDS(DTD3_X)
#undef DTD3_X
};
inline constexpr int kNumTransitionFields = static_cast<int>(sizeof kTransitionFields / sizeof kTransitionFields[0]);

// Every batch field is a float or a flag: nothing else fits the blocks.
#define DTD3_X(name, type, width) \
  static_assert(std::is_same_v<type, float> || std::is_same_v<type, uint8_t>, #name " must be float or uint8_t");
DTD3_TRANSITION_FIELDS(DTD3_X)
#undef DTD3_X

// A flag is one octet per transition (TransitionLayout::kFlagsPerItem).
constexpr bool FlagsAreSingle() {
  for (const FieldInfo& f : kTransitionFields) {
    if (f.flag && f.width != FieldWidth::kOne) return false;
  }
  return true;
}
static_assert(FlagsAreSingle(), "a uint8_t field must have width kOne");

constexpr const FieldInfo& InfoOf(Field f) { return kTransitionFields[static_cast<int>(f)]; }

}  // namespace dtd3::dds

#endif  // DTD3_COMMON_DDS_TRANSITION_FIELDS_H_
