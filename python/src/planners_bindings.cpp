// Edge weighting, the planners, and one query answered as `sightline plan` answers it.

#include <sstream>

#include "bindings.hpp"
#include "sightline/planning/edge_weights.hpp"
#include "sightline/planning/planners.hpp"
#include "sightline/planning/query.hpp"
#include "sightline/planning/trajectory.hpp"

namespace sightline::python {
namespace {

using namespace sightline::planning;

WeighOptions weigh_options(const MotionVisibilityOptions& motion, std::size_t threads) {
  WeighOptions o;
  o.motion = motion;
  o.threads = threads;
  return o;
}

QueryEndpoint endpoint(const py::object& value, const char* what) {
  if (py::isinstance<py::int_>(value)) {
    const auto i = value.cast<long long>();
    if (i < 0) throw InputError(std::string(what) + ": a node index must not be negative");
    return static_cast<std::uint32_t>(i);
  }
  try {
    return value.cast<Eigen::VectorXd>();
  } catch (const py::cast_error&) {
    throw InputError(std::string(what) + ": expected a node index or a configuration array");
  }
}

void check_node(const Roadmap& roadmap, std::uint32_t node, const char* what) {
  if (node >= roadmap.nodes().size()) {
    throw InputError(std::string(what) + " " + std::to_string(node) + ": the roadmap has " +
                     std::to_string(roadmap.nodes().size()) + " nodes");
  }
}

py::array_t<double> samples_of(const TimedTrajectory& tr, Eigen::VectorXd TimedSample::*field) {
  const auto n = static_cast<py::ssize_t>(tr.samples.size());
  const py::ssize_t dof = n == 0 ? 0 : (tr.samples[0].*field).size();
  py::array_t<double> a({n, dof});
  auto w = a.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto& v = tr.samples[static_cast<std::size_t>(i)].*field;
    for (py::ssize_t j = 0; j < dof; ++j) w(i, j) = v[j];
  }
  return a;
}

std::string path_repr(const PlannedPath& p) {
  std::ostringstream o;
  o << "PlannedPath(status=" << to_string(p.status) << ", " << p.nodes.size()
    << " nodes, w_occ=" << p.w_occ << ", w_dist=" << p.w_dist << ", psi=" << p.psi << ")";
  return o.str();
}

}  // namespace

void init_planners(py::module_& m) {
  py::enum_<PlanStatus>(m, "PlanStatus")
      .value("success", PlanStatus::success)
      .value("iteration_limit", PlanStatus::iteration_limit)
      .value("no_candidates", PlanStatus::no_candidates)
      .value("no_path", PlanStatus::no_path)
      .value("infeasible", PlanStatus::infeasible)
      .value("search_limit", PlanStatus::search_limit);
  py::enum_<PathCriterion>(m, "PathCriterion")
      .value("weight", PathCriterion::weight)
      .value("joint_length", PathCriterion::joint_length);
  py::enum_<Planner>(m, "Planner")
      .value("static", Planner::static_visibility)
      .value("dynamic", Planner::dynamic_visibility)
      .value("shortest", Planner::shortest_path)
      .value("constrained", Planner::constrained);

  py::class_<PlannedPath>(m, "PlannedPath",
                          "A planner's answer (OMPL's PlannerStatus plus the path): status, "
                          "roadmap nodes, one MotionVisibility per step, and its costs.")
      .def_readonly("status", &PlannedPath::status)
      .def_property_readonly(
          "nodes",
          [](const PlannedPath& p) {
            py::array_t<std::uint32_t> a(static_cast<py::ssize_t>(p.nodes.size()));
            std::copy(p.nodes.begin(), p.nodes.end(), a.mutable_data());
            return a;
          },
          "roadmap nodes from start to goal")
      .def_readonly("motions", &PlannedPath::motions)
      .def_readonly("w_occ", &PlannedPath::w_occ)
      .def_readonly("w_dist", &PlannedPath::w_dist)
      .def_readonly("weight", &PlannedPath::weight)
      .def_readonly("psi", &PlannedPath::psi)
      .def_readonly("iterations", &PlannedPath::iterations)
      .def_readonly("evaluated_edges", &PlannedPath::evaluated_edges)
      .def("__bool__", [](const PlannedPath& p) { return !p.nodes.empty(); })
      .def("__repr__", &path_repr);

  m.def(
      "weigh_edges",
      [](const Roadmap& roadmap, const RobotModel& robot, const VisibilityTarget& target,
         const MotionVisibilityOptions& options, std::size_t threads,
         std::function<void(std::size_t, std::size_t)> progress) {
        Interruptible interrupt;
        WeighOptions o = weigh_options(options, threads);
        if (progress) {
          o.progress = [&](std::size_t done, std::size_t total) {
            interrupt.call_python([&] { progress(done, total); });
          };
        }
        o.cancelled = interrupt.hook();
        return interrupt.run([&] { return weigh_edges(roadmap, robot, target, o); });
      },
      py::arg("roadmap"), py::arg("robot"), py::arg("target"),
      py::arg("options") = MotionVisibilityOptions{}, py::kw_only(), py::arg("threads") = 0,
      py::arg("progress") = py::none(),
      "The visibility of every roadmap edge (motion edge.a -> edge.b), in edge order, in "
      "parallel. Releases the GIL; Ctrl-C raises KeyboardInterrupt.");

  m.def(
      "static_plan",
      [](const Roadmap& roadmap, const std::vector<MotionVisibility>& edges, std::uint32_t start,
         std::uint32_t goal, PathCriterion criterion) {
        check_node(roadmap, start, "start");
        check_node(roadmap, goal, "goal");
        if (edges.size() != roadmap.edges().size()) {
          throw InputError("edges: " + std::to_string(edges.size()) + " weights for " +
                           std::to_string(roadmap.edges().size()) + " roadmap edges");
        }
        py::gil_scoped_release release;
        return static_plan(roadmap, edges, start, goal, criterion);
      },
      py::arg("roadmap"), py::arg("edges"), py::arg("start"), py::arg("goal"),
      py::arg("criterion") = PathCriterion::weight,
      "Static planner (thesis Algorithm 4): Dijkstra over precomputed edge visibility.");

  m.def(
      "shortest_plan",
      [](const Roadmap& roadmap, const RobotModel& robot, const VisibilityTarget& target,
         std::uint32_t start, std::uint32_t goal, const MotionVisibilityOptions& options,
         std::size_t threads) {
        check_node(roadmap, start, "start");
        check_node(roadmap, goal, "goal");
        Interruptible interrupt;
        WeighOptions o = weigh_options(options, threads);
        o.cancelled = interrupt.hook();
        return interrupt.run([&] { return shortest_plan(roadmap, robot, target, start, goal, o); });
      },
      py::arg("roadmap"), py::arg("robot"), py::arg("target"), py::arg("start"), py::arg("goal"),
      py::arg("options") = MotionVisibilityOptions{}, py::kw_only(), py::arg("threads") = 0,
      "The shortest-path baseline, its visibility evaluated on its own edges.");

  m.def(
      "dynamic_plan",
      [](const Roadmap& roadmap, const RobotModel& robot, const VisibilityTarget& target,
         std::uint32_t start, std::uint32_t goal, double psi_max, std::size_t iterations,
         const MotionVisibilityOptions& options, double time_budget_s) {
        check_node(roadmap, start, "start");
        check_node(roadmap, goal, "goal");
        Interruptible interrupt;
        DynamicOptions o;
        o.motion = options;
        o.psi_max = psi_max;
        o.iterations = iterations;
        o.time_budget_s = time_budget_s;
        o.cancelled = interrupt.hook();
        return interrupt.run([&] { return dynamic_plan(roadmap, robot, target, start, goal, o); });
      },
      py::arg("roadmap"), py::arg("robot"), py::arg("target"), py::arg("start"), py::arg("goal"),
      py::kw_only(), py::arg("psi_max") = DynamicOptions{}.psi_max,
      py::arg("iterations") = DynamicOptions{}.iterations,
      py::arg("options") = MotionVisibilityOptions{},
      py::arg("time_budget_s") = DynamicOptions{}.time_budget_s,
      "Dynamic planner (thesis Algorithm 7): candidate shortest paths, visibility evaluated "
      "lazily, edges rejected until psi <= psi_max.");

  // --- one query, as `sightline plan` answers it ------------------------------------------------
  py::class_<PlanQueryOptions>(m, "PlanQueryOptions",
                               "How answer_query plans: the planner, visibility options, psi "
                               "bound, iterations and shortcutting.")
      .def(py::init([](Planner planner, const MotionVisibilityOptions& motion, double psi_max,
                       std::size_t iterations, bool shortcut, std::size_t threads) {
             PlanQueryOptions o;
             o.planner = planner;
             o.weigh.motion = motion;
             o.weigh.threads = threads;
             o.psi_max = psi_max;
             o.iterations = iterations;
             o.shortcut.enabled = shortcut;
             return o;
           }),
           py::kw_only(), py::arg("planner") = Planner::static_visibility,
           py::arg("motion") = MotionVisibilityOptions{},
           py::arg("psi_max") = PlanQueryOptions{}.psi_max,
           py::arg("iterations") = PlanQueryOptions{}.iterations,
           py::arg("shortcut") = PlanQueryOptions{}.shortcut.enabled, py::arg("threads") = 0)
      .def_readwrite("planner", &PlanQueryOptions::planner)
      .def_property(
          "motion", [](const PlanQueryOptions& o) { return o.weigh.motion; },
          [](PlanQueryOptions& o, const MotionVisibilityOptions& v) { o.weigh.motion = v; })
      .def_readwrite("psi_max", &PlanQueryOptions::psi_max)
      .def_readwrite("iterations", &PlanQueryOptions::iterations)
      .def_readwrite("constrained_cost", &PlanQueryOptions::constrained_cost)
      .def_readwrite("max_labels", &PlanQueryOptions::max_labels)
      .def_property(
          "shortcut", [](const PlanQueryOptions& o) { return o.shortcut.enabled; },
          [](PlanQueryOptions& o, bool v) { o.shortcut.enabled = v; })
      .def_property(
          "shortcut_attempts", [](const PlanQueryOptions& o) { return o.shortcut.attempts; },
          [](PlanQueryOptions& o, std::size_t v) { o.shortcut.attempts = v; })
      .def("__repr__", [](const PlanQueryOptions& o) {
        std::ostringstream s;
        s << "PlanQueryOptions(planner=" << to_string(o.planner) << ", psi_max=" << o.psi_max
          << ", shortcut=" << (o.shortcut.enabled ? "True" : "False") << ")";
        return s.str();
      });

  py::class_<ShortcutStats>(m, "ShortcutStats")
      .def_readonly("attempts", &ShortcutStats::attempts)
      .def_readonly("accepted", &ShortcutStats::accepted)
      .def_readonly("joint_length_before", &ShortcutStats::joint_length_before)
      .def_readonly("joint_length_after", &ShortcutStats::joint_length_after);

  py::class_<EndpointProblem> problem(m, "EndpointProblem", "Why a start or goal cannot be used.");
  py::enum_<EndpointProblem::Kind>(problem, "Kind")
      .value("in_collision", EndpointProblem::Kind::in_collision)
      .value("unconnected", EndpointProblem::Kind::unconnected);
  problem
      .def_property_readonly(
          "end",
          [](const EndpointProblem& p) { return p.end == QueryEnd::start ? "start" : "goal"; })
      .def_readonly("kind", &EndpointProblem::kind)
      .def_readonly("contact", &EndpointProblem::contact);

  py::class_<QueryAnswer>(m, "QueryAnswer",
                          "answer_query's result: the path, the roadmap its node indices refer "
                          "to (with configuration endpoints added), and what shortcutting did.")
      .def_readonly("path", &QueryAnswer::path)
      .def_property_readonly("roadmap", [](const QueryAnswer& a) { return a.connected.roadmap; })
      .def_property_readonly("start", [](const QueryAnswer& a) { return a.connected.start; })
      .def_property_readonly("goal", [](const QueryAnswer& a) { return a.connected.goal; })
      .def_property_readonly("problem", [](const QueryAnswer& a) { return a.connected.problem; })
      .def_readonly("shortcut", &QueryAnswer::shortcut)
      .def_property_readonly(
          "configurations",
          [](const QueryAnswer& a) {
            const auto& nodes = a.connected.roadmap.nodes();
            const auto n = static_cast<py::ssize_t>(a.path.nodes.size());
            const py::ssize_t dof = nodes.empty() ? 0 : nodes[0].q.size();
            py::array_t<double> q({n, dof});
            auto w = q.mutable_unchecked<2>();
            for (py::ssize_t i = 0; i < n; ++i) {
              const auto& qi = nodes[a.path.nodes[static_cast<std::size_t>(i)]].q;
              for (py::ssize_t j = 0; j < dof; ++j) w(i, j) = qi[j];
            }
            return q;
          },
          "(len(path.nodes), dof): the path's waypoints")
      .def("__repr__",
           [](const QueryAnswer& a) { return "QueryAnswer(" + path_repr(a.path) + ")"; });

  m.def(
      "answer_query",
      [](const Roadmap& roadmap, const RobotModel& robot, const CollisionChecker& checker,
         const VisibilityTarget& target, const py::object& start, const py::object& goal,
         const std::vector<MotionVisibility>* weights, PlanQueryOptions options) {
        const PlanQuery query{endpoint(start, "start"), endpoint(goal, "goal")};
        Interruptible interrupt;
        options.weigh.cancelled = interrupt.hook();
        return interrupt.run(
            [&] { return answer_query(roadmap, robot, checker, target, query, weights, options); });
      },
      py::arg("roadmap"), py::arg("robot"), py::arg("checker"), py::arg("target"), py::arg("start"),
      py::arg("goal"), py::kw_only(), py::arg("weights") = nullptr,
      py::arg("options") = PlanQueryOptions{},
      "One query as `sightline plan` answers it: start and goal are node indices or "
      "configurations (connected into the roadmap), planned with options.planner (static needs "
      "`weights` from weigh_edges), then shortcut. Releases the GIL; Ctrl-C raises "
      "KeyboardInterrupt.");

  // --- timing ---------------------------------------------------------------------------------
  py::class_<TimedTrajectory>(m, "TimedTrajectory",
                              "A path timed rest-to-rest at every waypoint under the joints' "
                              "velocity and acceleration limits and sampled (as the CLI's path "
                              "file).")
      .def_readonly("waypoint_times", &TimedTrajectory::waypoint_times)
      .def_readonly("duration", &TimedTrajectory::duration)
      .def_readonly("time_out_of_sight", &TimedTrajectory::time_out_of_sight)
      .def_property_readonly(
          "t",
          [](const TimedTrajectory& tr) {
            py::array_t<double> a(static_cast<py::ssize_t>(tr.samples.size()));
            for (std::size_t i = 0; i < tr.samples.size(); ++i) {
              a.mutable_data()[i] = tr.samples[i].t;
            }
            return a;
          },
          "(n,) sample times [s]")
      .def_property_readonly(
          "q", [](const TimedTrajectory& tr) { return samples_of(tr, &TimedSample::q); },
          "(n, dof) positions")
      .def_property_readonly(
          "qd", [](const TimedTrajectory& tr) { return samples_of(tr, &TimedSample::qd); },
          "(n, dof) velocities")
      .def_property_readonly(
          "qdd", [](const TimedTrajectory& tr) { return samples_of(tr, &TimedSample::qdd); },
          "(n, dof) accelerations")
      .def_property_readonly("labels",
                             [](const TimedTrajectory& tr) {
                               std::vector<SegmentLabel> labels;
                               for (const auto& sample : tr.samples) labels.push_back(sample.label);
                               return labels;
                             })
      .def("__len__", [](const TimedTrajectory& tr) { return tr.samples.size(); })
      .def("__repr__", [](const TimedTrajectory& tr) {
        std::ostringstream o;
        o << "TimedTrajectory(" << tr.samples.size() << " samples, duration=" << tr.duration
          << " s)";
        return o.str();
      });
  m.def(
      "time_path",
      [](const RobotModel& robot, const QueryAnswer& answer, double sample_period) {
        const TrajectoryOptions options{joint_limits(robot), sample_period};
        return time_path(robot, path_configurations(answer.connected.roadmap, answer.path),
                         answer.path.motions, options);
      },
      py::arg("robot"), py::arg("answer"), py::kw_only(),
      py::arg("sample_period") = TrajectoryOptions{}.sample_period,
      "The answer's path timed under the robot's joint limits and sampled every sample_period "
      "[s], as `sightline plan` writes it into the path file.");
  m.def(
      "time_path",
      [](const RobotModel& robot, const Eigen::MatrixXd& waypoints,
         const std::vector<MotionVisibility>* motions, double sample_period) {
        std::vector<Eigen::VectorXd> w;
        for (Eigen::Index i = 0; i < waypoints.rows(); ++i) w.emplace_back(waypoints.row(i));
        const TrajectoryOptions options{joint_limits(robot), sample_period};
        return time_path(robot, w, motions ? *motions : std::vector<MotionVisibility>{}, options);
      },
      py::arg("robot"), py::arg("waypoints"), py::arg("motions") = nullptr, py::kw_only(),
      py::arg("sample_period") = TrajectoryOptions{}.sample_period,
      "(n, dof) waypoints timed and sampled; `motions` (one per step) label the samples.");

  m.def(
      "save_edge_weights",
      [](const std::filesystem::path& path, const Roadmap& roadmap,
         const std::vector<MotionVisibility>& edges, const Eigen::Vector3d& target,
         const MotionVisibilityOptions& options, const std::vector<geometry::Occluder>& occluders) {
        save_edge_weights(path,
                          EdgeWeights{roadmap_digest(roadmap), target, options, occluders, edges});
      },
      py::arg("path"), py::arg("roadmap"), py::arg("edges"), py::arg("target"), py::arg("options"),
      py::arg("occluders"),
      "Writes edge weights as `sightline plan` caches them (ROADMAP.weights).");
  m.def(
      "load_edge_weights",
      [](const std::filesystem::path& path) { return load_edge_weights(path).edges; },
      py::arg("path"), "The per-edge visibilities of an edge weights file.");
}

}  // namespace sightline::python
