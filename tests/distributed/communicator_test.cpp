// The communicator as one process (what every test and plain run sees), the blocks the ranks
// take, and the bytes edge visibilities travel as. The collectives over several ranks are tested
// under mpirun by mpi_eval_test.sh.

#include "sightline/distributed/communicator.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "expect_throws.hpp"
#include "sightline/distributed/message.hpp"
#include "sightline/geometry/cancellation.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/planning/edge_weights.hpp"

namespace sightline::distributed {
namespace {

TEST(BlockOf, ContiguousBlocksCoverEveryItemOnceInOrder) {
  for (std::size_t count : {0u, 1u, 2u, 7u, 31115u}) {
    for (int size : {1, 2, 3, 16, 64}) {
      std::size_t next = 0, shortest = count, longest = 0;
      for (int rank = 0; rank < size; ++rank) {
        const Block b = block_of(count, rank, size);
        EXPECT_EQ(b.begin, next) << count << " items, rank " << rank << " of " << size;
        EXPECT_LE(b.begin, b.end);
        shortest = std::min(shortest, b.end - b.begin);
        longest = std::max(longest, b.end - b.begin);
        next = b.end;
      }
      EXPECT_EQ(next, count);
      EXPECT_LE(longest - std::min(shortest, longest), 1u);  // balanced
    }
  }
  EXPECT_THROW((void)block_of(10, 3, 3), std::invalid_argument);
}

TEST(Communicator, OneProcessCollectivesAreTheIdentity) {
  const Communicator& self = Communicator::self();
  EXPECT_EQ(self.rank(), 0);
  EXPECT_EQ(self.size(), 1);
  EXPECT_TRUE(self.is_root());
  const std::string bytes("a\0b", 3);
  EXPECT_EQ(self.gather(bytes), std::vector<std::string>{bytes});
  EXPECT_EQ(self.all_gather(bytes), std::vector<std::string>{bytes});
  EXPECT_EQ(self.broadcast(bytes), bytes);
  EXPECT_NO_THROW(self.check());
  // Tests run without mpirun: the world is this process.
  EXPECT_EQ(Communicator::world().size(), 1);
}

TEST(Communicator, AFailureIsAgreedAsJobFailedWithItsKind) {
  const Communicator& self = Communicator::self();
  try {
    self.check("bad shard", FailureKind::input);
    FAIL() << "no JobFailed";
  } catch (const JobFailed& e) {
    EXPECT_EQ(e.rank(), 0);
    EXPECT_EQ(e.kind(), FailureKind::input);
    EXPECT_EQ(e.message(), "bad shard");
    EXPECT_STREQ(e.what(), "rank 0 of 1: bad shard");
  }
  const auto kind_of = [&](auto thrown) {
    try {
      try {
        throw thrown;
      } catch (...) {
        self.fail_with_current_exception();
      }
    } catch (const JobFailed& e) {
      return e.kind();
    }
    return FailureKind::usage;  // not reached
  };
  EXPECT_EQ(kind_of(InputError("x")), FailureKind::input);
  EXPECT_EQ(kind_of(FileError("x")), FailureKind::input);
  EXPECT_EQ(kind_of(Cancelled()), FailureKind::interrupted);
  EXPECT_EQ(kind_of(std::logic_error("x")), FailureKind::internal);
  EXPECT_EQ(kind_of(42), FailureKind::internal);
}

TEST(Message, ValuesComeBackBitForBit) {
  MessageWriter w;
  w.put(0.1 + 0.2);
  w.put(std::uint32_t{7});
  w.put_text("text");
  w.put(-0.0);
  MessageReader r(w.bytes());
  EXPECT_EQ(r.get<double>(), 0.1 + 0.2);
  EXPECT_EQ(r.get<std::uint32_t>(), 7u);
  EXPECT_EQ(r.get_text(), "text");
  EXPECT_TRUE(std::signbit(r.get<double>()));
  EXPECT_TRUE(r.done());
  EXPECT_THROW((void)r.get<char>(), std::runtime_error);
}

// Random motions (the fields a weights file holds) survive encode_motions / decode_motions.
TEST(EdgeVisibilityBytes, RoundTripAndRefuseDamage) {
  std::mt19937_64 rng(20);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<planning::MotionVisibility> motions(5);
  for (auto& m : motions) {
    m.crossings.push_back(
        {u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)), planning::VisibilityCrossing::Kind{}});
    m.segments.push_back({0.0, 1.0, planning::SegmentLabel{}, u(rng)});
    m.w_occ = u(rng);
    m.w_dist = u(rng);
    m.weight = u(rng);
    m.sensor_arc = u(rng);
    m.fk_evaluations = rng() % 1000;
  }
  const std::string bytes = planning::encode_motions(motions);
  const auto back = planning::decode_motions(bytes, "test");
  ASSERT_EQ(back.size(), motions.size());
  EXPECT_EQ(planning::encode_motions(back), bytes);
  for (std::size_t i = 0; i < motions.size(); ++i) {
    EXPECT_EQ(back[i].w_occ, motions[i].w_occ);
    EXPECT_EQ(back[i].crossings[0].p_W, motions[i].crossings[0].p_W);
    EXPECT_EQ(back[i].fk_evaluations, motions[i].fk_evaluations);
  }
  EXPECT_THROWS_MESSAGE((void)planning::decode_motions(bytes.substr(0, bytes.size() - 1), "cut"),
                        InputError, "cut");
  EXPECT_THROWS_MESSAGE((void)planning::decode_motions(bytes + "x", "long"), InputError,
                        "trailing bytes");
}

}  // namespace
}  // namespace sightline::distributed
