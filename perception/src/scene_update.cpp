#include "sightline/perception/scene_update.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <set>
#include <sstream>
#include <utility>

#include "sightline/geometry/error.hpp"

namespace sightline::perception {
namespace {

bool same_pose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff() < 1e-6;
}

std::vector<Eigen::Vector3f> occupied_centres(const octomap::OcTree& tree) {
  std::vector<Eigen::Vector3f> out;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (tree.isNodeOccupied(*it)) out.emplace_back(it.getX(), it.getY(), it.getZ());
  }
  return out;
}

std::string name_of(const Scan& scan, std::size_t index) {
  return scan.source.empty() ? "scan " + std::to_string(index + 1) : scan.source.string();
}

}  // namespace

bool pose_trusted(const SceneBefore& before, const std::vector<Scan>& scans, std::size_t index,
                  const SceneUpdateOptions& options) {
  if (index < options.pose_given.size() && options.pose_given[index]) return true;
  const Eigen::Isometry3d& X = scans.at(index).X_WS;
  if (same_pose(X, Eigen::Isometry3d::Identity())) return false;
  for (const auto& old : before.scan_poses_W) {
    if (same_pose(X, old)) return false;
  }
  for (std::size_t k = 0; k < scans.size(); ++k) {
    if (k != index && same_pose(X, scans[k].X_WS)) return false;
  }
  return true;
}

UpdatedScene update_scene(const SceneBefore& before, const std::vector<Scan>& scans,
                          const SceneUpdateOptions& options, const BuildProgress& progress) {
  std::vector<ScanAlignment> alignments(scans.size());
  std::vector<Scan> aligned;
  aligned.reserve(scans.size());
  std::vector<Eigen::Vector3f> octree_reference;
  for (std::size_t s = 0; s < scans.size(); ++s) {
    throw_if_cancelled(options.build.cancelled);
    auto& a = alignments[s];
    const bool given = s < options.pose_given.size() && options.pose_given[s];
    if (options.alignment.method == AlignmentMethod::off) {
      a.status = AlignmentStatus::off;
    } else if (given || (options.align == AlignScans::untrusted &&
                         pose_trusted(before, scans, s, options))) {
      a.status = AlignmentStatus::trusted;
    } else {
      const std::vector<Eigen::Vector3f>* reference = &before.reference_points_W;
      if (reference->empty() && before.octree) {
        if (octree_reference.empty()) octree_reference = occupied_centres(*before.octree);
        reference = &octree_reference;
      }
      if (reference->empty()) {
        throw InputError(name_of(scans[s], s) +
                         ": its pose cannot be trusted (the identity, or the pose of another "
                         "scan) and the scene holds no points or octree to align it to; give "
                         "its pose (FILE@POSE) or switch alignment off");
      }
      // Octree centres sit up to half a cell off the surfaces: measure the fit at that scale.
      ScanAlignmentOptions alignment = options.alignment;
      if (reference == &octree_reference) {
        const double cell = before.octree->getResolution();
        alignment.inlier_distance = std::max(alignment.inlier_distance, cell);
        alignment.max_rmse = std::max(alignment.max_rmse, 0.6 * cell);
        alignment.voxel = std::max(alignment.voxel, cell);
      }
      a = align_scan(*reference, scans[s], alignment);
      if (a.status == AlignmentStatus::failed) {
        std::ostringstream m;
        m << name_of(scans[s], s) << ": aligning it to the scene (" << enum_name(a.method)
          << ") failed: " << a.problem << " (overlap " << a.overlap_before << " -> " << a.overlap
          << ", RMS " << a.rmse_before << " -> " << a.rmse
          << " m); give its pose (FILE@POSE) or switch alignment off";
        throw InputError(m.str());
      }
    }
    aligned.push_back(a.status == AlignmentStatus::aligned ? corrected(scans[s], a.correction_W)
                                                           : scans[s]);
  }
  UpdatedScene updated =
      update_scene(before, build_scene(aligned, options.build, progress), options);
  updated.alignments = std::move(alignments);
  for (const auto& s : aligned) updated.scan_poses_W.push_back(s.X_WS);
  updated.reference_points_W = alignment_reference(aligned, options.reference_voxel);
  return updated;
}

UpdatedScene update_scene(const SceneBefore& before, BuiltScene rebuilt,
                          const SceneUpdateOptions& options) {
  UpdatedScene updated;
  std::vector<geometry::Occluder> fresh;
  std::vector<const BuiltObject*> fresh_object;
  for (const auto& o : rebuilt.objects) {
    if (o.occludes) {
      fresh.push_back(o.occluder);
      fresh_object.push_back(&o);
    } else {
      updated.obstacles.push_back(o.occluder);
    }
  }
  if (before.octree && rebuilt.octree) {
    updated.change =
        compare_scenes(before.occluders, fresh, *before.octree, *rebuilt.octree, options.change);
  } else {
    updated.change = compare_objects(before.occluders, fresh, options.change);
  }
  const SceneChange& change = updated.change;

  for (const auto& id : change.unchanged) {
    for (const auto& o : before.occluders) {
      if (o.id == id) updated.occluders.push_back(o);
    }
    if (const auto m = before.methods.find(id); m != before.methods.end())
      updated.methods[id] = m->second;
  }
  for (const auto& m : change.moved) {
    updated.occluders.push_back({m.id, fresh[m.new_index].mesh});
    updated.methods[m.id] = fresh_object[m.new_index]->method;
  }
  std::set<std::string> used;
  for (const auto& o : before.occluders) used.insert(o.id);
  for (const auto& o : updated.obstacles) used.insert(o.id);
  std::size_t next = 0;
  auto add = [&](std::size_t index, std::vector<std::string>& ids) {
    std::string id;
    do id = options.build.id_prefix + std::to_string(next++);
    while (used.contains(id));
    used.insert(id);
    ids.push_back(id);
    updated.occluders.push_back({id, fresh[index].mesh});
    updated.methods[id] = fresh_object[index]->method;
  };
  for (const std::size_t a : change.added) add(a, updated.added_ids);
  for (const std::size_t o : change.observed) add(o, updated.observed_ids);
  for (const auto& o : rebuilt.objects) {
    if (!o.occludes) updated.methods[o.occluder.id] = o.method;
  }
  updated.rebuilt = std::move(rebuilt);  // fresh_object points into it: last
  return updated;
}

}  // namespace sightline::perception
