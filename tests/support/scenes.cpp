#include "scenes.hpp"

#include <Eigen/Geometry>
#include <numbers>

#include "sightline/geometry/mesh_builders.hpp"

namespace sightline::test {
namespace {

using Eigen::Vector3d;
using geometry::Polygon2;
using geometry::TriangleMesh;

Polygon2 rect(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

// The squared-off S of experiment 3, as one simple polygon (the cut-out).
Polygon2 s_cutout() {
  return {{-0.25, 0.25},  {0.25, 0.25},  {0.25, 0.10},  {-0.15, 0.10},
          {-0.15, 0.05},  {0.25, 0.05},  {0.25, -0.25}, {-0.25, -0.25},
          {-0.25, -0.10}, {0.15, -0.10}, {0.15, -0.05}, {-0.25, -0.05}};
}

TriangleMesh s_panel_mesh(double z) {
  return geometry::extrude_polygon(rect(-0.35, -0.35, 0.35, 0.35), {s_cutout()}, z, z + 0.01);
}

// A wall drawn in (u, v) and extruded in w, turned so that (u, v, w) -> `axes`.
TriangleMesh wall(const Polygon2& outline, const std::vector<Polygon2>& holes, double w0, double w1,
                  const Eigen::Matrix3d& axes) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = axes;
  return geometry::transformed(geometry::extrude_polygon(outline, holes, w0, w1), X);
}

}  // namespace

TestScene box_scene() {
  TestScene s{"box", {}, {}, {}};
  s.occluders.push_back({"box", geometry::make_box({-0.2, -0.2, 0.3}, {0.2, 0.2, 0.7})});
  s.targets.push_back({0.45, 0.6, 1.3});
  s.sample_box = Eigen::AlignedBox3d(Vector3d(-1.5, -1.5, -1.0), Vector3d(1.5, 1.5, 1.2));
  return s;
}

TestScene s_panel_scene() {
  TestScene s{"s_panel", {}, {}, {}};
  s.occluders.push_back({"panel", s_panel_mesh(1.2)});
  s.targets.push_back({0.02, 0.01, 1.8});
  s.sample_box = Eigen::AlignedBox3d(Vector3d(-1.2, -1.2, 0.0), Vector3d(1.2, 1.2, 1.19));
  return s;
}

TestScene car_body_scene() {
  TestScene s{"car_body", {}, {}, {}};
  const double x0 = -2.0, x1 = 2.0, y0 = -0.9, y1 = 0.9, z0 = 0.3, z1 = 1.7, w = 0.04;
  // (u, v, w) -> (x, z, -y): a side wall drawn in x-z, extruded across y.
  Eigen::Matrix3d side;
  side << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  // (u, v, w) -> (y, z, x): a front or back wall drawn in y-z, extruded along x.
  Eigen::Matrix3d end;
  end << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  const std::vector<Polygon2> side_openings{rect(-1.6, 1.1, -0.3, 1.55), rect(0.1, 1.1, 1.4, 1.55),
                                            rect(-1.2, 0.45, -0.4, 1.0)};
  const Polygon2 side_outline = rect(x0 + w, z0 + w, x1 - w, z1 - w);
  s.occluders.push_back({"floor", geometry::make_box({x0, y0, z0}, {x1, y1, z0 + w})});
  s.occluders.push_back({"roof", geometry::make_box({x0, y0, z1 - w}, {x1, y1, z1})});
  // Extruded in w = -y: w in [-y1, -y1 + w] is the wall at y in [y1 - w, y1].
  s.occluders.push_back({"left", wall(side_outline, side_openings, -y1, -y1 + w, side)});
  s.occluders.push_back({"right", wall(side_outline, side_openings, -(y0 + w), -y0, side)});
  const Polygon2 end_outline = rect(y0, z0 + w, y1, z1 - w);
  s.occluders.push_back(
      {"front", wall(end_outline, {rect(-0.7, 1.0, 0.7, 1.55)}, x1 - w, x1, end)});
  s.occluders.push_back({"back", wall(end_outline, {rect(-0.6, 1.1, 0.6, 1.5)}, x0, x0 + w, end)});
  s.targets.push_back({0.3, 0.1, 0.8});
  s.sample_box = Eigen::AlignedBox3d(Vector3d(-3.5, -3.0, 0.0), Vector3d(3.5, 3.0, 3.0));
  return s;
}

TestScene u_shape_scene() {
  TestScene s{"u_shape", {}, {}, {}};
  const Polygon2 u{{-0.3, -0.3}, {0.3, -0.3},  {0.3, 0.3},  {0.2, 0.3},
                   {0.2, -0.1},  {-0.2, -0.1}, {-0.2, 0.3}, {-0.3, 0.3}};
  s.occluders.push_back({"u", geometry::extrude_polygon(u, {}, 0.0, 0.2)});
  s.targets.push_back({1.0, 0.1, 0.3});
  s.sample_box = Eigen::AlignedBox3d(Vector3d(-1.5, -1.0, -0.6), Vector3d(0.5, 1.0, 0.5));
  return s;
}

TestScene three_panels_scene() {
  TestScene s{"three_panels", {}, {}, {}};
  s.occluders.push_back({"panel_a", geometry::make_box({-0.45, 0.60, 0.2}, {-0.05, 0.62, 0.6})});
  s.occluders.push_back({"panel_b", geometry::make_box({-0.15, 0.75, 0.1}, {0.25, 0.77, 0.5})});
  s.occluders.push_back({"panel_c", geometry::make_box({0.10, 0.55, 0.3}, {0.50, 0.57, 0.7})});
  s.targets.push_back({0.0, 1.2, 0.4});
  s.sample_box = Eigen::AlignedBox3d(Vector3d(-1.5, -0.8, -0.6), Vector3d(1.5, 0.54, 1.4));
  return s;
}

TestScene two_targets_scene() {
  TestScene s{"two_targets", {}, {}, {}};
  s.occluders.push_back({"panel", s_panel_mesh(1.2)});
  s.occluders.push_back({"box", geometry::make_box({0.4, -0.1, 0.7}, {0.6, 0.1, 0.9})});
  s.targets.push_back({0.02, 0.01, 1.8});
  s.targets.push_back({0.5, 0.3, 1.5});
  s.sample_box = Eigen::AlignedBox3d(Vector3d(-1.2, -1.2, 0.0), Vector3d(1.2, 1.2, 1.19));
  return s;
}

std::vector<TestScene> all_scenes() {
  return {box_scene(),     s_panel_scene(),      car_body_scene(),
          u_shape_scene(), three_panels_scene(), two_targets_scene()};
}

}  // namespace sightline::test
