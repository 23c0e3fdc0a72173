// The evaluation's statistics against values computed independently: by hand, from Student's
// own example, and from the closed forms of Student's t for 1, 2 and 3 degrees of freedom.

#include "sightline/eval/statistics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace sightline::apps {
namespace {

TEST(Summarise, EmptySingleAndHandComputedSamples) {
  const Summary empty = summarise({});
  EXPECT_EQ(empty.n, 0u);
  EXPECT_EQ(empty.mean, 0.0);
  EXPECT_EQ(empty.sd, 0.0);
  const Summary one = summarise({3.5});
  EXPECT_EQ(one.n, 1u);
  EXPECT_EQ(one.mean, 3.5);
  EXPECT_EQ(one.sd, 0.0);
  // Squared deviations from 5: 9 1 1 1 0 0 4 16 = 32 over 7.
  const Summary s = summarise({2, 4, 4, 4, 5, 5, 7, 9});
  EXPECT_EQ(s.n, 8u);
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_NEAR(s.sd, std::sqrt(32.0 / 7.0), 1e-12);
  // Two passes: a large common offset does not swamp the spread.
  const Summary offset = summarise({1e9 + 1, 1e9 + 2, 1e9 + 3});
  EXPECT_DOUBLE_EQ(offset.mean, 1e9 + 2);
  EXPECT_NEAR(offset.sd, 1.0, 1e-6);
}

// A hand-computed example: differences 2, 3, 1, 4 -> mean 2.5, s.d. sqrt(5/3), t = sqrt(15)
// with 3 degrees of freedom, where Student's t has the closed form
// P(T > t) = 1/2 - (x / (1 + x^2) + atan(x)) / pi, x = t / sqrt(3) = sqrt(5).
TEST(PairedTTest, MatchesAHandComputedExampleWithThreeDegreesOfFreedom) {
  const auto r = paired_t_test({5, 7, 9, 6}, {3, 4, 8, 2});
  ASSERT_TRUE(r.defined);
  EXPECT_EQ(r.n, 4u);
  EXPECT_DOUBLE_EQ(r.difference.mean, 2.5);
  EXPECT_NEAR(r.difference.sd, std::sqrt(5.0 / 3.0), 1e-12);
  EXPECT_NEAR(r.t, std::sqrt(15.0), 1e-12);
  EXPECT_EQ(r.df, 3.0);
  const double x = std::sqrt(5.0);
  const double p = 0.5 - (x / (1 + x * x) + std::atan(x)) / std::numbers::pi;
  EXPECT_NEAR(r.p_one_sided, p, 1e-12);
  EXPECT_NEAR(r.p_two_sided, 2 * p, 1e-12);
  // Critical values of t(3) from the printed tables: 2.353 (0.95) and 3.182 (0.975).
  EXPECT_NEAR(r.t_crit_one_sided, 2.353363, 1e-6);
  EXPECT_NEAR(r.t_crit_two_sided, 3.182446, 1e-6);
  EXPECT_NEAR(r.ci95, 3.182446 * std::sqrt(5.0 / 3.0) / 2.0, 1e-5);
}

// n = 2: t(1) is the Cauchy distribution, P(T > t) = 1/2 - atan(t) / pi, quantile tan(pi (p -
// 1/2)). Differences 2, 3: mean 2.5, s.d. sqrt(1/2), standard error 1/2, t = 5.
TEST(PairedTTest, ExactForOneDegreeOfFreedom) {
  const auto r = paired_t_test({3, 5}, {1, 2});
  ASSERT_TRUE(r.defined);
  EXPECT_EQ(r.df, 1.0);
  EXPECT_NEAR(r.t, 5.0, 1e-12);
  EXPECT_NEAR(r.p_one_sided, 0.5 - std::atan(5.0) / std::numbers::pi, 1e-12);
  EXPECT_NEAR(r.p_two_sided, 1.0 - 2.0 * std::atan(5.0) / std::numbers::pi, 1e-12);
  EXPECT_NEAR(r.t_crit_one_sided, std::tan(0.45 * std::numbers::pi), 1e-9);
  EXPECT_NEAR(r.t_crit_two_sided, std::tan(0.475 * std::numbers::pi), 1e-9);
  EXPECT_NEAR(r.ci95, std::tan(0.475 * std::numbers::pi) * 0.5, 1e-9);
}

// n = 3: t(2) has P(T > t) = 1/2 - t / (2 sqrt(t^2 + 2)) and quantile (2p - 1) / sqrt(2p(1 - p)).
// Differences 3, 4, 5: mean 4, s.d. 1, t = 4 sqrt(3).
TEST(PairedTTest, ExactForTwoDegreesOfFreedom) {
  const auto r = paired_t_test({4, 6, 9}, {1, 2, 4});
  ASSERT_TRUE(r.defined);
  const double t = 4.0 * std::sqrt(3.0);
  EXPECT_NEAR(r.t, t, 1e-12);
  EXPECT_NEAR(r.p_one_sided, 0.5 - t / (2.0 * std::sqrt(t * t + 2.0)), 1e-12);
  auto quantile = [](double p) { return (2 * p - 1) / std::sqrt(2 * p * (1 - p)); };
  EXPECT_NEAR(r.t_crit_one_sided, quantile(0.95), 1e-9);
  EXPECT_NEAR(r.t_crit_two_sided, quantile(0.975), 1e-9);
  EXPECT_NEAR(r.ci95, quantile(0.975) / std::sqrt(3.0), 1e-9);
}

// Student's (1908) sleep data, the textbook paired example: extra hours of sleep with two
// drugs in ten patients. R's t.test(extra ~ group, data = sleep, paired = TRUE) reports
// t = -4.0621, df = 9, p-value = 0.002833, 95 percent confidence interval -2.4598858 -0.7001142,
// mean difference -1.58 (for group 1 - group 2; here group 2 - group 1).
TEST(PairedTTest, MatchesStudentsSleepData) {
  const std::vector<double> group1{0.7, -1.6, -0.2, -1.2, -0.1, 3.4, 3.7, 0.8, 0.0, 2.0};
  const std::vector<double> group2{1.9, 0.8, 1.1, 0.1, -0.1, 4.4, 5.5, 1.6, 4.6, 3.4};
  const auto r = paired_t_test(group2, group1);
  ASSERT_TRUE(r.defined);
  EXPECT_EQ(r.n, 10u);
  EXPECT_NEAR(r.difference.mean, 1.58, 1e-12);
  EXPECT_NEAR(r.t, 4.0621, 5e-5);
  EXPECT_EQ(r.df, 9.0);
  EXPECT_NEAR(r.p_two_sided, 0.002833, 5e-7);
  EXPECT_NEAR(r.p_one_sided, 0.002833 / 2, 5e-7);
  EXPECT_NEAR(r.difference.mean - r.ci95, 0.7001142, 1e-6);
  EXPECT_NEAR(r.difference.mean + r.ci95, 2.4598858, 1e-6);
  // The other way round: t changes sign, the one-sided p becomes its complement.
  const auto back = paired_t_test(group1, group2);
  EXPECT_NEAR(back.t, -r.t, 1e-12);
  EXPECT_NEAR(back.p_one_sided, 1.0 - r.p_one_sided, 1e-12);
  EXPECT_NEAR(back.p_two_sided, r.p_two_sided, 1e-12);
  // A constant added to both samples changes nothing.
  std::vector<double> shifted1 = group1, shifted2 = group2;
  for (auto& v : shifted1) v += 10.0;
  for (auto& v : shifted2) v += 10.0;
  EXPECT_NEAR(paired_t_test(shifted2, shifted1).t, r.t, 1e-9);
}

TEST(PairedTTest, ThesisCriticalValuesAndDegenerateSamples) {
  // The thesis's Tcrit for 99 degrees of freedom: 1.660 one-sided, 1.984 two-sided.
  std::vector<double> a(100), b(100);
  for (int i = 0; i < 100; ++i) {
    a[i] = 1.0 + 0.01 * i;
    b[i] = 0.5 + 0.013 * ((i * 37) % 100);
  }
  const auto r = paired_t_test(a, b);
  EXPECT_NEAR(r.t_crit_one_sided, 1.660, 5e-4);
  EXPECT_NEAR(r.t_crit_two_sided, 1.984, 5e-4);
  const auto flat = paired_t_test({1, 2, 3}, {0, 1, 2});  // no spread: t undefined
  EXPECT_FALSE(flat.defined);
  EXPECT_EQ(flat.difference.mean, 1.0);
  EXPECT_EQ(flat.p_one_sided, 0.0);
  EXPECT_FALSE(paired_t_test({1}, {0}).defined);
  EXPECT_FALSE(paired_t_test({}, {}).defined);
  EXPECT_THROW((void)paired_t_test({1, 2}, {1}), std::invalid_argument);
}

}  // namespace
}  // namespace sightline::apps
