#pragma once
/// @file
/// planning::ShareWork over the ranks of a job: rank r runs block_of(count, r, size) and every
/// rank receives every block's bytes (all_gather), so that work such as the roadmap build's
/// collision checks is shared while every rank ends with the same result.
#include "sightline/distributed/communicator.hpp"
#include "sightline/planning/roadmap.hpp"

namespace sightline::distributed {

/// The blocks of a ShareWork call over `comm` (which must outlive the returned function). Every
/// rank calls it with the same count, in the same order (a collective). A block that throws on
/// one rank (bad input, an interrupt) fails the job on every rank (Communicator::check); with
/// one rank it runs the whole range here.
[[nodiscard]] planning::ShareWork share_among(const Communicator& comm);

}  // namespace sightline::distributed
