// planning::ShareWork over the ranks of a job (shared_work.hpp).

#include "sightline/distributed/shared_work.hpp"

#include <string>
#include <vector>

namespace sightline::distributed {

planning::ShareWork share_among(const Communicator& comm) {
  return
      [&comm](std::size_t count, const std::function<std::string(std::size_t, std::size_t)>& run) {
        if (comm.size() == 1) return std::vector<std::string>{run(0, count)};
        const Block block = block_of(count, comm.rank(), comm.size());
        std::string mine;
        try {
          mine = run(block.begin, block.end);
        } catch (...) {
          comm.fail_with_current_exception();  // the other ranks learn it at their all_gather
        }
        return comm.all_gather(mine);
      };
}

}  // namespace sightline::distributed
