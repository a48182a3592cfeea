// BuildPerceptionFrontEnd: the observation pipeline a process runs for a
// configuration, with everything it needs built and owned inside it — the
// identity pipeline (both perception switches off), PAG-KF with the
// filter's extrapolation (pag_kf), or PAG-KF fused with ATREM predictions
// (atrem; the network is built from perception.predictor and starts from
// a model directory: the one given, else perception.atrem_init, else the
// seed's initial weights, which online training replaces with the learner's
// bundle). Actors and `dtd3 eval` both call it (MakePerceptionFrontEnd is
// its pipeline alone, for tests), so they run the same front
// end for the same configuration.
//
// In the LibTorch target dtd3_atrem (the header is torch-free).
#ifndef DTD3_COMMON_PERCEPTION_FRONT_END_H_
#define DTD3_COMMON_PERCEPTION_FRONT_END_H_

#include <memory>
#include <string>

#include "common/perception/atrem.h"
#include "common/perception/observation_pipeline.h"
#include "idl/config.pb.h"

namespace dtd3::perception {

struct PerceptionFrontEnd {
  std::unique_ptr<ObservationPipeline> pipeline;
  // The pipeline's ATREM network (owned by `pipeline`), for loading a
  // bundle's "atrem" part between ticks; null with perception.atrem off.
  AtremPredictor* atrem = nullptr;
};

// `config` must have passed config::Validate. `atrem_model_dir` (may be
// empty) overrides perception.atrem_init, e.g. the "atrem" directory of a
// checkpoint. Throws config::ConfigError (a start-up error, exit 2) when
// the model directory cannot be loaded into the configured network
// (atrem_model.h), naming perception.atrem_init when it came from there.
PerceptionFrontEnd BuildPerceptionFrontEnd(const config::Config& config, int expected_copies,
                                           const std::string& atrem_model_dir = "");

// BuildPerceptionFrontEnd(config, expected_copies).pipeline.
std::unique_ptr<ObservationPipeline> MakePerceptionFrontEnd(const config::Config& config, int expected_copies = 1);

}  // namespace dtd3::perception

#endif  // DTD3_COMMON_PERCEPTION_FRONT_END_H_
