// The sensor mount file: read and written from one definition (robot_files.cpp).

#include <gtest/gtest.h>

#include <fstream>

#include "expect_throws.hpp"
#include "sightline/files/robot_files.hpp"
#include "sightline/geometry/error.hpp"
#include "temp_dir.hpp"

namespace sightline::apps {
namespace {

namespace fs = std::filesystem;
const fs::path kDatasets = fs::path(SIGHTLINE_SOURCE_DIR) / "datasets";

void expect_same(const MountFile& a, const MountFile& b) {
  EXPECT_EQ(a.mount.base_link, b.mount.base_link);
  EXPECT_EQ(a.mount.sensor_link, b.mount.sensor_link);
  EXPECT_TRUE(a.mount.X_LC.isApprox(b.mount.X_LC, 1e-14)) << a.mount.X_LC.matrix() << "\n"
                                                          << b.mount.X_LC.matrix();
  EXPECT_EQ(a.mount.field_of_view.horizontal_fov, b.mount.field_of_view.horizontal_fov);
  EXPECT_EQ(a.mount.field_of_view.vertical_fov, b.mount.field_of_view.vertical_fov);
  EXPECT_EQ(a.mount.field_of_view.near, b.mount.field_of_view.near);
  EXPECT_EQ(a.mount.field_of_view.far, b.mount.field_of_view.far);
  EXPECT_EQ(a.allowed_collisions, b.allowed_collisions);
  EXPECT_EQ(a.packages, b.packages);
  EXPECT_EQ(a.max_acceleration, b.max_acceleration);
  EXPECT_EQ(a.joint_max_acceleration, b.joint_max_acceleration);
}

using sightline::test::slurp;

TEST(MountFile, ReadOfWriteIsIdentityWithEveryFieldSet) {
  sightline::test::TempDir dir;
  MountFile m;
  m.mount.base_link = "world_link";
  m.mount.sensor_link = "camera_flange";
  m.mount.X_LC.translation() << 0.1, -0.2, 1.0 / 3.0;
  m.mount.X_LC.linear() = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                           Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()) *
                           Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))
                              .toRotationMatrix();
  m.mount.field_of_view = {1.2, 0.9, 0.1, 5.5};
  m.allowed_collisions = {{"link_1", "link_2"}, {"link_3", "base_link"}};
  m.packages = {{"robot_description", dir.path() / "robot"}, {"other", "/opt/other"}};
  m.max_acceleration = 2.5;
  m.joint_max_acceleration = {{"joint_1", 0.75}, {"joint_6", 12.0}};
  write_mount_file(dir.file("mount.yaml"), m);
  expect_same(read_mount_file(dir.file("mount.yaml")), m);
  // Package folders are written relative to the file when they are inside its folder.
  EXPECT_NE(slurp(dir.file("mount.yaml")).find("robot_description: robot\n"), std::string::npos);
}

TEST(MountFile, WriteOfReadIsIdentityOnTheBundledMounts) {
  for (const char* robot : {"crs_a465", "abb_irb6600"}) {
    SCOPED_TRACE(robot);
    sightline::test::TempDir dir;
    const MountFile bundled = read_mount_file(kDatasets / "robots" / robot / "mount.yaml");
    write_mount_file(dir.file("mount.yaml"), bundled);
    const MountFile again = read_mount_file(dir.file("mount.yaml"));
    expect_same(again, bundled);
    EXPECT_EQ(mount_file_yaml(again, dir.path()), slurp(dir.file("mount.yaml")));
  }
}

TEST(MountFile, AMissingKeyKeepsTheDefault) {
  sightline::test::TempDir dir;
  const auto m = read_mount_file(
      dir.write("m.yaml",
                "sensor_link: tool0\ncamera_origin: {xyz: [0, 0, 0], rpy: [0, 0, 0]}\n"
                "field_of_view: {horizontal: 1, vertical: 0.5}\nrange: {near: 0.2}\n"));
  const geometry::CameraFrustum::Options defaults;
  EXPECT_EQ(m.mount.base_link, "");
  EXPECT_EQ(m.mount.field_of_view.near, 0.2);
  EXPECT_EQ(m.mount.field_of_view.far, defaults.far);
  EXPECT_TRUE(m.allowed_collisions.empty());
  EXPECT_TRUE(m.packages.empty());
  // No range: none written, and infinity stays infinity.
  MountFile unlimited = m;
  unlimited.mount.field_of_view.near = 0.0;
  write_mount_file(dir.file("u.yaml"), unlimited);
  EXPECT_EQ(slurp(dir.file("u.yaml")).find("range"), std::string::npos);
  expect_same(read_mount_file(dir.file("u.yaml")), unlimited);
}

TEST(MountFile, UnknownKeysAndMissingFieldsNameTheLine) {
  sightline::test::TempDir dir;
  const std::string good =
      "sensor_link: tool0\ncamera_origin:\n  xyz: [0, 0, 0]\n  rpy: [0, 0, 0]\n"
      "field_of_view: {horizontal: 1, vertical: 0.5}\n";
  EXPECT_NO_THROW((void)read_mount_file(dir.write("good.yaml", good)));
  EXPECT_THROWS_MESSAGE((void)read_mount_file(dir.write("k.yaml", good + "\nrnage: {}\n")),
                        InputError, "k.yaml:7: field 'rnage': unknown key");
  EXPECT_THROWS_MESSAGE(
      (void)read_mount_file(dir.write("o.yaml",
                                      "sensor_link: tool0\ncamera_origin:\n  xyz: [0, "
                                      "0, 0]\n")),
      InputError, "o.yaml:3: field 'camera_origin.rpy': missing");
  EXPECT_THROWS_MESSAGE(
      (void)read_mount_file(dir.write("p.yaml", good + "allowed_collisions: [[a]]\n")), InputError,
      "p.yaml:6: field 'allowed_collisions[0]': expected [link, link]");
  // Acceleration limits: zero, negative and NaN refused, naming the file, line and field.
  for (const std::string bad : {"0", "-1", ".nan", ".inf"}) {
    EXPECT_THROWS_MESSAGE(
        (void)read_mount_file(dir.write("a.yaml", good + "max_acceleration: " + bad + "\n")),
        InputError, "a.yaml:6: field 'max_acceleration'");
    EXPECT_THROWS_MESSAGE((void)read_mount_file(dir.write(
                              "j.yaml", good + "joint_max_acceleration: {j2: " + bad + "}\n")),
                          InputError, "j.yaml:6: field 'joint_max_acceleration.j2'");
  }
  EXPECT_EQ(read_mount_file(dir.write("d.yaml", good)).max_acceleration,
            planning::kDefaultMaxAcceleration);
}

}  // namespace
}  // namespace sightline::apps
