#include "rpn/base/stats.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rpn {
namespace {

TEST(MeanSe, SampleStdOverRootN) {
  const MeanSe m = mean_se({90.0, 100.0, 95.0, 85.0, 80.0});
  EXPECT_DOUBLE_EQ(m.mean, 90.0);
  // sample variance 62.5, se = sqrt(62.5) / sqrt(5)
  EXPECT_NEAR(m.se, std::sqrt(62.5) / std::sqrt(5.0), 1e-12);
}

TEST(MeanSe, OneValueHasNoErrorAndNoneIsZero) {
  EXPECT_DOUBLE_EQ(mean_se({42.0}).mean, 42.0);
  EXPECT_DOUBLE_EQ(mean_se({42.0}).se, 0.0);
  EXPECT_DOUBLE_EQ(mean_se({}).mean, 0.0);
}

TEST(Percentile, NearestRankOfAnyOrder) {
  const std::vector<double> v = {5, 1, 4, 2, 3, 10, 9, 8, 7, 6};
  EXPECT_DOUBLE_EQ(percentile(v, 0.5), 5.0);
  EXPECT_DOUBLE_EQ(percentile(v, 0.99), 10.0);
  EXPECT_DOUBLE_EQ(percentile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(percentile(v, 0.1), 1.0);
  EXPECT_DOUBLE_EQ(percentile(v, 0.11), 2.0);
  EXPECT_DOUBLE_EQ(percentile({}, 0.5), 0.0);
}

}  // namespace
}  // namespace rpn
