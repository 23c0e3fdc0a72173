// The 3D viewer page (apps/viewer): one self-contained HTML file of a scene, its boundary, a
// roadmap and the robot moving along paths.

#include "bindings.hpp"
#include "sightline/planning/roadmap.hpp"
#include "sightline/planning/trajectory.hpp"
#include "sightline/viewer/path_file.hpp"
#include "sightline/viewer/viewer.hpp"

namespace sightline::python {

void init_viewer(py::module_& m) {
  using viewer::ViewerPath;
  py::class_<ViewerPath>(m, "ViewerPath",
                         "A robot motion for the viewer: configurations at increasing times.")
      .def(py::init([](std::string name, const Eigen::MatrixXd& configurations,
                       std::optional<std::vector<double>> times) {
             ViewerPath p;
             p.name = std::move(name);
             for (Eigen::Index i = 0; i < configurations.rows(); ++i) {
               p.configurations.emplace_back(configurations.row(i).transpose());
               p.times.push_back(static_cast<double>(i));  // waypoints a second apart
             }
             if (times) p.times = *times;
             return p;
           }),
           py::arg("name"), py::arg("configurations"), py::arg("times") = py::none(),
           "From an (n, dof) array of configurations; `times` [s] default 0, 1, 2, ...")
      .def(py::init([](std::string name, const planning::TimedTrajectory& trajectory) {
             ViewerPath p;
             p.name = std::move(name);
             for (const auto& sample : trajectory.samples) {
               p.times.push_back(sample.t);
               p.configurations.push_back(sample.q);
             }
             return p;
           }),
           py::arg("name"), py::arg("trajectory"), "From a timed trajectory (time_path).")
      .def_readwrite("name", &ViewerPath::name)
      .def_readwrite("times", &ViewerPath::times)
      .def("__len__", [](const ViewerPath& p) { return p.configurations.size(); })
      .def("__repr__", [](const ViewerPath& p) {
        return "ViewerPath('" + p.name + "', " + std::to_string(p.configurations.size()) +
               " configurations)";
      });
  m.def("read_path_file", &viewer::read_path_file, py::arg("path"), py::arg("robot"),
        "A path file of `sightline plan` as a ViewerPath.");

  m.def(
      "write_viewer",
      [](const std::filesystem::path& file, const planning::RobotModel& robot,
         std::vector<geometry::Occluder> occluders, std::vector<geometry::Occluder> obstacles,
         const geometry::OcclusionBoundary* boundary, std::size_t target_index,
         std::optional<Eigen::Vector3d> target, const planning::Roadmap* roadmap,
         std::vector<ViewerPath> paths, std::optional<Eigen::VectorXd> home, std::string title,
         bool field_of_view) {
        viewer::ViewerInputs in;
        in.robot = &robot;
        in.occluders = std::move(occluders);
        in.obstacles = std::move(obstacles);
        in.boundary = boundary;
        in.target = target_index;
        if (boundary != nullptr && target_index < boundary->targets().size()) {
          in.target_W = boundary->targets()[target_index];
        }
        if (target) in.target_W = *target;
        if (roadmap != nullptr) {
          for (const auto& n : roadmap->nodes()) in.roadmap_W.push_back(n.X_WS.translation());
        }
        in.paths = std::move(paths);
        if (home) in.home = *home;
        viewer::ViewerOptions options;
        options.title = std::move(title);
        options.three_module = viewer::default_three_module();
        options.field_of_view = field_of_view;
        py::gil_scoped_release release;
        viewer::write_viewer_page(file, in, options);
      },
      py::arg("path"), py::arg("robot"), py::kw_only(),
      py::arg("occluders") = std::vector<geometry::Occluder>{},
      py::arg("obstacles") = std::vector<geometry::Occluder>{}, py::arg("boundary") = nullptr,
      py::arg("target_index") = 0, py::arg("target") = py::none(), py::arg("roadmap") = nullptr,
      py::arg("paths") = std::vector<ViewerPath>{}, py::arg("home") = py::none(),
      py::arg("title") = "sightline", py::arg("field_of_view") = true,
      "Writes the 3D viewer page (one self-contained HTML file, as `sightline view`): the "
      "occluders and obstacles, the boundary, the roadmap's sensor positions and the robot "
      "moving along `paths` (ViewerPath, e.g. ViewerPath('plan', answer.configurations)).");
}

}  // namespace sightline::python
