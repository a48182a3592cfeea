// MakePerceptionFrontEnd: the observation pipeline a process runs for a
// configuration, with everything it needs built and owned inside it — the
// identity pipeline (both perception switches off), PAG-KF with the
// filter's extrapolation (pag_kf), or PAG-KF fused with ATREM predictions
// (atrem; the network is built from perception.predictor and loaded from
// perception.atrem_init). Actors and `dtd3 eval` both call it, so they run
// the same front end for the same configuration.
//
// In the LibTorch target dtd3_atrem (the header is torch-free).
#ifndef DTD3_COMMON_PERCEPTION_FRONT_END_H_
#define DTD3_COMMON_PERCEPTION_FRONT_END_H_

#include <memory>

#include "common/perception/observation_pipeline.h"
#include "idl/config.pb.h"

namespace dtd3::perception {

// `config` must have passed config::Validate. Throws std::runtime_error
// when perception.atrem_init cannot be loaded into the configured network
// (atrem_model.h).
std::unique_ptr<ObservationPipeline> MakePerceptionFrontEnd(const config::Config& config, int expected_copies = 1);

}  // namespace dtd3::perception

#endif  // DTD3_COMMON_PERCEPTION_FRONT_END_H_
