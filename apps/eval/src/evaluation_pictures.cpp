// sightline eval: the pictures of a trial -- a top-down plot of the roadmap, occluders and both
// paths (as the thesis's Fig. 6.12) and frames seen from the sensor along both paths (as Figs.
// 6.3, 6.4 and 6.10) -- and a 3D viewer page of both paths (sightline::viewer).

#include <cctype>
#include <cmath>
#include <sstream>

#include "evaluation_output.hpp"
#include "sightline/geometry/frustum.hpp"
#include "sightline/pictures/pictures.hpp"
#include "sightline/viewer/viewer.hpp"

namespace sightline::apps {
namespace {

constexpr double kMaxJointStep = 0.02;  // [rad] between drawn samples
constexpr std::size_t kFrames = 6;      // frames per path

struct Sampled {
  std::vector<Eigen::Isometry3d> poses;  // sensor poses
  std::vector<bool> seen;
};

// The sensor along a path, densely, and whether it sees the target at each sample.
Sampled sample_path(const PictureInputs& in, const std::vector<std::uint32_t>& nodes,
                    const CancelHook& cancelled) {
  const geometry::CameraFrustum frustum(in.robot.mount().field_of_view);
  const Eigen::Vector3d& target = in.experiment.target_W;
  Sampled s;
  for (std::size_t i = 0; i + 1 < nodes.size(); ++i) {
    throw_if_cancelled(cancelled);
    const Eigen::VectorXd& qa = in.roadmap.nodes()[nodes[i]].q;
    const Eigen::VectorXd qb = in.robot.nearest_equivalent(qa, in.roadmap.nodes()[nodes[i + 1]].q);
    const auto steps = std::max<long>(
        1, static_cast<long>(std::ceil((qb - qa).cwiseAbs().maxCoeff() / kMaxJointStep)));
    for (long k = i == 0 ? 0 : 1; k <= steps; ++k) {
      const double tau = static_cast<double>(k) / static_cast<double>(steps);
      const Eigen::Isometry3d X = in.robot.sensor_pose((1 - tau) * qa + tau * qb);
      const bool in_view =
          !in.experiment.visibility.field_of_view || frustum.contains(X.inverse() * target);
      s.poses.push_back(X);
      s.seen.push_back(in_view && in.boundary.visible(X.translation(), 0));
    }
  }
  return s;
}

// The camera of a frame: the sensor itself, or -- when the experiment ignores the field of
// view, as the thesis's Figs. 6.3/6.4 did -- a camera at the sensor turned towards the target.
Eigen::Isometry3d frame_camera(const PictureInputs& in, const Eigen::Isometry3d& X_WS) {
  if (in.experiment.visibility.field_of_view) return X_WS;
  const Eigen::Vector3d p = X_WS.translation();
  const Eigen::Vector3d z = (in.experiment.target_W - p).normalized();
  Eigen::Vector3d x = Eigen::Vector3d::UnitZ().cross(z);
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX();
  x.normalize();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear().col(0) = x;
  X.linear().col(1) = z.cross(x);  // image y down
  X.linear().col(2) = z;
  X.translation() = p;
  return X;
}

std::string slug(const std::string& name) {
  std::string out;
  for (char c : name)
    out += std::isalnum(static_cast<unsigned char>(c)) ? static_cast<char>(std::tolower(c)) : '_';
  return out;
}

// A path as the viewer shows it: the roadmap nodes' configurations, timed at 1 rad (or m) of
// joint-space distance per second (the viewer interpolates linearly between them, as the
// planner's edges do).
viewer::ViewerPath viewer_path(const PictureInputs& in, const std::string& name,
                               const std::vector<std::uint32_t>& nodes) {
  viewer::ViewerPath p{name, {}, {}};
  for (std::uint32_t n : nodes) {
    const Eigen::VectorXd& q = in.roadmap.nodes()[n].q;
    p.times.push_back(p.configurations.empty()
                          ? 0.0
                          : p.times.back() + in.robot.joint_distance(p.configurations.back(), q));
    p.configurations.push_back(q);
  }
  return p;
}

std::string metres(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v << " m";
  return s.str();
}

}  // namespace

void draw_trial_pictures(TrialResult& trial, const PictureInputs& in,
                         const EvaluationOptions& options, const std::filesystem::path& folder) {
  TopDownPlot base;
  base.occluders = in.occluders;
  for (const auto& o : in.obstacles) {
    if (geometry::bounding_box(o.mesh).max().z() > 0.01)
      base.obstacles.push_back(o);  // floors would cover the plot
  }
  for (const auto& n : in.roadmap.nodes()) base.roadmap_W.push_back(n.X_WS.translation());
  base.target_W = in.experiment.target_W;
  base.cancelled = options.cancelled;
  ViewScene scene;
  for (const auto& o : in.occluders) scene.occluders.push_back(o.mesh);
  for (const auto& o : in.obstacles) scene.obstacles.push_back(o.mesh);
  scene.target_W = in.experiment.target_W;
  scene.cancelled = options.cancelled;
  const auto& fov = in.robot.mount().field_of_view;

  const std::size_t count = std::min(options.picture_queries, trial.queries.size());
  for (std::size_t q = 0; q < count; ++q) {
    if (options.progress) options.progress("pictures: " + trial.name, q, count);
    throw_if_cancelled(options.cancelled);
    const QueryRecord& query = trial.queries[q];
    if (query.aware.nodes.empty() || query.shortest.nodes.empty()) continue;
    const Sampled shortest = sample_path(in, query.shortest.nodes, options.cancelled);
    const Sampled aware = sample_path(in, query.aware.nodes, options.cancelled);
    const std::string stem =
        slug(in.experiment.name + "_" + trial.name) + "_query_" + std::to_string(q + 1);

    TopDownPlot plot = base;
    plot.title = in.experiment.name + ", " + trial.name + ", query " + std::to_string(q + 1) +
                 ": node " + std::to_string(query.start) + " to " + std::to_string(query.goal);
    auto plot_path = [](const std::string& label, Rgb colour, const Sampled& s) {
      PlotPath p{label, colour, {}, s.seen};
      for (const auto& X : s.poses) p.sensor_W.push_back(X.translation());
      return p;
    };
    plot.paths.push_back(plot_path("shortest (" + metres(query.shortest.w_occ) + " unseen)",
                                   {230, 140, 0}, shortest));
    plot.paths.push_back(plot_path("visibility-aware (" + metres(query.aware.w_occ) + " unseen)",
                                   {0, 90, 200}, aware));
    const auto top = folder / (stem + "_top.svg");
    write_svg(top, top_down_svg(plot));

    std::vector<std::vector<Image>> rows;
    for (const Sampled* s : {&shortest, &aware}) {
      std::vector<Image> row;
      for (std::size_t f = 0; f < kFrames; ++f) {
        throw_if_cancelled(options.cancelled);
        const std::size_t i = (s->poses.size() - 1) * f / (kFrames - 1);
        const ViewCamera camera{frame_camera(in, s->poses[i]), fov.horizontal_fov, fov.vertical_fov,
                                160, 120};
        row.push_back(render_view(scene, camera).image);
        draw_text(row.back(), 4, 4, std::to_string(f + 1), {255, 255, 255});
      }
      rows.push_back(std::move(row));
    }
    const auto frames = folder / (stem + "_frames.png");
    write_png(
        frames,
        contact_sheet(
            rows, {"shortest path: " + metres(query.shortest.w_occ) + " without the target",
                   "visibility-aware path: " + metres(query.aware.w_occ) + " without the target"}));
    trial.pictures.push_back(std::filesystem::path("pictures") / top.filename());
    trial.pictures.push_back(std::filesystem::path("pictures") / frames.filename());

    // The viewer page needs three.js (npm, scripts/install-deps): without it, no page.
    if (std::filesystem::is_regular_file(viewer::default_three_module())) {
      viewer::ViewerInputs page{.robot = &in.robot,
                                .occluders = in.occluders,
                                .obstacles = in.obstacles,
                                .boundary = &in.boundary,
                                .target = 0,
                                .target_W = in.experiment.target_W,
                                .roadmap_W = base.roadmap_W,
                                .paths = {viewer_path(in, "shortest", query.shortest.nodes),
                                          viewer_path(in, "visibility-aware", query.aware.nodes)},
                                .home = {}};
      viewer::ViewerOptions page_options;
      page_options.title = plot.title;
      page_options.field_of_view = in.experiment.visibility.field_of_view;
      const auto html = folder / (stem + "_view.html");
      viewer::write_viewer_page(html, page, page_options);
      trial.pictures.push_back(std::filesystem::path("pictures") / html.filename());
    }
  }
  if (options.progress) options.progress("pictures: " + trial.name, count, count);
}

}  // namespace sightline::apps
