#pragma once
/// @file
/// The static planner's precomputed edge visibility, saved beside its roadmap.
///
/// Weighting every edge is the expensive step of the static planner (thesis section 4.6: 26 h
/// for experiment 3), and its result depends on more than the roadmap: the occluders, the
/// target and the evaluator's options. So weights live in their own file, bound to one roadmap
/// by its digest and holding the scene they were computed in (occluder meshes with ids, which
/// are small); a later run reuses them when everything matches, and a scene change re-weighs
/// only what the change can reach (replanning.hpp) because the old scene is in the file.

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "sightline/geometry/scene.hpp"
#include "sightline/planning/motion_visibility.hpp"
#include "sightline/planning/roadmap.hpp"

namespace sightline::planning {

/// The edge-weights file format save_edge_weights writes (see EdgeWeights::version).
inline constexpr std::uint32_t kEdgeWeightsVersion = 2;

struct EdgeWeights {
  std::uint64_t roadmap_digest = 0;  ///< roadmap_digest() of their roadmap (roadmap.hpp)
  Eigen::Vector3d target_W = Eigen::Vector3d::Zero();
  MotionVisibilityOptions options;
  std::vector<geometry::Occluder> occluders;  ///< the scene they were computed in
  std::vector<MotionVisibility> edges;        ///< per roadmap edge, motion edge.a -> edge.b
  /// The file format's version it was read from (save_edge_weights writes the newest). An older
  /// version's weights came from an older evaluator: they load, but match no query.
  std::uint32_t version = kEdgeWeightsVersion;
};

/// Whether two option sets give the same edge visibility (every field that changes a result).
[[nodiscard]] bool same_results(const MotionVisibilityOptions& a, const MotionVisibilityOptions& b);

/// Whether the weights were computed for this roadmap (by its digest, which covers the robot and
/// the obstacles it was checked against: RoadmapProvenance), scene (occluder ids and meshes),
/// target and options.
[[nodiscard]] bool weights_match(const EdgeWeights& weights, const Roadmap& roadmap,
                                 const std::vector<geometry::Occluder>& occluders,
                                 const Eigen::Vector3d& target_W,
                                 const MotionVisibilityOptions& options);

/// Writes weights atomically in sightline's versioned format.
void save_edge_weights(const std::filesystem::path& path, const EdgeWeights& weights);
/// Reads weights. Throws InputError for a file that is not a weights file, truncated or
/// corrupted (checksum), of a newer version, or holding values no weights have (negative or NaN
/// penalties and lengths, points not finite or beyond kRoadmapCoordinateBound).
[[nodiscard]] EdgeWeights load_edge_weights(const std::filesystem::path& path);

/// Edge visibilities as bytes, in the weights file's encoding of an edge (every field, doubles
/// bit for bit): what the processes of a distributed job send each other (apps/distributed).
[[nodiscard]] std::string encode_motions(const std::vector<MotionVisibility>& motions);
/// The inverse of encode_motions. Throws InputError, naming `source`, for bytes that are not
/// such an encoding (truncated, trailing bytes, values no weights have).
[[nodiscard]] std::vector<MotionVisibility> decode_motions(std::string_view bytes,
                                                           const std::string& source);

}  // namespace sightline::planning
