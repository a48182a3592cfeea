// What `dtd3 eval` and `dtd3 export` do first with --checkpoint: load it
// and make the configuration say what its policy was trained with
// (learner/checkpoint_policy.h). Expected failures of the checkpoint's
// files are Statuses; here, at the app's boundary, they become bad input
// (exit status 2), their messages prefixed "--" ("--checkpoint DIR: ...").
#ifndef DTD3_APP_CHECKPOINT_INPUT_H_
#define DTD3_APP_CHECKPOINT_INPUT_H_

#include <cstdio>
#include <string>
#include <utility>

#include "app/command.h"
#include "learner/checkpoint_policy.h"

namespace dtd3::app {

template <typename T>
T OrBadInput(util::StatusOr<T> result) {
  if (!result.ok()) throw BadInput{"--" + result.status().message()};
  return std::move(result).value();
}

// Loads `options`' --checkpoint into `cfg`'s terms: the checkpoint's
// policy-input settings replace the configuration's (each change logged as
// "<who>: ..."), a contradicting --set is bad input.
inline learner::CheckpointPolicy LoadCheckpointInto(const char* who, const std::string& dir,
                                                    const ConfigOptions& options, config::Config* cfg) {
  learner::CheckpointPolicy checkpoint = OrBadInput(learner::CheckpointPolicy::Load(dir));
  for (const std::string& note : OrBadInput(checkpoint.AdoptPolicyInput(options.overrides, cfg))) {
    std::fprintf(stderr, "%s: %s\n", who, note.c_str());
  }
  return checkpoint;
}

}  // namespace dtd3::app

#endif  // DTD3_APP_CHECKPOINT_INPUT_H_
