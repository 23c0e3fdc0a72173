// The 3D viewer page: the data as JSON, the page around it.

#include "sightline/viewer/viewer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <unordered_map>

#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/frustum.hpp"
#include "sightline/geometry/mesh_builders.hpp"
#include "sightline/geometry/mesh_io.hpp"
#include "viewer_assets_internal.hpp"

namespace sightline::viewer {
namespace {

using nlohmann::json;

// Rounded so that the page stays small: 0.1 mm for coordinates, 1e-5 for unit quaternions.
double rounded(double v, double step) { return std::round(v / step) * step; }
constexpr double kPositionStep = 1e-4;  // [m]
constexpr double kRotationStep = 1e-5;  // quaternion components
constexpr double kTimeStep = 1e-4;      // [s]

json point_json(const Eigen::Vector3d& p) {
  return {rounded(p.x(), kPositionStep), rounded(p.y(), kPositionStep),
          rounded(p.z(), kPositionStep)};
}

// x, y, z, qx, qy, qz, qw (three.js's order), appended to `out`.
void append_pose(json& out, const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.rotation());
  for (int i = 0; i < 3; ++i) out.push_back(rounded(X.translation()[i], kPositionStep));
  for (double c : {q.x(), q.y(), q.z(), q.w()}) out.push_back(rounded(c, kRotationStep));
}

// Vertex clustering on a grid: vertices in one cell become their mean, faces that collapse are
// dropped. The grid is refined (from 2 cells across, by 1.25 a step) while the result keeps at
// most max_triangles faces; the finest such result is returned.
geometry::TriangleMesh simplified(const geometry::TriangleMesh& mesh, std::size_t max_triangles) {
  if (mesh.triangles.size() <= max_triangles || max_triangles == 0) return mesh;
  const auto box = geometry::bounding_box(mesh);
  const double extent = std::max(box.sizes().maxCoeff(), 1e-9);
  geometry::TriangleMesh best;
  for (double cells = 2.0;; cells *= 1.25) {
    const double cell = extent / cells;
    std::map<std::array<long, 3>, std::uint32_t> index;
    std::vector<std::uint32_t> remap(mesh.vertices.size());
    geometry::TriangleMesh out;
    std::vector<int> counts;
    for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
      const Eigen::Vector3d c = (mesh.vertices[v] - box.min()) / cell;
      const std::array<long, 3> key{std::lround(std::floor(c.x())), std::lround(std::floor(c.y())),
                                    std::lround(std::floor(c.z()))};
      auto [it, added] = index.emplace(key, static_cast<std::uint32_t>(out.vertices.size()));
      if (added) {
        out.vertices.push_back(Eigen::Vector3d::Zero());
        counts.push_back(0);
      }
      out.vertices[it->second] += mesh.vertices[v];
      ++counts[it->second];
      remap[v] = it->second;
    }
    for (std::size_t v = 0; v < out.vertices.size(); ++v) out.vertices[v] /= counts[v];
    for (const auto& t : mesh.triangles) {
      const std::array<std::uint32_t, 3> r{remap[t[0]], remap[t[1]], remap[t[2]]};
      if (r[0] != r[1] && r[1] != r[2] && r[0] != r[2]) out.triangles.push_back(r);
    }
    // Past the original's resolution the count can only grow back to the original's.
    if (out.triangles.size() > max_triangles) return best.empty() ? out : best;
    best = std::move(out);
  }
}

json mesh_json(const geometry::TriangleMesh& mesh) {
  json vertices = json::array(), triangles = json::array();
  for (const auto& v : mesh.vertices) {
    for (int i = 0; i < 3; ++i) vertices.push_back(rounded(v[i], kPositionStep));
  }
  for (const auto& t : mesh.triangles) {
    for (auto i : t) triangles.push_back(i);
  }
  return {{"vertices", vertices}, {"triangles", triangles}};
}

// A closed polygonal surface of revolution around z: a cylinder (two rings) or a sphere.
geometry::TriangleMesh revolved(const std::vector<std::pair<double, double>>& rings, int segments) {
  // rings: (radius, z); first and last get a centre point each (a cap or a pole).
  geometry::TriangleMesh m;
  const auto ring_count = static_cast<std::uint32_t>(rings.size());
  const auto s = static_cast<std::uint32_t>(segments);
  for (const auto& [r, z] : rings) {
    for (std::uint32_t k = 0; k < s; ++k) {
      const double a = 2.0 * std::numbers::pi * k / s;
      m.vertices.emplace_back(r * std::cos(a), r * std::sin(a), z);
    }
  }
  const auto bottom = static_cast<std::uint32_t>(m.vertices.size());
  m.vertices.emplace_back(0.0, 0.0, rings.front().second);
  m.vertices.emplace_back(0.0, 0.0, rings.back().second);
  for (std::uint32_t i = 0; i + 1 < ring_count; ++i) {
    for (std::uint32_t k = 0; k < s; ++k) {
      const std::uint32_t a = i * s + k, b = i * s + (k + 1) % s, c = a + s, d = b + s;
      m.triangles.push_back({a, b, d});
      m.triangles.push_back({a, d, c});
    }
  }
  for (std::uint32_t k = 0; k < s; ++k) {
    m.triangles.push_back({bottom, (k + 1) % s, k});
    const std::uint32_t top = (ring_count - 1) * s;
    m.triangles.push_back({bottom + 1, top + k, top + (k + 1) % s});
  }
  return m;
}

geometry::TriangleMesh shape_mesh(const planning::CollisionShape& shape,
                                  const ViewerOptions& options) {
  using Kind = planning::CollisionShape::Kind;
  const int segments = std::max(options.round_segments, 6);
  geometry::TriangleMesh m;
  switch (shape.kind) {
    case Kind::box:
      m = geometry::make_box(-shape.size / 2, shape.size / 2);
      break;
    case Kind::cylinder:
      m = revolved({{shape.size[0], -shape.size[1] / 2}, {shape.size[0], shape.size[1] / 2}},
                   segments);
      break;
    case Kind::sphere: {
      std::vector<std::pair<double, double>> rings;
      const int n = std::max(segments / 2, 3);
      for (int i = 1; i < n; ++i) {
        const double polar = std::numbers::pi * i / n;
        rings.emplace_back(shape.size[0] * std::sin(polar), -shape.size[0] * std::cos(polar));
      }
      m = revolved(rings, segments);
      m.vertices[m.vertices.size() - 2].z() = -shape.size[0];
      m.vertices.back().z() = shape.size[0];
      break;
    }
    case Kind::mesh:
      m = simplified(geometry::read_mesh(shape.mesh_file).mesh, options.max_mesh_triangles);
      for (auto& v : m.vertices) v = v.cwiseProduct(shape.mesh_scale);
      break;
  }
  return geometry::transformed(m, shape.X_LG);
}

// Frame times of a path: evenly spaced, at most frame_period apart, at most max_frames.
std::vector<double> frame_times(const ViewerPath& path, const ViewerOptions& options) {
  const double t0 = path.times.front(), t1 = path.times.back();
  if (!(t1 > t0)) return {t0};
  const double period = options.frame_period > 0 ? options.frame_period : 0.04;
  const double wanted = 1.0 + std::ceil((t1 - t0) / period - 1e-9);
  const auto n = static_cast<std::size_t>(
      std::clamp(wanted, 2.0, static_cast<double>(std::max<std::size_t>(options.max_frames, 2))));
  std::vector<double> t(n);
  for (std::size_t k = 0; k < n; ++k)
    t[k] = t0 + (t1 - t0) * static_cast<double>(k) / static_cast<double>(n - 1);
  return t;
}

void check_path(const ViewerPath& path, const planning::RobotModel& robot) {
  const std::string name = "path " + path.name;
  if (path.configurations.empty()) throw InputError(name + ": no configurations");
  if (path.times.size() != path.configurations.size()) {
    throw InputError(name + ": " + std::to_string(path.times.size()) + " times for " +
                     std::to_string(path.configurations.size()) + " configurations");
  }
  for (std::size_t i = 0; i < path.times.size(); ++i) {
    const std::string what = name + ", configuration " + std::to_string(i + 1);
    if (!std::isfinite(path.times[i]) || (i > 0 && path.times[i] < path.times[i - 1]))
      throw InputError(what + ": its time is not finite or earlier than the one before");
    if (static_cast<std::size_t>(path.configurations[i].size()) != robot.dof()) {
      throw InputError(what + " has " + std::to_string(path.configurations[i].size()) +
                       " joint values, the robot (" + robot.name() + ") has " +
                       std::to_string(robot.dof()) + " degrees of freedom");
    }
    robot.check_configuration(path.configurations[i], what);
  }
}

// The configuration of `path` at time t (linear in joint space between its samples).
Eigen::VectorXd configuration_at(const ViewerPath& path, const planning::RobotModel& robot,
                                 double t, std::size_t& cursor) {
  const auto& times = path.times;
  while (cursor + 1 < times.size() && times[cursor + 1] <= t) ++cursor;
  if (cursor + 1 >= times.size() || times[cursor + 1] <= times[cursor])
    return path.configurations[cursor];
  const double s = std::clamp((t - times[cursor]) / (times[cursor + 1] - times[cursor]), 0.0, 1.0);
  const Eigen::VectorXd& qa = path.configurations[cursor];
  const Eigen::VectorXd qb = robot.nearest_equivalent(qa, path.configurations[cursor + 1]);
  return (1 - s) * qa + s * qb;
}

enum class Sight : int { seen = 0, occluded = 1, out_of_view = 2, both = 3 };

Sight sight(const ViewerInputs& in, const geometry::CameraFrustum& frustum,
            const ViewerOptions& options, const Eigen::Isometry3d& X_WS) {
  const bool occluded = in.boundary && !in.boundary->visible(X_WS.translation(), in.target);
  const bool out = options.field_of_view && !frustum.contains(X_WS.inverse() * in.target_W);
  if (occluded && out) return Sight::both;
  if (occluded) return Sight::occluded;
  return out ? Sight::out_of_view : Sight::seen;
}

// `text` made safe inside an HTML <script> element: no "</script" or "<!--" can end or confuse
// it. In JSON and in JavaScript strings and regular expressions "<\/" reads as "</" and
// "<\u0021" as "<!".
std::string script_safe(std::string text) {
  for (std::size_t at = 0; (at = text.find("</", at)) != std::string::npos; at += 3)
    text.replace(at, 2, "<\\/");
  for (std::size_t at = 0; (at = text.find("<!--", at)) != std::string::npos; at += 9)
    text.replace(at, 4, "<\\u0021--");
  return text;
}

std::string html_escaped(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string read_three(const std::filesystem::path& configured) {
  const auto file = configured.empty() ? default_three_module() : configured;
  std::ifstream in(file, std::ios::binary);
  if (!in || std::filesystem::is_directory(file)) {
    throw FileError(file.string() +
                    ": three.js is not installed (the viewer inlines it into the page); run "
                    "scripts/install-deps, which runs npm ci in apps/viewer/web");
  }
  std::stringstream text;
  text << in.rdbuf();
  std::string source = text.str();
  // The page loads it as one module from a blob: a build that imports other files cannot work.
  if (source.find("from\"./") != std::string::npos || source.find("from './") != std::string::npos)
    throw InputError(file.string() +
                     ": this three.js build imports other files; use the version "
                     "pinned in apps/viewer/web/package.json");
  return source;
}

}  // namespace

std::filesystem::path default_three_module() { return internal::kThreeModule; }

std::string viewer_data(const ViewerInputs& in, const ViewerOptions& options) {
  if (in.robot == nullptr) throw InputError("viewer: no robot");
  const planning::RobotModel& robot = *in.robot;
  if (in.boundary && in.target >= in.boundary->targets().size())
    throw InputError("viewer: target " + std::to_string(in.target) + " is not one of the " +
                     std::to_string(in.boundary->targets().size()) + " targets of the boundary");
  for (const auto& p : in.paths) check_path(p, robot);
  const geometry::CameraFrustum frustum(robot.mount().field_of_view);

  json meshes = json::array();
  auto add_meshes = [&](const std::vector<geometry::Occluder>& objects, const char* kind) {
    for (const auto& o : objects) {
      json m = mesh_json(simplified(o.mesh, options.max_mesh_triangles));
      m["name"] = o.id;
      m["kind"] = kind;
      meshes.push_back(std::move(m));
    }
  };
  add_meshes(in.occluders, "occluder");
  add_meshes(in.obstacles, "obstacle");

  json boundary = nullptr;
  if (in.boundary) {
    const auto surface = in.boundary->surface();
    boundary = json::object();
    using Kind = geometry::OcclusionBoundary::FaceKind;
    for (auto [kind, name] :
         {std::pair{Kind::front, "front"}, std::pair{Kind::separating, "separating"},
          std::pair{Kind::cap, "cap"}}) {
      geometry::TriangleMesh part;
      std::unordered_map<std::uint32_t, std::uint32_t> index;
      for (std::size_t f = 0; f < surface.mesh.triangles.size(); ++f) {
        if (surface.kinds[f] != kind) continue;
        std::array<std::uint32_t, 3> t{};
        for (int k = 0; k < 3; ++k) {
          const auto v = surface.mesh.triangles[f][static_cast<std::size_t>(k)];
          auto [it, added] = index.emplace(v, static_cast<std::uint32_t>(part.vertices.size()));
          if (added) part.vertices.push_back(surface.mesh.vertices[v]);
          t[static_cast<std::size_t>(k)] = it->second;
        }
        part.triangles.push_back(t);
      }
      boundary[name] = mesh_json(part);
    }
  }

  json roadmap = json::array();
  for (const auto& p : in.roadmap_W) {
    for (int i = 0; i < 3; ++i) roadmap.push_back(rounded(p[i], kPositionStep));
  }

  // The links that have geometry, each as one mesh in its own frame.
  json links = json::array();
  std::vector<std::size_t> shown;
  for (std::size_t l = 0; l < robot.links().size(); ++l) {
    const auto& link = robot.links()[l];
    if (link.collision.empty()) continue;
    geometry::TriangleMesh merged;
    for (const auto& shape : link.collision) geometry::append(merged, shape_mesh(shape, options));
    json m = mesh_json(merged);
    m["name"] = link.name;
    links.push_back(std::move(m));
    shown.push_back(l);
  }

  std::vector<Eigen::Isometry3d> X_WL(robot.links().size());
  auto frame = [&](const Eigen::VectorXd& q, json& link_poses, json& sensor_poses, json& sights) {
    robot.link_poses(q, X_WL);
    for (std::size_t l : shown) append_pose(link_poses, X_WL[l]);
    const Eigen::Isometry3d X_WS = robot.sensor_pose(q);
    append_pose(sensor_poses, X_WS);
    sights.push_back(static_cast<int>(sight(in, frustum, options, X_WS)));
  };

  json paths = json::array();
  for (const auto& path : in.paths) {
    json times = json::array(), link_poses = json::array(), sensor_poses = json::array(),
         sights = json::array();
    std::size_t cursor = 0;
    for (double t : frame_times(path, options)) {
      times.push_back(rounded(t, kTimeStep));
      frame(configuration_at(path, robot, t, cursor), link_poses, sensor_poses, sights);
    }
    paths.push_back({{"name", path.name},
                     {"times", times},
                     {"link_poses", link_poses},
                     {"sensor_poses", sensor_poses},
                     {"sight", sights}});
  }
  Eigen::VectorXd home = in.home;
  if (home.size() == 0) {
    home = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(robot.dof()));
    for (std::size_t j = 0; j < robot.dof(); ++j) {
      home[static_cast<Eigen::Index>(j)] =
          std::clamp(0.0, robot.joints()[j].lower, robot.joints()[j].upper);
    }
  }
  robot.check_configuration(home, "viewer: home configuration");
  json home_frame{
      {"link_poses", json::array()}, {"sensor_poses", json::array()}, {"sight", json::array()}};
  frame(home, home_frame["link_poses"], home_frame["sensor_poses"], home_frame["sight"]);

  const auto& fov = robot.mount().field_of_view;
  json data{{"format", "sightline-viewer"},
            {"version", 1},
            {"title", options.title},
            {"target", point_json(in.target_W)},
            {"meshes", meshes},
            {"boundary", boundary},
            {"roadmap", roadmap},
            {"robot", {{"name", robot.name()}, {"links", links}}},
            {"camera",
             {{"horizontal_fov", fov.horizontal_fov},
              {"vertical_fov", fov.vertical_fov},
              {"near", fov.near},
              {"far", std::isfinite(fov.far) ? json(fov.far) : json(nullptr)}}},
            {"field_of_view", options.field_of_view},
            {"home", home_frame},
            {"paths", paths}};
  return data.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string viewer_page(const ViewerInputs& inputs, const ViewerOptions& options) {
  const std::string data = viewer_data(inputs, options);
  const std::string three = read_three(options.three_module);
  std::string page;
  page.reserve(data.size() + three.size() + 32768);
  page += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>";
  page += html_escaped(options.title);
  page += "</title>\n<style>\n";
  page += internal::kViewerCss;
  page += "</style>\n</head>\n<body>\n";
  page += internal::kViewerBody;
  page += "<script type=\"application/json\" id=\"sightline-data\">";
  page += script_safe(data);
  page += "</script>\n<script type=\"text/plain\" id=\"three-module\">";
  page += script_safe(three);
  page += "</script>\n<script type=\"module\">\n";
  page += script_safe(internal::kViewerJs);
  page += "</script>\n</body>\n</html>\n";
  return page;
}

void write_viewer_page(const std::filesystem::path& file, const ViewerInputs& inputs,
                       const ViewerOptions& options) {
  const std::string page = viewer_page(inputs, options);  // every error before the file
  write_file_atomically(file, [&](std::ostream& os) { os << page; });
}

}  // namespace sightline::viewer
