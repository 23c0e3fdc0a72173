#pragma once
// Robots for planning tests: an inline URDF with every joint kind, and the real third-party
// robots of ../shared/data (tests skip when that folder is absent).

#include <filesystem>
#include <optional>
#include <string>

#include "sightline/planning/robot_model.hpp"

namespace sightline::test {

/// Three joints (revolute z, revolute about a tilted y, prismatic x) with primitive collision
/// shapes; sensor on `tool0`.
inline const char* kInlineUrdf = R"(<?xml version="1.0"?>
<robot name="inline_arm">
  <link name="base_link">
    <collision><geometry><box size="0.3 0.3 0.1"/></geometry><origin xyz="0 0 0.05"/></collision>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base_link"/><child link="link_1"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="2" effort="1"/>
  </joint>
  <link name="link_1">
    <collision><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.05" length="0.2"/></geometry></collision>
  </link>
  <joint name="j2" type="revolute">
    <parent link="link_1"/><child link="link_2"/>
    <origin xyz="0 0.02 0.2" rpy="0.1 0.2 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="2" effort="1"/>
  </joint>
  <link name="link_2">
    <collision><origin xyz="0.2 0 0"/><geometry><box size="0.4 0.06 0.06"/></geometry></collision>
  </link>
  <joint name="j3" type="prismatic">
    <parent link="link_2"/><child link="link_3"/>
    <origin xyz="0.4 0 0" rpy="0 0 0.5"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.2" velocity="0.5" effort="1"/>
  </joint>
  <link name="link_3">
    <collision><geometry><sphere radius="0.04"/></geometry></collision>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="link_3"/><child link="tool0"/>
    <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>
  <link name="tool0"/>
</robot>
)";

/// A gantry: three prismatic joints move the camera (looking up, +z) in x, y and z; with a
/// wide field of view so that only occlusion matters.
struct GantrySpec {
  double xy_range = 3.0;                 ///< x and y joints in [-xy_range, xy_range] [m]
  double z_lower = -3.0, z_upper = 3.0;  ///< [m]
  double camera_ball = 0.0;  ///< radius of a collision sphere at the camera [m]; 0: none
  std::string camera_collision =
      {};  ///< the camera's <collision> element's content, as given (over camera_ball)
};

inline std::string gantry_urdf(const GantrySpec& spec = {}) {
  const auto limit = [](double lower, double upper) {
    return "<limit lower=\"" + std::to_string(lower) + "\" upper=\"" + std::to_string(upper) +
           "\" velocity=\"0.5\" effort=\"1\"/>";
  };
  const std::string collision =
      !spec.camera_collision.empty() ? spec.camera_collision
      : spec.camera_ball > 0.0
          ? "<geometry><sphere radius=\"" + std::to_string(spec.camera_ball) + "\"/></geometry>"
          : "";
  const std::string camera =
      collision.empty() ? "<link name=\"camera\"/>"
                        : "<link name=\"camera\"><collision>" + collision + "</collision></link>";
  return R"(<?xml version="1.0"?>
<robot name="gantry">
  <link name="base"/><link name="x"/><link name="y"/>)" +
         camera + R"(
  <joint name="jx" type="prismatic"><parent link="base"/><child link="x"/><axis xyz="1 0 0"/>)" +
         limit(-spec.xy_range, spec.xy_range) + R"(</joint>
  <joint name="jy" type="prismatic"><parent link="x"/><child link="y"/><axis xyz="0 1 0"/>)" +
         limit(-spec.xy_range, spec.xy_range) + R"(</joint>
  <joint name="jz" type="prismatic"><parent link="y"/><child link="camera"/><axis xyz="0 0 1"/>)" +
         limit(spec.z_lower, spec.z_upper) + R"(</joint>
</robot>
)";
}

inline planning::RobotModel gantry_robot(const GantrySpec& spec = {}) {
  planning::SensorMount m;
  m.sensor_link = "camera";
  m.field_of_view = {.horizontal_fov = 2.5, .vertical_fov = 2.5};
  return planning::RobotModel::from_urdf_string(gantry_urdf(spec), "gantry.urdf", ".", m);
}

inline planning::SensorMount mount_on(const std::string& sensor_link,
                                      const std::string& base_link = "") {
  planning::SensorMount m;
  m.base_link = base_link;
  m.sensor_link = sensor_link;
  m.X_LC.translation() = Eigen::Vector3d(0.0, 0.0, 0.05);
  return m;
}

inline std::filesystem::path shared_data() {
  return std::filesystem::path(SIGHTLINE_SOURCE_DIR) / ".." / "shared" / "data";
}

/// The shared UR5 and IRB 6600 with their package maps, or nullopt when the data is absent.
struct SharedRobot {
  std::string name;
  std::filesystem::path urdf;
  planning::PackageMap packages;
  std::string sensor_link;
};

inline std::vector<SharedRobot> shared_robots() {
  const auto robots = shared_data() / "robots";
  if (!std::filesystem::exists(robots)) return {};
  return {{"ur5",
           robots / "ur_ur5" / "ur5_robot.urdf",
           {{"ur_description", robots / "ur_ur5"}},
           "tool0"},
          {"irb6600",
           robots / "abb_irb6600_225_255" / "irb6600_225_255.urdf",
           {{"abb_irb6600_support", robots / "abb_irb6600_225_255"}},
           "tool0"}};
}

}  // namespace sightline::test
