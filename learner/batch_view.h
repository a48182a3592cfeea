// The agent's view of a sampled batch: learner::Batch (agent.h) over the
// blocks of a wire batch, one field of the transition's list
// (common/dds/transition_fields.h) at a time. The float blocks are read in
// place; what the agents take in another form is converted into buffers the
// view owns (and reuses: no allocation once they have grown to the batch
// size): the `terminated` flags become floats, and a layout with a teacher
// block has its action rows split into the executed and the teacher's
// actions (teacher_block.h). Torch-free; the caller checks the batch's
// sizes against the layout first.
#ifndef DTD3_LEARNER_BATCH_VIEW_H_
#define DTD3_LEARNER_BATCH_VIEW_H_

#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/dds/layout.h"
#include "common/dds/transition_fields.h"
#include "learner/agent.h"
#include "learner/teacher_block.h"

namespace dtd3::learner {

// A field added to the list must be given a place in the agent's view
// below (or a reason it has none) before this compiles again.
static_assert(dds::kNumTransitionFields == 7, "a transition field was added: say in BatchView::Of how agents read it");

class BatchView {
 public:
  // data: n * layout.floats_per_item() floats, flags: n * kFlagsPerItem
  // octets, both in the layout's blocks; is_weights: n values or null
  // (uniform replay). The view stays valid while the three arrays and this
  // object do, and until the next call.
  Batch Of(const dds::TransitionLayout& layout, const float* data, const uint8_t* flags, const float* is_weights,
           size_t n) {
    Batch batch;
    batch.size = static_cast<int>(n);
    batch.obs_dim = layout.obs_dim;
    batch.act_dim = layout.act_dim;
    batch.is_weights = is_weights;
    for (int i = 0; i < dds::kNumTransitionFields; ++i) {
      const auto f = static_cast<dds::Field>(i);
      const float* block = data + layout.Block(f, n);
      switch (f) {
        case dds::Field::obs:
          batch.obs = block;
          break;
        case dds::Field::action:
          batch.act = block;
          if (layout.expert_dim > 0) {  // [a, a_e, labelled] rows: the agent takes a and a_e apart
            SplitTeacherBlock(layout, block, n, &actions_, &expert_);
            batch.act = actions_.data();
            batch.expert_act = expert_.data();
          }
          break;
        case dds::Field::reward:
          batch.reward = block;  // raw: the agent applies agent.reward_scale
          break;
        case dds::Field::cost:
          batch.cost = block;
          break;
        case dds::Field::next_obs:
          batch.next_obs = block;
          break;
        case dds::Field::terminated: {
          const uint8_t* flag = flags + layout.Block(f, n);
          terminated_.resize(n);
          for (size_t k = 0; k < n; ++k) terminated_[k] = flag[k] ? 1.0f : 0.0f;
          batch.terminated = terminated_.data();
          break;
        }
        case dds::Field::truncated:
          break;  // not read: a truncated (time-limit) step is bootstrapped like any other
      }
    }
    return batch;
  }

 private:
  std::vector<float> terminated_, actions_, expert_;
};

}  // namespace dtd3::learner

#endif  // DTD3_LEARNER_BATCH_VIEW_H_
