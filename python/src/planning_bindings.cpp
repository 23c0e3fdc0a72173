// The robot, collision checking, roadmaps and the visibility of one motion.

#include <sstream>

#include "bindings.hpp"
#include "sightline/geometry/line_of_sight.hpp"
#include "sightline/geometry/occlusion_boundary.hpp"
#include "sightline/planning/collision.hpp"
#include "sightline/planning/motion_visibility.hpp"
#include "sightline/planning/roadmap.hpp"
#include "sightline/planning/robot_model.hpp"

namespace sightline::python {
namespace {

using namespace sightline::planning;

py::array_t<double> configurations(const Roadmap& roadmap) {
  const auto n = static_cast<py::ssize_t>(roadmap.nodes().size());
  const py::ssize_t dof = n == 0 ? 0 : roadmap.nodes()[0].q.size();
  py::array_t<double> a({n, dof});
  auto r = a.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto& q = roadmap.nodes()[static_cast<std::size_t>(i)].q;
    for (py::ssize_t j = 0; j < dof; ++j) r(i, j) = q[j];
  }
  return a;
}

std::string describe_screen(ScreenKind kind, const Eigen::Vector3d& target) {
  // As `sightline roadmap build` records it, so that both give the same file.
  std::ostringstream what;
  what << to_string(kind) << " of target (" << target.x() << ", " << target.y() << ", "
       << target.z() << ")";
  return what.str();
}

std::string stats_repr(const RoadmapStats& s) {
  std::ostringstream o;
  o << "RoadmapStats(nodes=" << s.nodes << ", edges=" << s.edges << ", components=" << s.components
    << ", largest_component=" << s.largest_component << ", total_s=" << s.total_s << ")";
  return o.str();
}

}  // namespace

void init_planning(py::module_& m) {
  // --- robot -------------------------------------------------------------------------------
  py::class_<SensorMount>(m, "SensorMount",
                          "Where the camera sits: base and sensor links, the camera pose X_LC "
                          "in the sensor link's frame (4x4), and its field of view.")
      .def(py::init<>())
      .def_readwrite("base_link", &SensorMount::base_link)
      .def_readwrite("sensor_link", &SensorMount::sensor_link)
      .def_readwrite("X_LC", &SensorMount::X_LC)
      .def_readwrite("field_of_view", &SensorMount::field_of_view)
      .def("__repr__", [](const SensorMount& s) {
        return "SensorMount(base_link='" + s.base_link + "', sensor_link='" + s.sensor_link + "')";
      });

  py::class_<Joint> joint(m, "Joint", "A degree of freedom of the planning chain.");
  py::enum_<Joint::Type>(joint, "Type")
      .value("revolute", Joint::Type::revolute)
      .value("continuous", Joint::Type::continuous)
      .value("prismatic", Joint::Type::prismatic);
  joint.def_readonly("name", &Joint::name)
      .def_readonly("type", &Joint::type)
      .def_readonly("lower", &Joint::lower)
      .def_readonly("upper", &Joint::upper)
      .def_readonly("max_velocity", &Joint::max_velocity)
      .def_readonly("max_acceleration", &Joint::max_acceleration)
      .def("__repr__", [](const Joint& j) {
        std::ostringstream o;
        o << "Joint('" << j.name << "', lower=" << j.lower << ", upper=" << j.upper << ")";
        return o.str();
      });

  py::class_<SegmentBounds>(m, "SegmentBounds")
      .def_readonly("worst_case", &SegmentBounds::worst_case)
      .def_readonly("pose_aware", &SegmentBounds::pose_aware);

  py::class_<RobotModel>(m, "RobotModel",
                         "The kinematic chain from the base link to the camera's link, read "
                         "from URDF (see load_robot for a URDF with its mount file).")
      .def_static(
          "from_urdf_file",
          [](const std::filesystem::path& urdf, const SensorMount& mount,
             const std::map<std::string, std::filesystem::path>& packages) {
            return RobotModel::from_urdf_file(urdf, mount, packages);
          },
          py::arg("urdf"), py::arg("mount"), py::arg("packages") = PackageMap{})
      .def_property_readonly("name", &RobotModel::name)
      .def_property_readonly("dof", &RobotModel::dof)
      .def_property_readonly("joints", &RobotModel::joints)
      .def_property_readonly("joint_names",
                             [](const RobotModel& r) {
                               std::vector<std::string> names;
                               for (const auto& j : r.joints()) names.push_back(j.name);
                               return names;
                             })
      .def_property_readonly("link_names",
                             [](const RobotModel& r) {
                               std::vector<std::string> names;
                               for (const auto& l : r.links()) names.push_back(l.name);
                               return names;
                             })
      .def_property_readonly("lower",
                             [](const RobotModel& r) {
                               Eigen::VectorXd v(static_cast<Eigen::Index>(r.dof()));
                               for (std::size_t i = 0; i < r.dof(); ++i) {
                                 v[static_cast<Eigen::Index>(i)] = r.joints()[i].lower;
                               }
                               return v;
                             })
      .def_property_readonly("upper",
                             [](const RobotModel& r) {
                               Eigen::VectorXd v(static_cast<Eigen::Index>(r.dof()));
                               for (std::size_t i = 0; i < r.dof(); ++i) {
                                 v[static_cast<Eigen::Index>(i)] = r.joints()[i].upper;
                               }
                               return v;
                             })
      .def_property_readonly("mount", &RobotModel::mount)
      .def_property_readonly("diagnostics", &RobotModel::diagnostics)
      .def(
          "check_configuration",
          [](const RobotModel& r, const Eigen::VectorXd& q, std::string_view what) {
            r.check_configuration(q, what);
          },
          py::arg("q"), py::arg("what") = "q",
          "Raises InputError unless q has dof finite values within the limits.")
      .def(
          "sensor_pose",
          [](const RobotModel& r, const Eigen::VectorXd& q) {
            r.check_configuration(q, "q");
            return r.sensor_pose(q);
          },
          py::arg("q"), "X_WS: the camera frame in the base frame (4x4).")
      .def(
          "link_poses",
          [](const RobotModel& r, const Eigen::VectorXd& q) {
            r.check_configuration(q, "q");
            std::vector<Eigen::Isometry3d> X(r.links().size());
            r.link_poses(q, X);
            py::array_t<double> a(
                {static_cast<py::ssize_t>(X.size()), py::ssize_t{4}, py::ssize_t{4}});
            auto w = a.mutable_unchecked<3>();
            for (std::size_t l = 0; l < X.size(); ++l) {
              for (int i = 0; i < 4; ++i) {
                for (int j = 0; j < 4; ++j) w(static_cast<py::ssize_t>(l), i, j) = X[l](i, j);
              }
            }
            return a;
          },
          py::arg("q"), "(L, 4, 4): X_WL of every link, in link_names order.")
      .def(
          "joint_distance",
          [](const RobotModel& r, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
            return r.joint_distance(a, b);
          },
          py::arg("qa"), py::arg("qb"))
      .def(
          "nearest_equivalent",
          [](const RobotModel& r, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
            return r.nearest_equivalent(a, b);
          },
          py::arg("qa"), py::arg("qb"))
      .def(
          "segment_bounds",
          [](const RobotModel& r, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
            return r.segment_bounds(a, b);
          },
          py::arg("qa"), py::arg("qb"))
      .def("__repr__", [](const RobotModel& r) {
        return "RobotModel('" + r.name() + "', dof=" + std::to_string(r.dof()) + ", sensor_link='" +
               r.mount().sensor_link + "')";
      });

  // --- environment and collision --------------------------------------------------------------
  py::class_<Environment> env(m, "Environment",
                              "What the robot must not touch: obstacle meshes and an optional "
                              "OctoMap octree (from read_environment or a scene folder).");
  py::enum_<Environment::Unknown>(env, "Unknown")
      .value("free", Environment::Unknown::free)
      .value("occupied", Environment::Unknown::occupied);
  env.def(py::init([](std::vector<geometry::Occluder> meshes) {
            Environment e;
            e.meshes = std::move(meshes);
            return e;
          }),
          py::arg("meshes") = std::vector<geometry::Occluder>{})
      .def_readwrite("meshes", &Environment::meshes)
      .def_readonly("unknown", &Environment::unknown)
      .def_property_readonly("has_octree", [](const Environment& e) { return e.octree != nullptr; })
      .def("__repr__", [](const Environment& e) {
        return "Environment(" + std::to_string(e.meshes.size()) + " meshes" +
               (e.octree ? ", octree" : "") + ")";
      });

  py::enum_<CollisionMethod>(m, "CollisionMethod")
      .value("fcl", CollisionMethod::fcl)
      .value("field", CollisionMethod::field);

  py::class_<CollisionChecker> checker(m, "CollisionChecker",
                                       "Collision checking of the robot against the environment "
                                       "and itself (FCL, with a distance field first).");
  py::class_<CollisionChecker::Contact>(checker, "Contact")
      .def_readonly("collision", &CollisionChecker::Contact::collision)
      .def_readonly("first", &CollisionChecker::Contact::first)
      .def_readonly("second", &CollisionChecker::Contact::second)
      .def("__bool__", [](const CollisionChecker::Contact& c) { return c.collision; })
      .def("__repr__", [](const CollisionChecker::Contact& c) {
        return c.collision ? "Contact('" + c.first + "', '" + c.second + "')"
                           : std::string("Contact(free)");
      });
  py::class_<CollisionChecker::MotionResult>(checker, "MotionResult")
      .def_readonly("collision", &CollisionChecker::MotionResult::collision)
      .def_readonly("tau", &CollisionChecker::MotionResult::tau)
      .def_readonly("contact", &CollisionChecker::MotionResult::contact)
      .def_readonly("states_checked", &CollisionChecker::MotionResult::states_checked)
      .def("__bool__", [](const CollisionChecker::MotionResult& r) { return r.collision; });
  checker
      .def(py::init([](const RobotModel& robot, Environment environment,
                       std::vector<std::pair<std::string, std::string>> allowed_pairs,
                       CollisionMethod method, double motion_tolerance) {
             CollisionChecker::Options o;
             o.allowed_pairs = std::move(allowed_pairs);
             o.method = method;
             o.motion_tolerance = motion_tolerance;
             py::gil_scoped_release release;
             return CollisionChecker(robot, std::move(environment), o);
           }),
           py::arg("robot"), py::arg("environment") = Environment{},
           py::arg("allowed_pairs") = std::vector<std::pair<std::string, std::string>>{},
           py::arg("method") = CollisionMethod::field, py::arg("motion_tolerance") = 1e-3,
           py::keep_alive<1, 2>(),
           "Builds the collision geometry (and the environment's distance field).")
      .def(
          "check",
          [](const CollisionChecker& c, const Eigen::VectorXd& q) {
            py::gil_scoped_release release;
            return c.check(q);
          },
          py::arg("q"), "Who touches whom at q (falsy when free).")
      .def(
          "check_motion",
          [](const CollisionChecker& c, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
            py::gil_scoped_release release;
            return c.check_motion(a, b);
          },
          py::arg("qa"), py::arg("qb"), "The straight joint-space motion qa -> qb.")
      .def(
          "clearance",
          [](const CollisionChecker& c, const Eigen::VectorXd& q) {
            py::gil_scoped_release release;
            return c.clearance(q);
          },
          py::arg("q"), "Smallest distance from the robot to the environment [m].")
      .def_property_readonly("self_collision_pairs", &CollisionChecker::self_collision_pairs);

  // --- roadmaps -------------------------------------------------------------------------------
  py::enum_<NeighbourMetric>(m, "NeighbourMetric")
      .value("local", NeighbourMetric::local)
      .value("task_space", NeighbourMetric::task_space)
      .value("sensor_pose", NeighbourMetric::sensor_pose)
      .value("joint_space", NeighbourMetric::joint_space)
      .value("joint_local", NeighbourMetric::joint_local);
  py::enum_<ScreenKind>(m, "ScreenKind")
      .value("none", ScreenKind::none)
      .value("field_of_view", ScreenKind::field_of_view)
      .value("visible", ScreenKind::visible);
  py::enum_<SceneMatch>(m, "SceneMatch")
      .value("same", SceneMatch::same)
      .value("obstacles_may_be_gone", SceneMatch::obstacles_may_be_gone);

  py::class_<LocalEdgeOptions>(m, "LocalEdgeOptions")
      .def(py::init<>())
      .def_readwrite("candidates", &LocalEdgeOptions::candidates)
      .def_readwrite("max_arc_ratio", &LocalEdgeOptions::max_arc_ratio)
      .def_readwrite("max_joint_distance", &LocalEdgeOptions::max_joint_distance)
      .def_readwrite("arc_slack", &LocalEdgeOptions::arc_slack);

  py::class_<RoadmapParameters>(m, "RoadmapParameters", "What a roadmap was built with.")
      .def(py::init<>())
      .def_readwrite("nodes", &RoadmapParameters::nodes)
      .def_readwrite("k", &RoadmapParameters::k)
      .def_readwrite("metric", &RoadmapParameters::metric)
      .def_readwrite("orientation_weight", &RoadmapParameters::orientation_weight)
      .def_readwrite("seed", &RoadmapParameters::seed)
      .def_readwrite("screen", &RoadmapParameters::screen)
      .def_readwrite("local", &RoadmapParameters::local)
      .def("__repr__", [](const RoadmapParameters& p) {
        return "RoadmapParameters(nodes=" + std::to_string(p.nodes) + ", k=" + std::to_string(p.k) +
               ", metric=" + std::string(to_string(p.metric)) + ", seed=" + std::to_string(p.seed) +
               ", screen='" + p.screen + "')";
      });

  py::class_<RoadmapStats>(m, "RoadmapStats")
      .def_readonly("nodes", &RoadmapStats::nodes)
      .def_readonly("edges", &RoadmapStats::edges)
      .def_readonly("components", &RoadmapStats::components)
      .def_readonly("largest_component", &RoadmapStats::largest_component)
      .def_readonly("min_degree", &RoadmapStats::min_degree)
      .def_readonly("max_degree", &RoadmapStats::max_degree)
      .def_readonly("mean_degree", &RoadmapStats::mean_degree)
      .def_readonly("samples", &RoadmapStats::samples)
      .def_readonly("rejected_collision", &RoadmapStats::rejected_collision)
      .def_readonly("rejected_screen", &RoadmapStats::rejected_screen)
      .def_readonly("candidate_edges", &RoadmapStats::candidate_edges)
      .def_readonly("rejected_edges", &RoadmapStats::rejected_edges)
      .def_readonly("total_s", &RoadmapStats::total_s)
      .def("__repr__", &stats_repr);

  py::class_<Roadmap>(m, "Roadmap",
                      "A probabilistic roadmap: nodes (configurations and their sensor poses) "
                      "and collision-free straight joint-space edges.")
      .def_property_readonly("parameters", &Roadmap::parameters)
      .def_property_readonly("configurations", &configurations,
                             "(N, dof) array of the node configurations")
      .def_property_readonly(
          "sensor_positions",
          [](const Roadmap& r) {
            std::vector<Eigen::Vector3d> p;
            p.reserve(r.nodes().size());
            for (const auto& n : r.nodes()) p.push_back(n.X_WS.translation());
            return from_points(p);
          },
          "(N, 3) array of the sensor positions")
      .def(
          "sensor_pose",
          [](const Roadmap& r, std::size_t node) {
            if (node >= r.nodes().size()) throw py::index_error("no such node");
            return r.nodes()[node].X_WS;
          },
          py::arg("node"))
      .def_property_readonly(
          "edges",
          [](const Roadmap& r) {
            py::array_t<std::uint32_t> a(
                {static_cast<py::ssize_t>(r.edges().size()), py::ssize_t{2}});
            auto w = a.mutable_unchecked<2>();
            for (std::size_t e = 0; e < r.edges().size(); ++e) {
              w(static_cast<py::ssize_t>(e), 0) = r.edges()[e].a;
              w(static_cast<py::ssize_t>(e), 1) = r.edges()[e].b;
            }
            return a;
          },
          "(E, 2) array of node indices, a < b")
      .def_property_readonly(
          "edge_lengths",
          [](const Roadmap& r) {
            py::array_t<double> a(static_cast<py::ssize_t>(r.edges().size()));
            for (std::size_t e = 0; e < r.edges().size(); ++e) {
              a.mutable_data()[e] = r.edges()[e].joint_length;
            }
            return a;
          },
          "(E,) joint-space lengths of the edges")
      .def_property_readonly("node_count", [](const Roadmap& r) { return r.nodes().size(); })
      .def_property_readonly("edge_count", [](const Roadmap& r) { return r.edges().size(); })
      .def("structure", &Roadmap::structure, "Structural statistics (no timings).")
      .def("components", &Roadmap::components)
      .def_property_readonly("fingerprint", &Roadmap::fingerprint)
      .def_property_readonly("digest", &roadmap_digest)
      .def("__eq__", [](const Roadmap& a, const Roadmap& b) { return a == b; })
      .def("__len__", [](const Roadmap& r) { return r.nodes().size(); })
      .def("__repr__", [](const Roadmap& r) {
        return "Roadmap(" + std::to_string(r.nodes().size()) + " nodes, " +
               std::to_string(r.edges().size()) +
               " edges, metric=" + std::string(to_string(r.parameters().metric)) + ")";
      });

  py::class_<RoadmapBuildResult>(m, "RoadmapBuildResult")
      .def_readonly("roadmap", &RoadmapBuildResult::roadmap)
      .def_readonly("stats", &RoadmapBuildResult::stats)
      .def("__repr__", [](const RoadmapBuildResult& r) {
        return "RoadmapBuildResult(" + stats_repr(r.stats) + ")";
      });

  m.def(
      "build_roadmap",
      [](const RobotModel& robot, const CollisionChecker& checker, const Environment& environment,
         std::size_t nodes, std::size_t k, NeighbourMetric metric, std::uint64_t seed,
         ScreenKind screen, std::optional<Eigen::Vector3d> target,
         std::vector<geometry::Occluder> occluders, std::vector<Eigen::VectorXd> required,
         std::size_t threads, std::optional<LocalEdgeOptions> local,
         std::function<void(std::string, std::size_t, std::size_t)> progress) {
        RoadmapBuildOptions options;
        options.parameters.nodes = nodes;
        options.parameters.k = k;
        options.parameters.metric = metric;
        options.parameters.seed = seed;
        if (local) options.parameters.local = *local;
        options.required = std::move(required);
        options.threads = threads;
        Interruptible interrupt;
        NodeScreen node_filter;
        if (screen != ScreenKind::none) {
          if (!target) {
            throw InputError("screen " + std::string(to_string(screen)) + " needs a target");
          }
          options.parameters.screen = describe_screen(screen, *target);
          const auto& obstacles = occluders.empty() ? environment.meshes : occluders;
          node_filter = interrupt.run([&] {
            return node_screen(screen, robot, obstacles, *target, {.cancelled = interrupt.hook()});
          });
        }
        if (progress) {
          options.progress = [&](std::string_view stage, std::size_t done, std::size_t total) {
            interrupt.call_python([&] { progress(std::string(stage), done, total); });
          };
        }
        options.cancelled = interrupt.hook();
        return interrupt.run([&] {
          return planning::build_roadmap(robot, checker, environment, node_filter, options);
        });
      },
      py::arg("robot"), py::arg("checker"), py::arg("environment"), py::kw_only(),
      py::arg("nodes") = RoadmapParameters{}.nodes, py::arg("k") = RoadmapParameters{}.k,
      py::arg("metric") = RoadmapParameters{}.metric, py::arg("seed") = RoadmapParameters{}.seed,
      py::arg("screen") = ScreenKind::none, py::arg("target") = py::none(),
      py::arg("occluders") = std::vector<geometry::Occluder>{},
      py::arg("required") = std::vector<Eigen::VectorXd>{}, py::arg("threads") = 0,
      py::arg("local") = py::none(), py::arg("progress") = py::none(),
      "Builds a roadmap (batch PRM; deterministic for a seed, whatever the thread count). "
      "screen=ScreenKind.field_of_view or .visible keeps only nodes that see `target` (visible: "
      "against `occluders`, default the environment's meshes). progress(stage, done, total) is "
      "called now and then. Releases the GIL; Ctrl-C raises KeyboardInterrupt.");

  m.def(
      "save_roadmap",
      [](const std::filesystem::path& path, const Roadmap& roadmap) {
        save_roadmap(path, roadmap);
      },
      py::arg("path"), py::arg("roadmap"), "Writes a roadmap file (.slr) atomically.");
  m.def(
      "load_roadmap",
      [](const std::filesystem::path& path, const RobotModel* robot, const Environment* environment,
         SceneMatch match) {
        py::gil_scoped_release release;
        if (robot == nullptr) return load_roadmap(path);
        if (environment == nullptr) return load_roadmap(path, *robot);
        return load_roadmap(path, *robot, *environment, match);
      },
      py::arg("path"), py::arg("robot") = nullptr, py::arg("environment") = nullptr,
      py::arg("match") = SceneMatch::same,
      "Reads a roadmap file; with `robot` (and `environment`) checks that it was built for them "
      "(InputError otherwise, as the CLI's plan says).");

  // --- visibility of a motion -------------------------------------------------------------------
  using MVO = MotionVisibilityOptions;
  py::class_<MVO> mvo(m, "MotionVisibilityOptions",
                      "How a motion's visibility is evaluated and weighted (thesis 4.3-4.7).");
  py::enum_<MVO::Evaluator>(mvo, "Evaluator")
      .value("adaptive", MVO::Evaluator::adaptive)
      .value("dense", MVO::Evaluator::dense)
      .value("ideal_dense", MVO::Evaluator::ideal_dense);
  py::enum_<MVO::Bound>(mvo, "Bound")
      .value("worst_case", MVO::Bound::worst_case)
      .value("pose_aware", MVO::Bound::pose_aware)
      .value("one_sided", MVO::Bound::one_sided);
  py::enum_<MVO::LengthMetric>(mvo, "LengthMetric")
      .value("joint_space", MVO::LengthMetric::joint_space)
      .value("task_space", MVO::LengthMetric::task_space);
  mvo.def(py::init([](bool field_of_view, double epsilon, double lambda_, MVO::Evaluator evaluator,
                      MVO::Bound bound) {
            MVO o;
            o.field_of_view = field_of_view;
            o.epsilon = epsilon;
            o.lambda = lambda_;
            o.evaluator = evaluator;
            o.bound = bound;
            return o;
          }),
          py::kw_only(), py::arg("field_of_view") = MVO{}.field_of_view,
          py::arg("epsilon") = MVO{}.epsilon, py::arg("lambda_") = MVO{}.lambda,
          py::arg("evaluator") = MVO{}.evaluator, py::arg("bound") = MVO{}.bound)
      .def_readwrite("evaluator", &MVO::evaluator)
      .def_readwrite("bound", &MVO::bound)
      .def_readwrite("field_of_view", &MVO::field_of_view)
      .def_readwrite("epsilon", &MVO::epsilon)
      .def_readwrite("merge", &MVO::merge)
      .def_readwrite("max_depth", &MVO::max_depth)
      .def_readwrite("arc_accuracy", &MVO::arc_accuracy)
      .def_readwrite("lambda_", &MVO::lambda)
      .def_readwrite("length", &MVO::length)
      .def_readwrite("temporal", &MVO::temporal)
      .def_readwrite("hard", &MVO::hard)
      .def_readwrite("prohibitive", &MVO::prohibitive)
      .def("__repr__", [](const MVO& o) {
        std::ostringstream s;
        s << "MotionVisibilityOptions(field_of_view=" << (o.field_of_view ? "True" : "False")
          << ", epsilon=" << o.epsilon << ", lambda_=" << o.lambda << ")";
        return s.str();
      });

  py::enum_<SegmentLabel>(m, "SegmentLabel")
      .value("visible", SegmentLabel::visible)
      .value("occluded", SegmentLabel::occluded)
      .value("out_of_view", SegmentLabel::out_of_view)
      .value("occluded_and_out_of_view", SegmentLabel::occluded_and_out_of_view);

  py::class_<VisibilityCrossing> crossing(m, "VisibilityCrossing");
  py::enum_<VisibilityCrossing::Kind>(crossing, "Kind")
      .value("occlusion", VisibilityCrossing::Kind::occlusion)
      .value("field_of_view", VisibilityCrossing::Kind::field_of_view);
  crossing.def_readonly("tau", &VisibilityCrossing::tau)
      .def_readonly("point", &VisibilityCrossing::p_W)
      .def_readonly("kind", &VisibilityCrossing::kind);

  py::class_<LabelledSegment>(m, "LabelledSegment")
      .def_readonly("tau_begin", &LabelledSegment::tau_begin)
      .def_readonly("tau_end", &LabelledSegment::tau_end)
      .def_readonly("label", &LabelledSegment::label)
      .def_readonly("arc_length", &LabelledSegment::arc_length)
      .def("__repr__", [](const LabelledSegment& s) {
        std::ostringstream o;
        o << "LabelledSegment(" << s.tau_begin << ".." << s.tau_end << ", " << to_string(s.label)
          << ")";
        return o.str();
      });

  py::class_<MotionVisibility>(m, "MotionVisibility",
                               "Where along one motion the camera gains or loses its target, "
                               "and what that costs.")
      .def_readonly("crossings", &MotionVisibility::crossings)
      .def_readonly("segments", &MotionVisibility::segments)
      .def_readonly("w_occ", &MotionVisibility::w_occ)
      .def_readonly("w_dist", &MotionVisibility::w_dist)
      .def_readonly("weight", &MotionVisibility::weight)
      .def_readonly("time_out_of_sight", &MotionVisibility::time_out_of_sight)
      .def_readonly("longest_loss", &MotionVisibility::longest_loss)
      .def_readonly("sensor_arc", &MotionVisibility::sensor_arc)
      .def_readonly("distance_evaluations", &MotionVisibility::distance_evaluations)
      .def_readonly("visibility_evaluations", &MotionVisibility::visibility_evaluations)
      .def("reversed", &reversed)
      .def("__repr__", [](const MotionVisibility& v) {
        std::ostringstream o;
        o << "MotionVisibility(w_occ=" << v.w_occ << ", w_dist=" << v.w_dist
          << ", weight=" << v.weight << ", " << v.segments.size() << " segments)";
        return o.str();
      });

  py::bind_vector<std::vector<MotionVisibility>>(
      m, "MotionVisibilityList",
      "Edge visibilities in edge order (weigh_edges); indexable, with weights() as an array.")
      .def("weights",
           [](const std::vector<MotionVisibility>& v) {
             py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
             for (std::size_t i = 0; i < v.size(); ++i) a.mutable_data()[i] = v[i].weight;
             return a;
           })
      .def("w_occ", [](const std::vector<MotionVisibility>& v) {
        py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
        for (std::size_t i = 0; i < v.size(); ++i) a.mutable_data()[i] = v[i].w_occ;
        return a;
      });

  py::class_<VisibilityTarget>(m, "VisibilityTarget",
                               "What the camera must see: target `index` of a boundary "
                               "(adaptive evaluator) and/or a ray-cast oracle (dense). Keeps "
                               "both alive.")
      .def(py::init([](const geometry::OcclusionBoundary* boundary,
                       const geometry::LineOfSightOracle* oracle, std::size_t index,
                       std::optional<Eigen::Vector3d> target) {
             if (boundary == nullptr && oracle == nullptr) {
               throw InputError("a visibility target needs a boundary or an oracle");
             }
             VisibilityTarget t{boundary, oracle, index, Eigen::Vector3d::Zero()};
             if (boundary != nullptr) {
               if (index >= boundary->targets().size()) {
                 throw InputError("index " + std::to_string(index) + ": the boundary has " +
                                  std::to_string(boundary->targets().size()) + " target(s)");
               }
               t.target_W = boundary->targets()[index];
             }
             if (target) t.target_W = *target;
             if (boundary == nullptr && !target) {
               throw InputError("a visibility target with an oracle alone needs `target`");
             }
             return t;
           }),
           py::arg("boundary") = nullptr, py::arg("oracle") = nullptr, py::arg("index") = 0,
           py::arg("target") = py::none(), py::keep_alive<1, 2>(), py::keep_alive<1, 3>())
      .def_readonly("index", &VisibilityTarget::index)
      .def_readonly("target", &VisibilityTarget::target_W);

  m.def(
      "evaluate_motion",
      [](const RobotModel& robot, const VisibilityTarget& target, const Eigen::VectorXd& qa,
         const Eigen::VectorXd& qb, const MVO& options) {
        robot.check_configuration(qa, "qa");
        robot.check_configuration(qb, "qb");
        py::gil_scoped_release release;
        return evaluate_motion(robot, target, qa, qb, options);
      },
      py::arg("robot"), py::arg("target"), py::arg("qa"), py::arg("qb"), py::arg("options") = MVO{},
      "The visibility of the straight joint-space motion qa -> qb (qb already the nearest "
      "equivalent of qa for continuous joints).");
  m.def("longest_loss", &longest_loss, py::arg("motions"),
        "psi of a path: the longest contiguous out-of-sight arc [m].");
}

}  // namespace sightline::python
