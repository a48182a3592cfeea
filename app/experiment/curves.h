// The experiment's learning curves: for each training scenario (or the
// mixture), each row's training success rate (the learner's success_rate,
// over its recent episodes) against total env steps, as the mean over the
// row's seeds with a band from their minimum to their maximum. Read from
// the finished training cells' run/metrics.jsonl; written as
// OUT/curves_<scenario>.png and OUT/curves.csv.
#ifndef DTD3_APP_EXPERIMENT_CURVES_H_
#define DTD3_APP_EXPERIMENT_CURVES_H_

#include <string>
#include <vector>

#include "app/experiment/runner.h"

namespace dtd3::app::experiment {

struct SeedCurve {
  std::vector<double> x, y;  // env steps, success rate; x ascending
};

struct BandCurve {
  int seeds = 0;
  std::vector<double> x, mean, low, high;
};

// The seeds' curves on `points` evenly spaced env-step counts from 0 to the
// shortest seed's last x, each seed's value being its last one at or before
// that x (NaN before its first point).
BandCurve Combine(const std::vector<SeedCurve>& seeds, int points = 60);

// Writes the PNGs and the CSV for the finished training cells; returns the
// PNG paths. A cell whose metrics cannot be read is left out (warning on
// stderr).
std::vector<std::string> WriteCurves(const std::vector<PlannedCell>& cells, const std::string& out_dir);

}  // namespace dtd3::app::experiment

#endif  // DTD3_APP_EXPERIMENT_CURVES_H_
