#pragma once
/// @file
/// The static planner's edge weighting (planning::weigh_edges) shared among the ranks of a job:
/// the edges in contiguous blocks, one per rank (block_of), each rank weighing its block with
/// its own threads, the visibilities then gathered in edge order. The result is the one a
/// single process computes, bit for bit (each edge's visibility depends on that edge alone), but
/// for the sample counts of the other ranks' edges, which the messages (like the weights file)
/// do not carry: a rank keeps its own block as it weighed it and decodes the others'.

#include <vector>

#include "sightline/distributed/communicator.hpp"
#include "sightline/planning/planners.hpp"

namespace sightline::distributed {

/// Which ranks receive the gathered visibilities.
enum class Delivery {
  every_rank,  ///< every rank (each answers queries with them)
  root_only,   ///< rank 0; the others get an empty vector
};

/// weigh_edges(roadmap, robot, target, options) over the ranks of `comm`. options.progress sees
/// this rank's block. Every rank calls it (a collective).
[[nodiscard]] std::vector<planning::MotionVisibility> weigh_edges_shared(
    const Communicator& comm, const planning::Roadmap& roadmap, const planning::RobotModel& robot,
    const planning::VisibilityTarget& target, const planning::WeighOptions& options,
    Delivery delivery);

}  // namespace sightline::distributed
