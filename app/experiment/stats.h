// The statistics of the experiment tables: a 95 % Wilson score interval for
// a success rate, and the mean and spread of a value over seeds.
#ifndef DTD3_APP_EXPERIMENT_STATS_H_
#define DTD3_APP_EXPERIMENT_STATS_H_

#include <vector>

namespace dtd3::app::experiment {

struct Interval {
  double low = 0, high = 0;
};

// The Wilson score interval of `successes` of `trials` at z (1.96: 95 %);
// [0, 1] for no trials.
Interval WilsonInterval(int successes, int trials, double z = 1.96);

struct Spread {
  int n = 0;
  double mean = 0;
  double stddev = 0;  // sample standard deviation (n - 1); 0 for n < 2
  double min = 0, max = 0;
};

// Of `values`; all zero for none.
Spread MeanAndSpread(const std::vector<double>& values);

}  // namespace dtd3::app::experiment

#endif  // DTD3_APP_EXPERIMENT_STATS_H_
