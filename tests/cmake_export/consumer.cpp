// Uses the installed headers and libraries: a box between a point and a target hides it, and a
// one-joint robot turns its sensor.
#include <sightline/geometry/mesh_builders.hpp>
#include <sightline/geometry/occlusion_boundary.hpp>
#include <sightline/planning/robot_model.hpp>

int main() {
  using namespace sightline;
  const geometry::OcclusionBoundary boundary({{"box", geometry::make_box({-1, -1, -1}, {1, 1, 1})}},
                                             {{0.0, 0.0, 3.0}}, {});
  const bool hidden = !boundary.visible({0.0, 0.0, -3.0}, 0);
  const bool seen = boundary.visible({4.0, 0.0, -3.0}, 0);
  planning::SensorMount mount;
  mount.sensor_link = "arm";
  const auto robot = planning::RobotModel::from_urdf_string(
      "<robot name='r'><link name='base'/><link name='arm'/>"
      "<joint name='j' type='revolute'><parent link='base'/><child link='arm'/><axis xyz='0 0 1'/>"
      "<origin xyz='1 0 0'/><limit lower='-1' upper='1' effort='1' velocity='1'/></joint></robot>",
      "inline", ".", mount);
  const bool moved =
      robot.dof() == 1 && robot.sensor_pose(Eigen::VectorXd::Zero(1)).translation().x() == 1.0;
  return hidden && seen && moved && boundary.stats().components == 1 ? 0 : 1;
}
