// CSV files of points (classify --points): what is written with 17 digits reads back exactly.

#include <gtest/gtest.h>

#include <iomanip>
#include <sstream>

#include "expect_throws.hpp"
#include "sightline/files/text_input.hpp"
#include "sightline/geometry/error.hpp"

namespace sightline::apps {
namespace {

TEST(PointsCsv, ReadOfWrittenPointsIsIdentity) {
  const std::vector<Eigen::Vector3d> points{
      {0.1 + 0.2, -1.0 / 3.0, 1e-300}, {0.0, -0.0, 123456.789}, {-2.5, 1e5, 7.0}};
  std::ostringstream csv;
  csv << std::setprecision(17) << "x,y,z\n# a comment\n\n";
  for (const auto& p : points) csv << p.x() << ',' << p.y() << ',' << p.z() << '\n';
  std::istringstream in(csv.str());
  EXPECT_EQ(read_points_csv(in, "p.csv"), points);
}

TEST(PointsCsv, ABadRowNamesTheLine) {
  std::istringstream in("x,y,z\n1,2,3\n1,2\n");
  EXPECT_THROWS_MESSAGE((void)read_points_csv(in, "p.csv"), InputError, "p.csv:3");
}

}  // namespace
}  // namespace sightline::apps
