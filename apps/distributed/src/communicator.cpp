// The job's communicator over MPI's C API (SIGHTLINE_HAVE_MPI), or one process without it.

#include "sightline/distributed/communicator.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <limits>
#include <thread>

#include "sightline/geometry/cancellation.hpp"
#include "sightline/geometry/error.hpp"

#if SIGHTLINE_HAVE_MPI
#include <mpi.h>
#endif

namespace sightline::distributed {
namespace {

// The job as the Session made it; rank 0 of 1 until then (and without MPI).
struct World {
  int rank = 0;
  int size = 1;
  bool mpi = false;  // this process initialised MPI
};
World g_world;

#if SIGHTLINE_HAVE_MPI
// Started by a launcher that makes an MPI job of several processes: Open MPI's mpirun sets
// OMPI_COMM_WORLD_SIZE, PMIx launchers (srun --mpi=pmix, prterun) PMIX_RANK, PMI-1/2 ones (srun
// --mpi=pmi2, MPICH's hydra) PMI_RANK. Without one MPI_Init would make a singleton job, which
// costs Open MPI over half a second per start, so plain runs skip it.
bool launched_as_job() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"}) {
    if (std::getenv(name) != nullptr) return true;
  }
  const char* forced = std::getenv("SIGHTLINE_MPI_INIT");
  return forced != nullptr && std::string_view(forced) == "1";
}

// Messages go in pieces MPI's int counts can describe.
constexpr std::size_t kPiece = std::size_t{1} << 30;

void send_bytes(std::string_view bytes, int to) {
  std::uint64_t n = bytes.size();
  MPI_Send(&n, 1, MPI_UINT64_T, to, 0, MPI_COMM_WORLD);
  for (std::size_t at = 0; at < bytes.size(); at += kPiece) {
    const int count = static_cast<int>(std::min(kPiece, bytes.size() - at));
    MPI_Send(bytes.data() + at, count, MPI_BYTE, to, 0, MPI_COMM_WORLD);
  }
}

std::string receive_bytes(int from) {
  std::uint64_t n = 0;
  MPI_Recv(&n, 1, MPI_UINT64_T, from, 0, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  std::string bytes(n, '\0');
  for (std::size_t at = 0; at < bytes.size(); at += kPiece) {
    const int count = static_cast<int>(std::min(kPiece, bytes.size() - at));
    MPI_Recv(bytes.data() + at, count, MPI_BYTE, from, 0, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  }
  return bytes;
}

// Waits for every rank to arrive, idle: Open MPI's blocking collectives spin at full speed, so a
// rank waiting for rank 0 (which builds the roadmap, or draws the pictures, with all its
// threads) would take a core from it on a shared node.
void wait_for_every_rank() {
  MPI_Request arrived = MPI_REQUEST_NULL;
  MPI_Ibarrier(MPI_COMM_WORLD, &arrived);
  for (int done = 0;;) {
    MPI_Test(&arrived, &done, MPI_STATUS_IGNORE);
    if (done != 0) return;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}

std::string broadcast_from(int root, std::string bytes) {
  std::uint64_t n = bytes.size();
  MPI_Bcast(&n, 1, MPI_UINT64_T, root, MPI_COMM_WORLD);
  bytes.resize(n);
  for (std::size_t at = 0; at < bytes.size(); at += kPiece) {
    const int count = static_cast<int>(std::min(kPiece, bytes.size() - at));
    MPI_Bcast(bytes.data() + at, count, MPI_BYTE, root, MPI_COMM_WORLD);
  }
  return bytes;
}
#endif

std::string describe(int rank, int size, const std::string& message) {
  return "rank " + std::to_string(rank) + " of " + std::to_string(size) + ": " + message;
}

}  // namespace

JobFailed::JobFailed(int rank, int size, FailureKind kind, const std::string& message)
    : std::runtime_error(describe(rank, size, message)),
      rank_(rank),
      kind_(kind),
      message_(message) {}

Session::Session([[maybe_unused]] int& argc, [[maybe_unused]] char**& argv) {
#if SIGHTLINE_HAVE_MPI
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (initialised != 0 || !launched_as_job()) return;
  int provided = MPI_THREAD_SINGLE;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  g_world.mpi = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &g_world.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_world.size);
  Communicator& world = const_cast<Communicator&>(Communicator::world());
  world.rank_ = g_world.rank;
  world.size_ = g_world.size;
#endif
}

Session::~Session() {
#if SIGHTLINE_HAVE_MPI
  if (g_world.mpi) MPI_Finalize();
#endif
}

const Communicator& Communicator::world() {
  static Communicator world(g_world.rank, g_world.size);
  return world;
}

const Communicator& Communicator::self() {
  static const Communicator self(0, 1);
  return self;
}

void Communicator::check(std::string_view failure, FailureKind kind) const {
  if (size_ == 1) {
    if (!failure.empty()) throw JobFailed(0, 1, kind, std::string(failure));
    return;
  }
#if SIGHTLINE_HAVE_MPI
  wait_for_every_rank();
  const int mine = failure.empty() ? size_ : rank_;
  int lowest = size_;
  MPI_Allreduce(&mine, &lowest, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  if (lowest == size_) return;
  std::string report;
  if (rank_ == lowest) report = static_cast<char>(kind) + std::string(failure);
  report = broadcast_from(lowest, std::move(report));
  if (report.empty()) report.push_back(static_cast<char>(FailureKind::internal));
  throw JobFailed(lowest, size_, static_cast<FailureKind>(report.front()), report.substr(1));
#endif
}

void Communicator::fail_with_current_exception() const {
  try {
    throw;
  } catch (const JobFailed&) {
    throw;  // agreed already: every rank is unwinding
  } catch (const Cancelled&) {
    check("interrupted", FailureKind::interrupted);
  } catch (const InputError& e) {
    check(e.what(), FailureKind::input);
  } catch (const std::filesystem::filesystem_error& e) {
    check(e.path1().string() + ": " + e.code().message(), FailureKind::input);
  } catch (const std::exception& e) {
    check(e.what()[0] == '\0' ? "an exception without a message" : e.what(), FailureKind::internal);
  } catch (...) {
    check("an unknown exception", FailureKind::internal);
  }
  throw JobFailed(rank_, size_, FailureKind::internal, "failed");  // not reached
}

std::vector<std::string> Communicator::gather(std::string_view bytes) const {
  check();
  if (size_ == 1) return {std::string(bytes)};
  std::vector<std::string> out;
#if SIGHTLINE_HAVE_MPI
  if (rank_ != 0) {
    send_bytes(bytes, 0);
    return out;
  }
  out.emplace_back(bytes);
  for (int r = 1; r < size_; ++r) out.push_back(receive_bytes(r));
#endif
  return out;
}

std::vector<std::string> Communicator::all_gather(std::string_view bytes) const {
  check();
  if (size_ == 1) return {std::string(bytes)};
  std::vector<std::string> out(static_cast<std::size_t>(size_));
#if SIGHTLINE_HAVE_MPI
  // Each rank's bytes broadcast from it in turn: every rank receives each other rank's bytes
  // once. (A gather to rank 0 and a broadcast of everything back sends rank 0's bytes around
  // and copies all of them twice: 1.2 s instead of about 0.4 s for experiment 2's 74 MB.)
  for (int r = 0; r < size_; ++r)
    out[static_cast<std::size_t>(r)] =
        broadcast_from(r, r == rank_ ? std::string(bytes) : std::string());
#endif
  return out;
}

std::string Communicator::broadcast(std::string_view bytes) const {
  check();
  if (size_ == 1) return std::string(bytes);
#if SIGHTLINE_HAVE_MPI
  return broadcast_from(0, rank_ == 0 ? std::string(bytes) : std::string());
#else
  return std::string(bytes);
#endif
}

Block block_of(std::size_t count, int rank, int size) {
  if (size < 1 || rank < 0 || rank >= size) throw std::invalid_argument("block_of: rank");
  const auto n = static_cast<std::size_t>(size), r = static_cast<std::size_t>(rank);
  const std::size_t base = count / n, extra = count % n;
  const std::size_t begin = r * base + std::min(r, extra);
  return {begin, begin + base + (r < extra ? 1 : 0)};
}

}  // namespace sightline::distributed
