// Scan-to-scene registration with PCL (ICP, GICP, NDT) on downsampled clouds.

// GCC 12 warns falsely (-Warray-bounds) inside Eigen's Umeyama and PCL's SVD transformation
// estimation, instantiated here by PCL's registration templates (a 3-vector read as a 4-float
// packet that Eigen masks), and (-Wmaybe-uninitialized) on the singular values of the JacobiSVD
// in PCL's NDT step once the registrations share one set-up function and inline differently;
// the warnings are about their code, not ours.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Warray-bounds"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include "sightline/perception/scan_alignment.hpp"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/ndt.h>

#include <chrono>
#include <cmath>
#include <optional>
#include <sstream>

#include "pcl_console_internal.hpp"
#include "sightline/geometry/error.hpp"
#include "voxel_grid_internal.hpp"

namespace sightline::perception {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

// Alignment clouds on a voxel grid; a grid too fine for the span is coarsened, not refused: a
// coarser cloud still registers.
Cloud::Ptr downsampled(const Cloud::Ptr& cloud, double voxel) {
  return internal::downsample(cloud, voxel, internal::TooManyCells::coarsen);
}

Cloud::Ptr finite_cloud(const std::vector<Eigen::Vector3f>& points) {
  Cloud::Ptr cloud(new Cloud);
  cloud->reserve(points.size());
  for (const auto& p : points) {
    if (p.allFinite()) cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  }
  return cloud;
}

struct Fit {
  double overlap = 0.0, rmse = 0.0;
};

Fit fit_of(const Cloud& scan, const Eigen::Isometry3f& X, const pcl::KdTreeFLANN<pcl::PointXYZ>& kd,
           double inlier_distance) {
  std::size_t inliers = 0;
  double sum = 0.0;
  pcl::Indices index(1);
  std::vector<float> d2(1);
  const double limit = inlier_distance * inlier_distance;
  for (const auto& p : scan) {
    const Eigen::Vector3f q = X.linear() * Eigen::Vector3f(p.x, p.y, p.z) + X.translation();
    if (kd.nearestKSearch(pcl::PointXYZ(q.x(), q.y(), q.z()), 1, index, d2) < 1) continue;
    if (d2[0] > limit) continue;
    ++inliers;
    sum += d2[0];
  }
  Fit f;
  if (!scan.empty()) f.overlap = static_cast<double>(inliers) / static_cast<double>(scan.size());
  if (inliers > 0) f.rmse = std::sqrt(sum / static_cast<double>(inliers));
  return f;
}

// The set-up the three registrations share, and the run: source, target, iterations and stopping
// rules. ICP and GICP pair each point with the nearest one up to `correspondence` metres and stop
// when the transform or the fit changes by less than 1e-8; NDT matches against its grid (no
// pairing distance) and stops at a transform change of 1e-6, as PCL's NDT tutorial does.
Eigen::Matrix4f registered(pcl::Registration<pcl::PointXYZ, pcl::PointXYZ>& registration,
                           const Cloud::Ptr& source, const Cloud::Ptr& target, int iterations,
                           std::optional<float> correspondence, bool& converged) {
  registration.setInputSource(source);
  registration.setInputTarget(target);
  registration.setMaximumIterations(iterations);
  if (correspondence) {
    registration.setMaxCorrespondenceDistance(*correspondence);
    registration.setTransformationEpsilon(1e-8);
    registration.setEuclideanFitnessEpsilon(1e-8);
  } else {
    registration.setTransformationEpsilon(1e-6);
  }
  Cloud aligned;
  registration.align(aligned);
  converged = registration.hasConverged();
  return registration.getFinalTransformation();
}

void check(const ScanAlignmentOptions& o) {
  auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  if (o.method == AlignmentMethod::off) throw InputError("scan alignment: method is off");
  if (!positive(o.voxel) || !positive(o.max_correspondence_distance) ||
      !positive(o.inlier_distance) || !positive(o.max_rmse) || !positive(o.ndt_resolution) ||
      !positive(o.max_translation) || !positive(o.max_rotation) || o.max_iterations < 1 ||
      !(o.min_overlap >= 0.0 && o.min_overlap <= 1.0)) {
    throw InputError(
        "scan alignment options: voxel, distances, limits and iterations must be positive, "
        "min overlap in [0, 1]");
  }
}

}  // namespace

std::vector<Eigen::Vector3f> alignment_reference(const std::vector<Scan>& scans, double voxel) {
  if (!(voxel > 0.0) || !std::isfinite(voxel))
    throw InputError("alignment reference: voxel must be positive");
  Cloud::Ptr all(new Cloud);
  for (const auto& s : scans) {
    for (const auto& p : s.points_W) {
      if (p.allFinite()) all->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    }
  }
  const internal::QuietPcl quiet;
  const auto down = downsampled(all, voxel);
  std::vector<Eigen::Vector3f> out;
  out.reserve(down->size());
  for (const auto& p : *down) out.emplace_back(p.x, p.y, p.z);
  return out;
}

Scan corrected(const Scan& scan, const Eigen::Isometry3d& correction_W) {
  Scan out = scan;
  const Eigen::Matrix3f R = correction_W.linear().cast<float>();
  const Eigen::Vector3f t = correction_W.translation().cast<float>();
  for (auto& p : out.points_W) {
    if (p.allFinite()) p = R * p + t;
  }
  out.X_WS = correction_W * scan.X_WS;
  return out;
}

ScanAlignment align_scan(const std::vector<Eigen::Vector3f>& reference_W, const Scan& scan,
                         const ScanAlignmentOptions& options) {
  check(options);
  if (reference_W.empty()) throw InputError("scan alignment: the reference has no point");
  const auto start = std::chrono::steady_clock::now();
  const internal::QuietPcl quiet;
  ScanAlignment result;
  result.method = options.method;
  const auto target = downsampled(finite_cloud(reference_W), options.voxel);
  const auto source = downsampled(finite_cloud(scan.points_W), options.voxel);
  result.points = source->size();
  result.reference_points = target->size();
  pcl::KdTreeFLANN<pcl::PointXYZ> kd;
  kd.setInputCloud(target);
  const Fit before = fit_of(*source, Eigen::Isometry3f::Identity(), kd, options.inlier_distance);
  result.overlap_before = before.overlap;
  result.rmse_before = before.rmse;
  auto finish = [&](std::string problem) {
    result.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!problem.empty()) {
      result.status = AlignmentStatus::failed;
      result.problem = std::move(problem);
      result.correction_W = Eigen::Isometry3d::Identity();
    }
    return result;
  };
  // GICP estimates covariances from 20 neighbours; fewer points are not a cloud to register.
  if (source->size() < 30 || target->size() < 30)
    return finish("too few points to register (" + std::to_string(source->size()) +
                  " in the scan, " + std::to_string(target->size()) + " in the scene after a " +
                  std::to_string(options.voxel) + " m voxel grid)");

  Eigen::Matrix4f T = Eigen::Matrix4f::Identity();
  const auto distance = static_cast<float>(options.max_correspondence_distance);
  switch (options.method) {
    case AlignmentMethod::icp: {
      pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
      T = registered(icp, source, target, options.max_iterations, distance, result.converged);
      break;
    }
    case AlignmentMethod::ndt: {
      pcl::NormalDistributionsTransform<pcl::PointXYZ, pcl::PointXYZ> ndt;
      ndt.setResolution(static_cast<float>(options.ndt_resolution));
      ndt.setStepSize(0.1);
      T = registered(ndt, source, target, options.max_iterations, std::nullopt, result.converged);
      break;
    }
    default: {
      pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> gicp;
      T = registered(gicp, source, target, options.max_iterations, distance, result.converged);
      break;
    }
  }
  if (!T.allFinite()) return finish("the registration gave a non-finite transform");
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.matrix() = T.cast<double>();
  // Re-orthonormalize: PCL accumulates the transform in float.
  X.linear() = Eigen::Quaterniond(X.rotation()).normalized().toRotationMatrix();
  result.correction_W = X;
  result.translation = X.translation().norm();
  result.rotation = Eigen::AngleAxisd(X.rotation()).angle();
  const Fit after = fit_of(*source, X.cast<float>(), kd, options.inlier_distance);
  result.overlap = after.overlap;
  result.rmse = after.rmse;

  std::ostringstream why;
  if (!result.converged) {
    why << "the registration did not converge in " << options.max_iterations << " iterations";
  } else if (result.translation > options.max_translation ||
             result.rotation > options.max_rotation) {
    why << "the correction (" << result.translation << " m, " << result.rotation
        << " rad) exceeds the limit (" << options.max_translation << " m, " << options.max_rotation
        << " rad)";
  } else if (result.overlap < options.min_overlap) {
    why << "only " << 100.0 * result.overlap << "% of the scan's points lie within "
        << options.inlier_distance << " m of the scene afterwards (at least "
        << 100.0 * options.min_overlap << "% needed)";
  } else if (result.rmse > options.max_rmse) {
    why << "the points lie " << result.rmse << " m (RMS) from the scene afterwards (at most "
        << options.max_rmse << " m allowed)";
  }
  if (why.str().empty()) {
    const bool better = result.overlap >= result.overlap_before + options.min_overlap_gain &&
                        result.rmse <= result.rmse_before;
    result.status = better ? AlignmentStatus::aligned : AlignmentStatus::kept;
  }
  return finish(why.str());
}

}  // namespace sightline::perception
