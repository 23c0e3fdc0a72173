// Edge weighting in blocks over the ranks (shared_weighing.hpp).

#include "sightline/distributed/shared_weighing.hpp"

#include <numeric>
#include <string>

#include "sightline/planning/edge_weights.hpp"

namespace sightline::distributed {

std::vector<planning::MotionVisibility> weigh_edges_shared(const Communicator& comm,
                                                           const planning::Roadmap& roadmap,
                                                           const planning::RobotModel& robot,
                                                           const planning::VisibilityTarget& target,
                                                           const planning::WeighOptions& options,
                                                           Delivery delivery) {
  if (comm.size() == 1) return planning::weigh_edges(roadmap, robot, target, options);
  const Block block = block_of(roadmap.edges().size(), comm.rank(), comm.size());
  std::vector<std::uint32_t> mine(block.end - block.begin);
  std::iota(mine.begin(), mine.end(), static_cast<std::uint32_t>(block.begin));
  auto own = planning::weigh_edges(roadmap, robot, target, options, mine);
  const auto parts = delivery == Delivery::every_rank
                         ? comm.all_gather(planning::encode_motions(own))
                         : comm.gather(planning::encode_motions(own));
  std::vector<planning::MotionVisibility> all;
  all.reserve(parts.empty() ? 0 : roadmap.edges().size());
  for (std::size_t r = 0; r < parts.size(); ++r) {
    // This rank's own block as it weighed it; the others' decoded.
    auto block_motions = r == static_cast<std::size_t>(comm.rank())
                             ? std::move(own)
                             : planning::decode_motions(
                                   parts[r], "edge visibilities from rank " + std::to_string(r));
    std::move(block_motions.begin(), block_motions.end(), std::back_inserter(all));
  }
  return all;
}

}  // namespace sightline::distributed
