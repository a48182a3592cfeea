// The same evaluation episodes drawn for every row of an experiment, side
// by side: after the cells, for each evaluation scenario and each of its
// first `episodes` episodes (of --eval-seed, the ones every cell's report
// counts), OUT/episodes_<scenario>_<e>.png holds one tile per row, in the
// plan's order: the planners, then each agent (or ablation row) by its
// lowest-seed finished cell. Each tile is `dtd3 eval --render` of that
// cell (OUT/cells/<id>/pictures_<scenario>/, made once and kept; a rerun
// only redraws the montages). Rows without a finished cell are left out.
#ifndef DTD3_APP_EXPERIMENT_PICTURES_H_
#define DTD3_APP_EXPERIMENT_PICTURES_H_

#include <string>
#include <vector>

#include "app/experiment/runner.h"

namespace dtd3::app::experiment {

// Returns the montages written. A row whose render fails is drawn as a
// blank tile and named in `failed` ("cell id: reason").
std::vector<std::string> WritePictures(const std::vector<PlannedCell>& cells, const RunnerOptions& options,
                                       Executor* executor, int episodes, std::vector<std::string>* failed);

}  // namespace dtd3::app::experiment

#endif  // DTD3_APP_EXPERIMENT_PICTURES_H_
