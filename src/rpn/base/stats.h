#pragma once
// Summary statistics shared by evaluation, the reproductions' tables and the benchmarks.

#include <vector>

namespace rpn {

struct MeanSe {
  double mean = 0.0;
  double se = 0.0;  // standard error of the mean: sample std / sqrt(n); 0 for n <= 1
};

// Mean and standard error of `v` ({0, 0} when empty).
MeanSe mean_se(const std::vector<double>& v);

// Nearest-rank percentile, q in [0, 1], of `v` (any order; 0 when empty).
double percentile(std::vector<double> v, double q);

}  // namespace rpn
