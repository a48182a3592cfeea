// The teacher block of a sampled batch (dds::TransitionLayout::expert_dim):
// each action row of the wire layout is [a (act_dim), a_e (act_dim),
// labelled (1)]. The agents take the actions and the teacher's actions as
// two [n, act_dim] arrays, the latter NaN in the rows no teacher labelled
// (learner::Batch::expert_act). Torch-free, no allocation once the vectors
// have grown to the batch size.
#ifndef DTD3_LEARNER_TEACHER_BLOCK_H_
#define DTD3_LEARNER_TEACHER_BLOCK_H_

#include <cstddef>
#include <limits>
#include <vector>

#include "common/dds/layout.h"

namespace dtd3::learner {

// rows: n action rows of layout.action_width() floats (layout.expert_dim
// must be act_dim + 1). Resizes and fills `actions` and `expert`.
inline void SplitTeacherBlock(const dds::TransitionLayout& layout, const float* rows, size_t n,
                              std::vector<float>* actions, std::vector<float>* expert) {
  const int ad = layout.act_dim, width = layout.action_width();
  actions->resize(n * ad);
  expert->resize(n * ad);
  for (size_t i = 0; i < n; ++i) {
    const float* row = rows + i * width;
    const bool labelled = row[2 * ad] != 0.0f;
    for (int k = 0; k < ad; ++k) {
      (*actions)[i * ad + k] = row[k];
      (*expert)[i * ad + k] = labelled ? row[ad + k] : std::numeric_limits<float>::quiet_NaN();
    }
  }
}

}  // namespace dtd3::learner

#endif  // DTD3_LEARNER_TEACHER_BLOCK_H_
