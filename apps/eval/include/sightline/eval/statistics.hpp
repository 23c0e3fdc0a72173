#pragma once
/// @file
/// The statistics of the thesis's evaluation (chapter 6): a paired t-test of the penalties of
/// two planners over the same queries, with Student's t distribution from Boost.Math.

#include <cstddef>
#include <vector>

namespace sightline::apps {

struct Summary {
  std::size_t n = 0;
  double mean = 0.0;
  double sd = 0.0;  ///< sample standard deviation (n - 1); 0 for n < 2
};

[[nodiscard]] Summary summarise(const std::vector<double>& values);

/// Paired t-test of the differences first[i] - second[i], H1: their mean is positive (the
/// thesis: the shortest path's penalty exceeds the visibility-aware path's).
struct PairedTTest {
  bool defined = false;  ///< n >= 2 and the differences are not all equal
  std::size_t n = 0;
  Summary difference;
  double t = 0.0;
  double df = 0.0;                ///< n - 1
  double t_crit_one_sided = 0.0;  ///< the 0.95 quantile (the thesis's "Tcrit" for df = 99: 1.660)
  double t_crit_two_sided = 0.0;  ///< the 0.975 quantile (1.984 for df = 99)
  double p_one_sided = 0.0;       ///< P(T >= t)
  double p_two_sided = 0.0;       ///< P(|T| >= |t|)
  double ci95 =
      0.0;  ///< half-width of the two-sided 95% confidence interval of the mean difference
};

/// Throws std::invalid_argument when the sizes differ.
[[nodiscard]] PairedTTest paired_t_test(const std::vector<double>& first,
                                        const std::vector<double>& second);

}  // namespace sightline::apps
