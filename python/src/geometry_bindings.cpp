// Meshes, occluders, the occlusion boundary and the line-of-sight oracle.

#include <sstream>

#include "bindings.hpp"
#include "sightline/geometry/frustum.hpp"
#include "sightline/geometry/line_of_sight.hpp"
#include "sightline/geometry/mesh.hpp"
#include "sightline/geometry/mesh_io.hpp"
#include "sightline/geometry/occlusion_boundary.hpp"
#include "sightline/geometry/scene.hpp"

namespace sightline::python {
namespace {

using geometry::Occluder;
using geometry::OcclusionBoundary;
using geometry::TriangleMesh;

using IndexArray = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;

TriangleMesh make_mesh(const DoubleArray& vertices, const IndexArray& triangles) {
  TriangleMesh mesh;
  if (vertices.size() > 0) mesh.vertices = to_points(vertices, "vertices");
  if (triangles.size() == 0) return mesh;
  if (triangles.ndim() != 2 || triangles.shape(1) != 3) {
    throw InputError("triangles: expected an (M, 3) array of vertex indices");
  }
  const auto n = static_cast<std::size_t>(triangles.shape(0));
  const std::int64_t* t = triangles.data();
  mesh.triangles.resize(n);
  for (std::size_t f = 0; f < n; ++f) {
    for (std::size_t k = 0; k < 3; ++k) {
      const std::int64_t v = t[3 * f + k];
      if (v < 0 || static_cast<std::size_t>(v) >= mesh.vertices.size()) {
        throw InputError("triangles: triangle " + std::to_string(f) + " names vertex " +
                         std::to_string(v) + " of " + std::to_string(mesh.vertices.size()));
      }
      mesh.triangles[f][k] = static_cast<std::uint32_t>(v);
    }
  }
  return mesh;
}

py::array_t<std::int64_t> triangle_array(const TriangleMesh& mesh) {
  py::array_t<std::int64_t> a({static_cast<py::ssize_t>(mesh.triangles.size()), py::ssize_t{3}});
  auto r = a.mutable_unchecked<2>();
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      r(static_cast<py::ssize_t>(f), k) = mesh.triangles[f][static_cast<std::size_t>(k)];
    }
  }
  return a;
}

std::string mesh_repr(const TriangleMesh& mesh) {
  return "TriangleMesh(" + std::to_string(mesh.vertices.size()) + " vertices, " +
         std::to_string(mesh.triangles.size()) + " triangles)";
}

// Applies f(point) to every point of (N, 3) (or (3,)) with the GIL released; a (3,) point gives
// a scalar.
template <class T, class F>
py::object map_points(const DoubleArray& points, const char* what, F f) {
  const bool one = points.ndim() == 1;
  const std::vector<Eigen::Vector3d> p = to_points(points, what);
  py::array_t<T> out(static_cast<py::ssize_t>(p.size()));
  T* o = out.mutable_data();
  {
    py::gil_scoped_release release;
    for (std::size_t i = 0; i < p.size(); ++i) o[i] = f(p[i]);
  }
  if (one) return py::cast(o[0]);
  return out;
}

void check_target(const OcclusionBoundary& b, std::size_t target) {
  if (target >= b.targets().size()) {
    throw InputError("target " + std::to_string(target) + ": the boundary has " +
                     std::to_string(b.targets().size()) + " target(s)");
  }
}

}  // namespace

void init_geometry(py::module_& m) {
  py::class_<TriangleMesh>(m, "TriangleMesh",
                           "An indexed triangle mesh in metres; faces counter-clockwise seen "
                           "from outside once validated.")
      .def(py::init(&make_mesh), py::arg("vertices") = DoubleArray(),
           py::arg("triangles") = IndexArray(),
           "From an (N, 3) array of vertices and an (M, 3) array of vertex indices.")
      .def_property_readonly(
          "vertices", [](const TriangleMesh& mesh) { return from_points(mesh.vertices); },
          "(N, 3) float64 array (a copy)")
      .def_property_readonly("triangles", &triangle_array, "(M, 3) int64 array (a copy)")
      .def("empty", &TriangleMesh::empty)
      .def(
          "bounding_box",
          [](const TriangleMesh& mesh) {
            const auto box = geometry::bounding_box(mesh);
            return py::make_tuple(Eigen::Vector3d(box.min()), Eigen::Vector3d(box.max()));
          },
          "(min, max) corners of the axis-aligned bounding box")
      .def("is_closed", &geometry::is_closed)
      .def("signed_volume", &geometry::signed_volume, "[m^3], positive when closed and outward")
      .def("transformed", &geometry::transformed, py::arg("X"),
           "The mesh with every vertex mapped by the 4x4 pose X.")
      .def("connected_parts", &geometry::connected_parts)
      .def("__len__", [](const TriangleMesh& mesh) { return mesh.triangles.size(); })
      .def("__repr__", &mesh_repr);

  py::class_<geometry::ValidatedMesh>(m, "ValidatedMesh",
                                      "A validated mesh and what validation did to it.")
      .def_readonly("mesh", &geometry::ValidatedMesh::mesh)
      .def_readonly("closed", &geometry::ValidatedMesh::closed)
      .def_property_readonly("diagnostics",
                             [](const geometry::ValidatedMesh& v) {
                               std::vector<std::string> lines;
                               for (const auto& d : v.diagnostics) lines.push_back(d.message);
                               return lines;
                             })
      .def("__repr__", [](const geometry::ValidatedMesh& v) {
        return "ValidatedMesh(" + mesh_repr(v.mesh) + ", closed=" + (v.closed ? "True" : "False") +
               ", " + std::to_string(v.diagnostics.size()) + " diagnostics)";
      });

  m.def("read_mesh", py::overload_cast<const std::filesystem::path&>(&geometry::read_mesh),
        py::arg("path"),
        "Reads and validates a mesh file (OFF, PLY, OBJ, STL by extension). Raises FileError or "
        "InputError naming the file.");
  m.def("validate_mesh",
        py::overload_cast<const TriangleMesh&, std::string_view>(&geometry::validate_mesh),
        py::arg("mesh"), py::arg("source") = "mesh",
        "Validates and repairs a mesh (orientation, degenerate faces, non-manifold vertices).");
  m.def("write_mesh", &geometry::write_mesh, py::arg("path"), py::arg("mesh"),
        "Writes a mesh in the format of the path's extension, atomically.");

  py::class_<Occluder>(m, "Occluder", "An object that blocks the line of sight, with a stable id.")
      .def(py::init([](std::string id, TriangleMesh mesh) {
             return Occluder{std::move(id), std::move(mesh)};
           }),
           py::arg("id"), py::arg("mesh"))
      .def_readwrite("id", &Occluder::id)
      .def_readwrite("mesh", &Occluder::mesh)
      .def("__repr__",
           [](const Occluder& o) { return "Occluder('" + o.id + "', " + mesh_repr(o.mesh) + ")"; });

  py::class_<geometry::CameraFrustum::Options>(m, "FieldOfView",
                                               "The camera frustum: full opening angles [rad] "
                                               "and range [m]; the camera looks along +z.")
      .def(py::init<>())
      .def_readwrite("horizontal", &geometry::CameraFrustum::Options::horizontal_fov)
      .def_readwrite("vertical", &geometry::CameraFrustum::Options::vertical_fov)
      .def_readwrite("near", &geometry::CameraFrustum::Options::near)
      .def_readwrite("far", &geometry::CameraFrustum::Options::far)
      .def("__repr__", [](const geometry::CameraFrustum::Options& o) {
        std::ostringstream s;
        s << "FieldOfView(horizontal=" << o.horizontal_fov << ", vertical=" << o.vertical_fov
          << ", near=" << o.near << ", far=" << o.far << ")";
        return s.str();
      });

  py::class_<OcclusionBoundary> boundary(
      m, "OcclusionBoundary",
      "The occlusion boundary of targets among occluder meshes (Baumann 2009, 3.5) and its exact "
      "queries: visible(points), distance(points), closest, crossings.");
  py::enum_<OcclusionBoundary::FaceKind>(boundary, "FaceKind")
      .value("front", OcclusionBoundary::FaceKind::front)
      .value("separating", OcclusionBoundary::FaceKind::separating)
      .value("cap", OcclusionBoundary::FaceKind::cap);
  py::class_<OcclusionBoundary::Stats>(boundary, "Stats")
      .def_readonly("occluders", &OcclusionBoundary::Stats::occluders)
      .def_readonly("targets", &OcclusionBoundary::Stats::targets)
      .def_readonly("components", &OcclusionBoundary::Stats::components)
      .def_readonly("front_faces", &OcclusionBoundary::Stats::front_faces)
      .def_readonly("separating_faces", &OcclusionBoundary::Stats::separating_faces)
      .def_readonly("cap_faces", &OcclusionBoundary::Stats::cap_faces)
      .def_readonly("triangles", &OcclusionBoundary::Stats::triangles)
      .def_property_readonly("polygons", &OcclusionBoundary::Stats::polygons)
      .def("__repr__", [](const OcclusionBoundary::Stats& s) {
        return "Stats(components=" + std::to_string(s.components) +
               ", front_faces=" + std::to_string(s.front_faces) +
               ", separating_faces=" + std::to_string(s.separating_faces) +
               ", polygons=" + std::to_string(s.polygons()) + ")";
      });
  py::class_<OcclusionBoundary::Closest>(boundary, "Closest")
      .def_readonly("point", &OcclusionBoundary::Closest::point_W)
      .def_readonly("distance", &OcclusionBoundary::Closest::distance)
      .def_readonly("component", &OcclusionBoundary::Closest::component)
      .def_readonly("triangle", &OcclusionBoundary::Closest::triangle)
      .def("__repr__", [](const OcclusionBoundary::Closest& c) {
        return "Closest(distance=" + std::to_string(c.distance) + ")";
      });
  py::class_<OcclusionBoundary::Crossing>(boundary, "Crossing")
      .def_readonly("s", &OcclusionBoundary::Crossing::s)
      .def_readonly("point", &OcclusionBoundary::Crossing::point_W)
      .def_readonly("component", &OcclusionBoundary::Crossing::component)
      .def_readonly("kind", &OcclusionBoundary::Crossing::kind);

  boundary
      .def(py::init([](std::vector<Occluder> occluders, const DoubleArray& targets, double radius,
                       bool caps) {
             const auto t = to_points(targets, "targets");
             Interruptible interrupt;
             return interrupt.run([&] {
               return OcclusionBoundary(
                   std::move(occluders), t,
                   {.radius = radius, .caps = caps, .cancelled = interrupt.hook()});
             });
           }),
           py::arg("occluders"), py::arg("targets"), py::arg("radius") = 5.0,
           py::arg("caps") = false,
           "Builds the boundary of every target (an (N, 3) array or one point) among the "
           "occluders; `radius` [m] is how far the separating faces reach.")
      .def(
          "distance",
          [](const OcclusionBoundary& b, const DoubleArray& points, std::optional<std::size_t> t) {
            if (t) check_target(b, *t);
            return map_points<double>(points, "points", [&](const Eigen::Vector3d& p) {
              return t ? b.distance(p, *t) : b.distance(p);
            });
          },
          py::arg("points"), py::arg("target") = py::none(),
          "Distance [m] from each point ((N, 3) -> (N,), (3,) -> float) to the nearest boundary "
          "triangle (of any target, or of `target`).")
      .def(
          "visible",
          [](const OcclusionBoundary& b, const DoubleArray& points, std::size_t t) {
            check_target(b, t);
            return map_points<bool>(points, "points",
                                    [&](const Eigen::Vector3d& p) { return b.visible(p, t); });
          },
          py::arg("points"), py::arg("target") = 0,
          "Whether each point sees the target (exact): (N, 3) -> bool (N,), (3,) -> bool.")
      .def(
          "shadow_depth",
          [](const OcclusionBoundary& b, const DoubleArray& points, std::size_t t) {
            check_target(b, t);
            return map_points<std::int64_t>(points, "points", [&](const Eigen::Vector3d& p) {
              return static_cast<std::int64_t>(b.shadow_depth(p, t));
            });
          },
          py::arg("points"), py::arg("target") = 0,
          "The number of shadow volumes containing each point.")
      .def(
          "closest",
          [](const OcclusionBoundary& b, const Eigen::Vector3d& p) { return b.closest(p); },
          py::arg("point"), "The nearest boundary point of any target.")
      .def("crossings", &OcclusionBoundary::crossings, py::arg("a"), py::arg("b"),
           "Every crossing of the segment a-b with the boundary, sorted by s.")
      .def(
          "set_occluder",
          [](OcclusionBoundary& b, Occluder o) {
            py::gil_scoped_release release;
            return b.set_occluder(std::move(o));
          },
          py::arg("occluder"), "Adds or replaces an occluder; returns its component count.")
      .def("remove_occluder", &OcclusionBoundary::remove_occluder, py::arg("id"))
      .def_property_readonly("stats", &OcclusionBoundary::stats)
      .def_property_readonly("targets",
                             [](const OcclusionBoundary& b) { return from_points(b.targets()); })
      .def_property_readonly("radius",
                             [](const OcclusionBoundary& b) { return b.options().radius; })
      .def(
          "surface",
          [](const OcclusionBoundary& b) {
            auto s = b.surface();
            py::array_t<std::uint8_t> kinds(static_cast<py::ssize_t>(s.kinds.size()));
            py::array_t<std::uint32_t> components(static_cast<py::ssize_t>(s.components.size()));
            for (std::size_t i = 0; i < s.kinds.size(); ++i) {
              kinds.mutable_data()[i] = static_cast<std::uint8_t>(s.kinds[i]);
              components.mutable_data()[i] = s.components[i];
            }
            return py::make_tuple(std::move(s.mesh), kinds, components);
          },
          "(mesh, kinds, components): the boundary as one triangle soup, the FaceKind value "
          "(0 front, 1 separating, 2 cap) and component of each triangle.")
      .def("__repr__", [](const OcclusionBoundary& b) {
        const auto s = b.stats();
        return "OcclusionBoundary(" + std::to_string(s.occluders) + " occluders, " +
               std::to_string(s.targets) + " targets, " + std::to_string(s.components) +
               " components, " + std::to_string(s.polygons()) + " polygons)";
      });

  py::class_<geometry::LineOfSightOracle>(
      m, "LineOfSightOracle", "Ray casting against the occluders: the dense evaluator's oracle.")
      .def(py::init<const std::vector<Occluder>&>(), py::arg("occluders"))
      .def(
          "occluded",
          [](const geometry::LineOfSightOracle& o, const DoubleArray& points,
             const Eigen::Vector3d& target) {
            return map_points<bool>(
                points, "points", [&](const Eigen::Vector3d& p) { return o.occluded(p, target); });
          },
          py::arg("points"), py::arg("target"),
          "Whether the segment from each point to the target touches an occluding face.");
}

}  // namespace sightline::python
