// eval --sweep: parsing the axes, their combinations, and the values set on the experiment.

#include "sightline/eval/sweep.hpp"

#include <gtest/gtest.h>

#include "expect_throws.hpp"
#include "sightline/geometry/error.hpp"

namespace sightline::apps {
namespace {

TEST(Sweep, ParsesAxes) {
  const SweepAxis a = parse_sweep_axis("lambda=0.5,0.9,0.99", "--sweep");
  EXPECT_EQ(a.parameter, SweepParameter::lambda);
  EXPECT_EQ(a.values, (std::vector<double>{0.5, 0.9, 0.99}));
  EXPECT_EQ(parse_sweep_axis("psi_max=0.05", "--sweep").parameter, SweepParameter::psi_max);
  EXPECT_THROWS_MESSAGE((void)parse_sweep_axis("lambda", "--sweep"), InputError, "NAME=V1");
  EXPECT_THROWS_MESSAGE((void)parse_sweep_axis("gamma=1", "--sweep"), InputError,
                        "unknown parameter");
  EXPECT_THROWS_MESSAGE((void)parse_sweep_axis("lambda=0.5,,0.9", "--sweep"), InputError,
                        "'' is not a number");
  EXPECT_THROWS_MESSAGE((void)parse_sweep_axis("lambda=1", "--sweep"), InputError, "in [0, 1)");
  EXPECT_THROWS_MESSAGE((void)parse_sweep_axis("epsilon=0", "--sweep"), InputError, "> 0");
  EXPECT_THROWS_MESSAGE((void)parse_sweep_axis("epsilon=nan", "--sweep"), InputError, "> 0");
}

TEST(Sweep, EveryCombinationFirstAxisSlowest) {
  const auto points = sweep_points({parse_sweep_axis("lambda=0.5,0.9,0.99", "--sweep"),
                                    parse_sweep_axis("epsilon=0.005,0.01", "--sweep")});
  ASSERT_EQ(points.size(), 6u);
  EXPECT_EQ(points[0].folder(), "lambda-0.5_epsilon-0.005");
  EXPECT_EQ(points[1].folder(), "lambda-0.5_epsilon-0.01");
  EXPECT_EQ(points[5].folder(), "lambda-0.99_epsilon-0.01");
  const Experiment x = with_values(Experiment{}, points[3]);
  EXPECT_EQ(x.visibility.lambda, 0.9);
  EXPECT_EQ(x.visibility.epsilon, 0.01);
  EXPECT_EQ(x.visibility.merge, Experiment{}.visibility.merge);  // not swept: unchanged
  EXPECT_THROWS_MESSAGE((void)sweep_points({parse_sweep_axis("lambda=0.5", "--sweep"),
                                            parse_sweep_axis("lambda=0.9", "--sweep")}),
                        InputError, "lambda given twice");
}

}  // namespace
}  // namespace sightline::apps
