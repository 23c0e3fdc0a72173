// Files: robots with their mount files, environments, scene folders, PCD scans, and scene
// building from scans (perception).

#include <sstream>

#include "bindings.hpp"
#include "sightline/files/field_cache.hpp"
#include "sightline/files/robot_files.hpp"
#include "sightline/files/scene_build_config.hpp"
#include "sightline/files/scene_folder.hpp"
#include "sightline/files/scene_inputs.hpp"
#include "sightline/perception/scan.hpp"
#include "sightline/perception/scan_alignment.hpp"
#include "sightline/perception/scene_build.hpp"
#include "sightline/perception/scene_update.hpp"

namespace sightline::python {
namespace {

using namespace sightline::apps;
using perception::SceneBuildOptions;

// A robot loaded from files, with what loading noticed.
struct PyLoadedRobot {
  LoadedRobot robot;
  std::vector<std::string> diagnostics;
};

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) lines.push_back(line);
  }
  return lines;
}

}  // namespace

void init_files(py::module_& m) {
  // --- robots ---------------------------------------------------------------------------------
  py::class_<MountFile>(m, "MountFile", "A sensor mount file (YAML next to the URDF).")
      .def_readonly("mount", &MountFile::mount)
      .def_readonly("allowed_collisions", &MountFile::allowed_collisions)
      .def_readonly("packages", &MountFile::packages)
      .def_readonly("max_acceleration", &MountFile::max_acceleration)
      .def_readonly("joint_max_acceleration", &MountFile::joint_max_acceleration);
  m.def("read_mount_file", &read_mount_file, py::arg("path"));

  py::class_<PyLoadedRobot>(m, "LoadedRobot",
                            "A robot read from its URDF and mount file: `model` (RobotModel), "
                            "`mount` (MountFile) and what loading noticed.")
      .def_property_readonly(
          "model",
          [](const PyLoadedRobot& r) -> const planning::RobotModel& { return r.robot.model; },
          py::return_value_policy::reference_internal)
      .def_property_readonly(
          "mount", [](const PyLoadedRobot& r) -> const MountFile& { return r.robot.mount; },
          py::return_value_policy::reference_internal)
      .def_property_readonly(
          "allowed_collisions",
          [](const PyLoadedRobot& r) { return r.robot.mount.allowed_collisions; })
      .def_readonly("diagnostics", &PyLoadedRobot::diagnostics)
      .def("__repr__", [](const PyLoadedRobot& r) {
        return "LoadedRobot('" + r.robot.model.name() +
               "', dof=" + std::to_string(r.robot.model.dof()) + ")";
      });
  m.def(
      "load_robot",
      [](const std::filesystem::path& urdf, const std::filesystem::path& mount,
         std::vector<std::string> packages) {
        std::ostringstream diagnostics;
        LoadedRobot robot = load_robot({urdf, mount, std::move(packages)}, diagnostics);
        return PyLoadedRobot{std::move(robot), lines_of(diagnostics.str())};
      },
      py::arg("urdf"), py::arg("mount"), py::arg("packages") = std::vector<std::string>{},
      "Reads a URDF and its sensor mount file (packages: 'NAME=DIR' entries, as --package). "
      "Raises InputError naming the file, as the CLI does.");

  // --- environments and scene folders -----------------------------------------------------------
  m.def("read_environment", &read_environment, py::arg("files"),
        "Obstacles from files: meshes (ids from the file stems) and at most one OctoMap .bt.");
  m.def("environment_of", &environment_of, py::arg("files") = std::vector<std::filesystem::path>{},
        py::arg("scene") = std::filesystem::path(),
        "The environment of --env files plus a scene folder's occluders, obstacles and octree.");
  m.def("treat_unknown_as_occupied", &treat_unknown_as_occupied, py::arg("environment"),
        "Makes the octree's unknown space inside its bounds count as occupied.");
  m.def(
      "occluders_of",
      [](const std::vector<std::filesystem::path>& meshes, const std::filesystem::path& scene) {
        std::ostringstream diagnostics;
        return occluders_of(meshes, scene, diagnostics);
      },
      py::arg("meshes") = std::vector<std::filesystem::path>{},
      py::arg("scene") = std::filesystem::path(),
      "The occluders: the mesh files, else the scene folder's (as the CLI's --mesh / --scene).");
  m.def(
      "scene_checker",
      [](const planning::RobotModel& robot, planning::Environment environment,
         const std::vector<std::pair<std::string, std::string>>& allowed_pairs,
         planning::CollisionMethod method, const std::filesystem::path& scene) {
        py::gil_scoped_release release;
        return scene_checker(robot, std::move(environment), allowed_pairs, method, scene);
      },
      py::arg("robot"), py::arg("environment"),
      py::arg("allowed_pairs") = std::vector<std::pair<std::string, std::string>>{},
      py::arg("method") = planning::CollisionMethod::field,
      py::arg("scene") = std::filesystem::path(), py::keep_alive<0, 1>(),
      "The collision checker the CLI makes for a scene folder: its cached distance field used "
      "(and saved) there.");

  py::class_<SceneFolder>(m, "SceneFolder",
                          "A scene folder (sightline scene build): occluders, obstacles, octree, "
                          "targets and provenance.")
      .def(py::init<>())
      .def_readwrite("occluders", &SceneFolder::occluders)
      .def_readwrite("obstacles", &SceneFolder::obstacles)
      .def_readwrite("octree", &SceneFolder::octree)
      .def_property(
          "targets", [](const SceneFolder& s) { return from_points(s.targets_W); },
          [](SceneFolder& s, const DoubleArray& t) { s.targets_W = to_points(t, "targets"); })
      .def_property_readonly("methods", [](const SceneFolder& s) { return s.provenance.methods; })
      .def_property_readonly("parameters",
                             [](const SceneFolder& s) { return s.provenance.parameters; })
      .def_property_readonly("scans",
                             [](const SceneFolder& s) {
                               std::vector<std::filesystem::path> files;
                               for (const auto& scan : s.provenance.scans)
                                 files.push_back(scan.file);
                               return files;
                             })
      .def("__repr__", [](const SceneFolder& s) {
        return "SceneFolder(" + std::to_string(s.occluders.size()) + " occluders, " +
               std::to_string(s.obstacles.size()) + " obstacles, " +
               std::to_string(s.targets_W.size()) + " targets" +
               (s.octree.empty() ? "" : ", octree") + ")";
      });
  m.def("read_scene_folder", &read_scene_folder, py::arg("path"),
        "Reads SCENE/scene.yaml and its meshes. Raises FileError or InputError naming the file.");
  m.def(
      "write_scene_folder",
      [](const std::filesystem::path& path, const SceneFolder& scene) {
        write_scene_folder(path, scene);
      },
      py::arg("path"), py::arg("scene"),
      "Writes a scene folder atomically, replacing only an existing scene folder.");

  // --- scans and scene building ---------------------------------------------------------------
  py::class_<perception::Scan>(m, "Scan",
                               "One scan's points in the world frame, with the sensor pose.")
      .def_property_readonly(
          "points", [](const perception::Scan& s) { return from_points(s.points_W); },
          "(N, 3) float64 array in the world frame (NaN for missing returns)")
      .def_readwrite("X_WS", &perception::Scan::X_WS)
      .def_readonly("source", &perception::Scan::source)
      .def_readonly("width", &perception::Scan::width)
      .def_readonly("height", &perception::Scan::height)
      .def_property_readonly("finite_points", &perception::Scan::finite_points)
      .def("__repr__", [](const perception::Scan& s) {
        return "Scan('" + s.source.string() + "', " + std::to_string(s.points_W.size()) +
               " points)";
      });
  m.def(
      "load_pcd",
      [](const std::filesystem::path& path, const std::optional<Eigen::Isometry3d>& X_WS) {
        py::gil_scoped_release release;
        return perception::load_pcd(path, X_WS);
      },
      py::arg("path"), py::arg("X_WS") = py::none(),
      "Reads a PCD file; the sensor pose is X_WS (4x4) when given, else the file's VIEWPOINT.");

  py::enum_<perception::ReconstructionMethod>(m, "ReconstructionMethod")
      .value("automatic", perception::ReconstructionMethod::automatic)
      .value("hull", perception::ReconstructionMethod::hull)
      .value("slab", perception::ReconstructionMethod::slab)
      .value("voxels", perception::ReconstructionMethod::voxels);
  py::enum_<perception::Segmentation>(m, "Segmentation")
      .value("thesis", perception::Segmentation::thesis)
      .value("automatic", perception::Segmentation::automatic);

  py::class_<SceneBuildOptions>(m, "SceneBuildOptions",
                                "How scans become a scene (the keys of a `scene build --config` "
                                "file; from_config reads one).")
      .def(py::init<>())
      .def_static(
          "from_config",
          [](const std::filesystem::path& file) { return read_build_config(file).options; },
          py::arg("path"), "The options of a build options file (its scans and targets ignored).")
      .def("to_yaml", &build_options_yaml, "The options as the YAML text a config file holds.")
      .def_property(
          "crop",
          [](const SceneBuildOptions& o) -> py::object {
            if (!o.crop) return py::none();
            return py::make_tuple(o.crop->min_W, o.crop->max_W);
          },
          [](SceneBuildOptions& o,
             const std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& box) {
            if (box) {
              o.crop = perception::Box{box->first, box->second};
            } else {
              o.crop.reset();
            }
          },
          "(min, max) corners of the workspace crop box [m], or None")
      .def_readwrite("voxel", &SceneBuildOptions::voxel)
      .def_readwrite("outlier_mean_k", &SceneBuildOptions::outlier_mean_k)
      .def_readwrite("outlier_stddev", &SceneBuildOptions::outlier_stddev)
      .def_readwrite("remove_planes", &SceneBuildOptions::remove_planes)
      .def_readwrite("plane_distance", &SceneBuildOptions::plane_distance)
      .def_readwrite("plane_min_inliers", &SceneBuildOptions::plane_min_inliers)
      .def_readwrite("plane_min_area", &SceneBuildOptions::plane_min_area)
      .def_readwrite("segmentation", &SceneBuildOptions::segmentation)
      .def_readwrite("cluster_tolerance", &SceneBuildOptions::cluster_tolerance)
      .def_readwrite("min_cluster_size", &SceneBuildOptions::min_cluster_size)
      .def_readwrite("split_planar_clusters", &SceneBuildOptions::split_planar_clusters)
      .def_readwrite("method", &SceneBuildOptions::method)
      .def_readwrite("octree_resolution", &SceneBuildOptions::octree_resolution)
      .def_readwrite("id_prefix", &SceneBuildOptions::id_prefix)
      .def_readwrite("detect_millimetres", &SceneBuildOptions::detect_millimetres)
      .def_readwrite("max_memory_gb", &SceneBuildOptions::max_memory_gb)
      .def("__repr__", [](const SceneBuildOptions& o) {
        std::ostringstream s;
        s << "SceneBuildOptions(voxel=" << o.voxel << ", cluster_tolerance=" << o.cluster_tolerance
          << ")";
        return s.str();
      });

  py::class_<perception::BuiltObject>(m, "BuiltObject", "One reconstructed object.")
      .def_readonly("occluder", &perception::BuiltObject::occluder)
      .def_property_readonly("id", [](const perception::BuiltObject& o) { return o.occluder.id; })
      .def_readonly("method", &perception::BuiltObject::method)
      .def_readonly("occludes", &perception::BuiltObject::occludes)
      .def_readonly("points", &perception::BuiltObject::points)
      .def_readonly("centroid", &perception::BuiltObject::centroid_W)
      .def("__repr__", [](const perception::BuiltObject& o) {
        return "BuiltObject('" + o.occluder.id + "', " + o.method +
               (o.occludes ? "" : ", non-occluding") + ")";
      });

  py::class_<perception::SceneBuildReport>(m, "SceneBuildReport")
      .def_readonly("scans", &perception::SceneBuildReport::scans)
      .def_readonly("points_in", &perception::SceneBuildReport::points_in)
      .def_readonly("points_after_filter", &perception::SceneBuildReport::points_after_filter)
      .def_readonly("planes", &perception::SceneBuildReport::planes)
      .def_readonly("objects", &perception::SceneBuildReport::objects)
      .def_readonly("triangles", &perception::SceneBuildReport::triangles)
      .def_readonly("octree_leafs", &perception::SceneBuildReport::octree_leafs)
      .def_readonly("warnings", &perception::SceneBuildReport::warnings);

  // The build with what it was built from, so write_scene_folder records the provenance.
  struct BuiltScene {
    perception::BuiltScene scene;
    std::vector<perception::Scan> scans;
    SceneBuildOptions options;
    std::vector<Eigen::Vector3d> targets;
  };
  py::class_<BuiltScene>(m, "BuiltScene",
                         "A scene built from scans: objects (occluders and non-occluding "
                         "obstacles), an octree, and the build report.")
      .def_property_readonly("objects", [](const BuiltScene& b) { return b.scene.objects; })
      .def_property_readonly("occluders",
                             [](const BuiltScene& b) {
                               std::vector<geometry::Occluder> o;
                               for (const auto& x : b.scene.objects) {
                                 if (x.occludes) o.push_back(x.occluder);
                               }
                               return o;
                             })
      .def_property_readonly("report", [](const BuiltScene& b) { return b.scene.report; })
      .def_property_readonly("targets", [](const BuiltScene& b) { return from_points(b.targets); })
      .def(
          "folder",
          [](const BuiltScene& b) {
            return built_scene_folder(b.scene, b.scans, b.options, b.targets);
          },
          "The SceneFolder `sightline scene build` would write (without the octree).")
      .def(
          "environment",
          [](const BuiltScene& b, std::vector<geometry::Occluder> extra) {
            planning::Environment e;
            for (const auto& o : b.scene.objects) e.meshes.push_back(o.occluder);
            e.meshes.insert(e.meshes.end(), extra.begin(), extra.end());
            e.octree = b.scene.octree;
            return e;
          },
          py::arg("extra") = std::vector<geometry::Occluder>{},
          "What the robot must not touch: every object (occluders and obstacles), `extra` "
          "meshes, and the octree.")
      .def(
          "write",
          [](const BuiltScene& b, const std::filesystem::path& path) {
            write_scene_folder(path, built_scene_folder(b.scene, b.scans, b.options, b.targets),
                               b.scene.octree.get());
          },
          py::arg("path"),
          "Writes the scene folder (meshes, octree, provenance) as `sightline scene build -o`.")
      .def("__repr__", [](const BuiltScene& b) {
        return "BuiltScene(" + std::to_string(b.scene.objects.size()) + " objects, " +
               std::to_string(b.scene.report.triangles) + " triangles)";
      });

  m.def(
      "build_scene",
      [](const py::list& scans_in, std::optional<SceneBuildOptions> options_in,
         const DoubleArray& targets, std::function<void(std::string, double)> progress) {
        std::vector<perception::Scan> scans;
        for (const auto& s : scans_in) {
          if (py::isinstance<perception::Scan>(s)) {
            scans.push_back(s.cast<perception::Scan>());
          } else {
            const auto path = s.cast<std::filesystem::path>();
            py::gil_scoped_release release;
            scans.push_back(perception::load_pcd(path));
          }
        }
        BuiltScene result;
        result.options = options_in.value_or(SceneBuildOptions{});
        if (targets.size() > 0) result.targets = to_points(targets, "targets");
        Interruptible interrupt;
        perception::BuildProgress on_progress;
        if (progress) {
          on_progress = [&](std::string_view stage, double fraction) {
            interrupt.call_python([&] { progress(std::string(stage), fraction); });
          };
        }
        SceneBuildOptions options = result.options;
        options.cancelled = interrupt.hook();
        result.scene =
            interrupt.run([&] { return perception::build_scene(scans, options, on_progress); });
        result.scans = std::move(scans);
        return result;
      },
      py::arg("scans"), py::arg("options") = py::none(), py::kw_only(),
      py::arg("targets") = DoubleArray(), py::arg("progress") = py::none(),
      "Builds a scene from scans (Scan objects or PCD paths): filtered, segmented, each object "
      "a closed mesh, plus an octree; `targets` are recorded in the folder. Releases the GIL; "
      "Ctrl-C raises KeyboardInterrupt.");
}

}  // namespace sightline::python
