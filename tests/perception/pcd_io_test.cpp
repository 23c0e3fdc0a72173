// load_pcd / save_pcd: round trips in every format, the sensor pose, real scans, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

#include "expect_throws.hpp"
#include "perception_test_support.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/perception/scan.hpp"
#include "temp_dir.hpp"

namespace sightline::perception {
namespace {

using test::TempDir;

Scan small_scan() {
  Scan s;
  s.width = 3;
  s.height = 2;
  s.X_WS = parse_pose("0.5,-0.2,1.0,0.9238795,0,0.3826834,0", "test");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  s.points_W = {{1.0f, 2.0f, 3.0f},    {-1.5f, 0.25f, 2.0f}, {nan, nan, nan},
                {0.125f, -0.5f, 4.0f}, {2.0f, 2.0f, 2.0f},   {0.0f, 0.0f, 1.0f}};
  s.points_in = 6;
  return s;
}

class RoundTrip : public ::testing::TestWithParam<PcdFormat> {};

TEST_P(RoundTrip, PointsPoseAndLayoutSurvive) {
  const TempDir dir;
  const Scan s = small_scan();
  const auto file = dir.file("scan.pcd");
  save_pcd(file, s, GetParam());
  EXPECT_EQ(dir.file_count(), 1u);  // no temporary file left behind
  const Scan r = load_pcd(file);
  EXPECT_EQ(r.width, 3u);
  EXPECT_EQ(r.height, 2u);
  EXPECT_EQ(r.points_in, 6u);
  EXPECT_EQ(r.finite_points(), 5u);
  EXPECT_TRUE(r.X_WS.isApprox(s.X_WS, 1e-6));
  ASSERT_EQ(r.points_W.size(), s.points_W.size());
  for (std::size_t i = 0; i < s.points_W.size(); ++i) {
    if (!s.points_W[i].allFinite()) {
      EXPECT_FALSE(r.points_W[i].allFinite());
      continue;
    }
    EXPECT_LT((r.points_W[i] - s.points_W[i]).norm(), 1e-5f) << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, RoundTrip,
                         ::testing::Values(PcdFormat::ascii, PcdFormat::binary,
                                           PcdFormat::binary_compressed),
                         [](const ::testing::TestParamInfo<PcdFormat>& param_info) {
                           return std::string(param_info.param == PcdFormat::ascii ? "ascii"
                                              : param_info.param == PcdFormat::binary
                                                  ? "binary"
                                                  : "binary_compressed");
                         });

TEST(LoadPcd, GivenPoseWinsOverViewpoint) {
  const TempDir dir;
  const Scan s = small_scan();
  save_pcd(dir.file("scan.pcd"), s);
  const Eigen::Isometry3d X = parse_pose("1,2,3,0,0,0", "test");
  const Scan r = load_pcd(dir.file("scan.pcd"), X);
  EXPECT_TRUE(r.X_WS.isApprox(X));
  // The points are stored in the sensor frame: with the new pose they move rigidly.
  const Eigen::Vector3d p_S = s.X_WS.inverse() * s.points_W[0].cast<double>();
  EXPECT_LT((r.points_W[0].cast<double>() - X * p_S).norm(), 1e-5);
}

TEST(LoadPcd, ReadsAsciiWithExtraFieldsAndNoViewpointWhenPoseGiven) {
  const TempDir dir;
  const auto file = dir.write(
      "rgb.pcd",
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
      "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3 4.2e-38\n4 5 6 4.2e-38\n");
  const Scan r = load_pcd(file, Eigen::Isometry3d::Identity());
  ASSERT_EQ(r.points_W.size(), 2u);
  EXPECT_FLOAT_EQ(r.points_W[1].y(), 5.0f);
}

std::string header(const std::string& fields, std::size_t n, bool viewpoint,
                   const std::string& data = "ascii") {
  std::string h = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " +
                  std::to_string(n) + "\nHEIGHT 1\n";
  if (viewpoint) h += "VIEWPOINT 0 0 0 1 0 0 0\n";
  static_cast<void>(fields);
  return h + "POINTS " + std::to_string(n) + "\nDATA " + data + "\n";
}

TEST(LoadPcd, BadInputNamesTheFileAndTheProblem) {
  const TempDir dir;
  EXPECT_THROWS_MESSAGE(load_pcd(dir.file("missing.pcd")), FileError, "missing.pcd: no such file");
  const auto garbled = dir.write("garbled.pcd", "VERSION 0.7\nFIELDZ x y z\nDATA ascii\n1 2 3\n");
  EXPECT_THROWS_MESSAGE(load_pcd(garbled), InputError,
                        "garbled.pcd: line 2: unknown header entry 'FIELDZ'");
  const auto not_pcd = dir.write("mesh.pcd", "ply\nformat ascii 1.0\n");
  EXPECT_THROWS_MESSAGE(load_pcd(not_pcd), InputError,
                        "mesh.pcd: line 1: unknown header entry 'ply'");
  const auto no_data = dir.write("nodata.pcd", "VERSION 0.7\nFIELDS x y z\n");
  EXPECT_THROWS_MESSAGE(load_pcd(no_data), InputError, "nodata.pcd: no DATA line");
  const auto no_xyz =
      dir.write("noxyz.pcd",
                "VERSION 0.7\nFIELDS a b c\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                "WIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1 2 3\n");
  EXPECT_THROWS_MESSAGE(load_pcd(no_xyz), InputError,
                        "noxyz.pcd: the header has no x, y and z fields");
  const auto zero = dir.write("zero.pcd", header("x y z", 0, true));
  EXPECT_THROWS_MESSAGE(load_pcd(zero), InputError, "zero.pcd: the scan has zero points");
  const auto nan = dir.write("nan.pcd", header("x y z", 2, true) + "nan nan nan\nnan 1 inf\n");
  EXPECT_THROWS_MESSAGE(load_pcd(nan), InputError, "nan.pcd: no finite point");
  const auto absurd = dir.write("absurd.pcd", header("x y z", 2, true) + "1 2 3\n1 2 3e7\n");
  EXPECT_THROWS_MESSAGE(load_pcd(absurd), InputError,
                        "absurd.pcd: point 1 has an absurd coordinate");
  const auto no_viewpoint = dir.write("noview.pcd", header("x y z", 1, false) + "1 2 3\n");
  EXPECT_THROWS_MESSAGE(load_pcd(no_viewpoint), InputError,
                        "noview.pcd: no VIEWPOINT line and no sensor pose");
  EXPECT_NO_THROW(static_cast<void>(load_pcd(no_viewpoint, Eigen::Isometry3d::Identity())));
  const auto short_ascii = dir.write("short.pcd", header("x y z", 3, true) + "1 2 3\n");
  EXPECT_THROWS_MESSAGE(load_pcd(short_ascii), InputError, "short.pcd: ");
}

TEST(LoadPcd, TruncatedBinaryFilesAreRefused) {
  const TempDir dir;
  Scan s = small_scan();
  for (const auto format : {PcdFormat::binary, PcdFormat::binary_compressed}) {
    const auto file = dir.file("full.pcd");
    save_pcd(file, s, format);
    std::ifstream in(file, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto cut = dir.write("cut.pcd", bytes.substr(0, bytes.size() - 10));
    EXPECT_THROWS_MESSAGE(load_pcd(cut), InputError, "cut.pcd: ");
  }
}

TEST(ParsePose, QuaternionAndRollPitchYaw) {
  const auto X = parse_pose("1,2,3,0,0,0,2", "--camera");  // normalised: 180 deg about z
  EXPECT_TRUE(
      X.linear().isApprox(Eigen::Matrix3d(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()))));
  EXPECT_TRUE(X.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  const auto Y = parse_pose("0,0,0,0,0,1.5707963267948966", "--camera");
  EXPECT_TRUE((Y.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  EXPECT_THROWS_MESSAGE(parse_pose("1,2,3", "--camera"), InputError,
                        "--camera: '1,2,3' needs 7 numbers");
  EXPECT_THROWS_MESSAGE(parse_pose("1,2,3,0,0,0,0", "--camera"), InputError, "quaternion");
  EXPECT_THROWS_MESSAGE(parse_pose("1,x,3,0,0,0", "--camera"), InputError, "'x'");
  const auto a = parse_scan_argument("dir@home/scan.pcd@1,2,3,1,0,0,0");
  EXPECT_EQ(a.file, "dir@home/scan.pcd");
  ASSERT_TRUE(a.X_WS);
  EXPECT_FALSE(parse_scan_argument("scan@2.pcd").X_WS);
}

TEST(LoadPcd, RealScansLoad) {
  const auto dir = test::shared_scans_dir();
  if (!dir) GTEST_SKIP() << "shared scans absent";
  const Scan table = load_pcd(*dir / "table_scene_mug_stereo_textured.pcd");
  EXPECT_EQ(table.width, 640u);
  EXPECT_EQ(table.height, 480u);
  EXPECT_EQ(table.points_in, 307200u);
  EXPECT_EQ(table.finite_points(), 307200u - 97920u);  // MANIFEST.md
  // VIEWPOINT 0 0 0 0 1 0 0: 180 degrees about x. Sample point 153920 (MANIFEST) in the world.
  const Eigen::Vector3f p = table.points_W[153920];
  EXPECT_NEAR(p.x(), 0.000189f, 1e-5f);
  EXPECT_NEAR(p.y(), -0.016286f, 1e-5f);
  EXPECT_NEAR(p.z(), -0.94408f, 1e-5f);
  const Scan room = load_pcd(*dir / "room_scan1.pcd");
  EXPECT_EQ(room.points_in, 112586u);
  EXPECT_EQ(room.finite_points(), 112586u);
  EXPECT_NEAR(room.points_W[56293].x(), -2.398785f, 1e-5f);
}

}  // namespace
}  // namespace sightline::perception
