// The one number-list, pose and scan-argument parser: every accepted form, and the message of
// every refusal (without an option name; the CLI and file readers add theirs).
#include "sightline/perception/pose_text.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "expect_throws.hpp"
#include "sightline/geometry/error.hpp"

namespace sightline::perception {
namespace {

std::string message_of(std::string_view text) { return parse_number_list(text).message(); }

// The message `parse` throws as InputError, or "(no error)".
template <class Parse>
std::string error_of(Parse parse) {
  try {
    parse();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string pose_error(std::string_view text) {
  return error_of([&] { static_cast<void>(parse_pose(text)); });
}

std::string scan_error(std::string_view text) {
  return error_of([&] { static_cast<void>(parse_scan_argument(text)); });
}

TEST(ParseNumberList, AcceptsDecimalNumbersTrimmedOfWhiteSpace) {
  const std::vector<std::pair<std::string, std::vector<double>>> cases{
      {"1", {1.0}},
      {"-2.5", {-2.5}},
      {"1,2,3", {1.0, 2.0, 3.0}},
      {" 1 ,\t2\n, 3 ", {1.0, 2.0, 3.0}},
      {"1e3,-1.5E-2,.5,5.", {1000.0, -0.015, 0.5, 5.0}},
      {"0,-0", {0.0, -0.0}},
      {"1e6,-1000000", {1e6, -1e6}},  // the workspace bound itself
  };
  for (const auto& [text, values] : cases) {
    const NumberList list = parse_number_list(text);
    EXPECT_FALSE(list.problem) << text << ": " << list.message();
    EXPECT_EQ(list.values, values) << text;
    EXPECT_EQ(list.message(), "") << text;
  }
}

TEST(ParseNumberList, NamesTheFirstRefusedEntryAndWhy) {
  struct Case {
    std::string text;
    NumberProblem problem;
    std::string refused, message;
  };
  const std::vector<Case> cases{
      {"", NumberProblem::not_a_number, "", "'' is not a number"},
      {"1,,3", NumberProblem::not_a_number, "", "'' is not a number"},
      {"1,2,", NumberProblem::not_a_number, "", "'' is not a number"},
      {"1, x ,y", NumberProblem::not_a_number, "x", "'x' is not a number"},
      {"1x", NumberProblem::not_a_number, "1x", "'1x' is not a number"},
      {"+1", NumberProblem::not_a_number, "+1", "'+1' is not a number"},
      {"0x10", NumberProblem::not_a_number, "0x10", "'0x10' is not a number"},
      {"1 2", NumberProblem::not_a_number, "1 2", "'1 2' is not a number"},
      {"1;2", NumberProblem::not_a_number, "1;2", "'1;2' is not a number"},
      {"1e999", NumberProblem::out_of_range, "1e999", "'1e999' is out of range"},
      {"0,inf", NumberProblem::not_finite, "inf", "'inf' is not finite"},
      {"nan", NumberProblem::not_finite, "nan", "'nan' is not finite"},
      {"-infinity", NumberProblem::not_finite, "-infinity", "'-infinity' is not finite"},
      {"1,1000000.5", NumberProblem::beyond_workspace, "1000000.5",
       "'1000000.5' is beyond the workspace bound (|value| <= 1e+06)"},
      {"-1e308", NumberProblem::beyond_workspace, "-1e308",
       "'-1e308' is beyond the workspace bound (|value| <= 1e+06)"},
  };
  for (const auto& c : cases) {
    const NumberList list = parse_number_list(c.text);
    ASSERT_TRUE(list.problem) << c.text;
    EXPECT_EQ(*list.problem, c.problem) << c.text;
    EXPECT_EQ(list.refused, c.refused) << c.text;
    EXPECT_TRUE(list.values.empty()) << c.text;
    EXPECT_EQ(list.message(), c.message) << c.text;
    EXPECT_EQ(message_of(c.text), c.message);
  }
}

TEST(ParsePose, QuaternionIsNormalised) {
  const auto X = parse_pose("1,2,3,0,0,0,2");  // 180 deg about z
  EXPECT_TRUE(
      X.linear().isApprox(Eigen::Matrix3d(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()))));
  EXPECT_TRUE(X.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  const auto I = parse_pose(" 0.5, -1 ,2, 1,0,0,0");
  EXPECT_TRUE(I.linear().isApprox(Eigen::Matrix3d::Identity()));
  EXPECT_TRUE(I.translation().isApprox(Eigen::Vector3d(0.5, -1, 2)));
}

TEST(ParsePose, RollPitchYawIsRzRyRx) {
  const double roll = 0.3, pitch = -0.4, yaw = 1.2;
  const auto X = parse_pose("1,2,3,0.3,-0.4,1.2");
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  EXPECT_TRUE(X.linear().isApprox(R, 1e-15));
  EXPECT_TRUE(X.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  const auto Y = parse_pose("0,0,0,0,0,1.5707963267948966");
  EXPECT_TRUE((Y.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
}

TEST(ParsePose, Refusals) {
  const std::string counts =
      "' needs 7 numbers x,y,z,qw,qx,qy,qz or 6 numbers x,y,z,roll,pitch,yaw";
  EXPECT_EQ(pose_error("1,2,3"), "'1,2,3" + counts);
  EXPECT_EQ(pose_error("1,2,3,4,5,6,7,8"), "'1,2,3,4,5,6,7,8" + counts);
  EXPECT_EQ(pose_error("1,2,3,0,0,0,0"), "the quaternion in '1,2,3,0,0,0,0' is zero");
  EXPECT_EQ(pose_error("1,x,3,0,0,0"), "'x' in '1,x,3,0,0,0' is not a finite number");
  EXPECT_EQ(pose_error("1,2,3,1,0,0,nan"), "'nan' in '1,2,3,1,0,0,nan' is not a finite number");
  EXPECT_EQ(pose_error("1e999,2,3,0,0,0"), "'1e999' in '1e999,2,3,0,0,0' is not a finite number");
  EXPECT_EQ(pose_error(""), "'' in '' is not a finite number");
  EXPECT_EQ(pose_error("1e308,0,3,0,1,0,0"),
            "'1e308' is beyond the workspace bound (|value| <= 1e+06)");
  EXPECT_THROWS_MESSAGE(parse_pose("1,2"), InputError, "needs 7 numbers");
}

TEST(ParseScanArgument, FileAndOptionalPose) {
  const auto plain = parse_scan_argument("scans/view_1.pcd");
  EXPECT_EQ(plain.file, "scans/view_1.pcd");
  EXPECT_FALSE(plain.X_WS);
  // A text after the last '@' without a comma is part of the file name.
  EXPECT_EQ(parse_scan_argument("scan@2.pcd").file, "scan@2.pcd");
  EXPECT_FALSE(parse_scan_argument("scan@2.pcd").X_WS);
  const auto posed = parse_scan_argument("dir@home/scan.pcd@1,2,3,1,0,0,0");
  EXPECT_EQ(posed.file, "dir@home/scan.pcd");
  ASSERT_TRUE(posed.X_WS);
  EXPECT_TRUE(posed.X_WS->isApprox(parse_pose("1,2,3,1,0,0,0")));
  const auto rpy = parse_scan_argument("a.pcd@0,0,1,0,0,0");
  ASSERT_TRUE(rpy.X_WS);
  EXPECT_TRUE(rpy.X_WS->translation().isApprox(Eigen::Vector3d(0, 0, 1)));

  const auto split = split_scan_argument("a@b.pcd@1,2");
  EXPECT_EQ(split.file, "a@b.pcd");
  ASSERT_TRUE(split.pose);
  EXPECT_EQ(*split.pose, "1,2");
  EXPECT_FALSE(split_scan_argument("a@b.pcd").pose);
  EXPECT_EQ(split_scan_argument("a@b.pcd").file, "a@b.pcd");
}

TEST(ParseScanArgument, Refusals) {
  EXPECT_EQ(scan_error(""), "empty file name");
  EXPECT_EQ(scan_error("@1,2,3,1,0,0,0"), "no file before '@' in '@1,2,3,1,0,0,0'");
  // A pose's problem is the pose's message, without the file (the caller names it).
  EXPECT_EQ(scan_error("a.pcd@1,2"), pose_error("1,2"));
  EXPECT_EQ(scan_error("a.pcd@1,2,3,0,0,0,0"), "the quaternion in '1,2,3,0,0,0,0' is zero");
  EXPECT_EQ(scan_error("a.pcd@1,2,3,1,0,0,nan"),
            "'nan' in '1,2,3,1,0,0,nan' is not a finite number");
}

}  // namespace
}  // namespace sightline::perception
