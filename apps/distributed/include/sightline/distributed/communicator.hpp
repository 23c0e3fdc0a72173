#pragma once
/// @file
/// The processes of a distributed job (MPI, started by `mpirun -np N` or Slurm's `srun`), as
/// the few collectives sightline needs. No MPI type appears here: without MPI (not built with
/// SIGHTLINE_MPI, or not started by a launcher) the job is one process and every collective is
/// the identity.
///
/// Failures never hang the job: every collective first agrees on whether a rank has failed
/// (Communicator::check). A rank whose work throws calls check with its message at the point
/// where the others call their next collective (main() does this for any exception that reaches
/// it), and then every rank throws the same JobFailed, unwinds (removing staged outputs) and
/// exits with the same code. A rank that dies (killed, crashed) is the launcher's to end: Open
/// MPI's mpirun and Slurm's srun end the whole job.

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace sightline::distributed {

/// What a rank's failure was, for the exit code every rank returns.
enum class FailureKind : unsigned char {
  input,        ///< bad input (InputError, FileError): exit 1
  usage,        ///< bad command line: exit 2
  interrupted,  ///< Ctrl-C or SIGTERM (Cancelled): exit 130
  internal,     ///< any other exception: exit 3
};

/// Thrown on every rank by a collective when a rank has failed.
class JobFailed : public std::runtime_error {
 public:
  JobFailed(int rank, int size, FailureKind kind, const std::string& message);
  [[nodiscard]] int rank() const { return rank_; }  ///< the lowest rank that failed
  [[nodiscard]] FailureKind kind() const { return kind_; }
  [[nodiscard]] const std::string& message() const { return message_; }  ///< that rank's

 private:
  int rank_;
  FailureKind kind_;
  std::string message_;
};

/// MPI for the life of the process: construct it once, first thing in main(), and keep it
/// until main returns. It initialises MPI (MPI_THREAD_FUNNELED: only the main thread calls MPI;
/// TBB's workers never do) when the process was started by an MPI launcher (Open MPI's mpirun,
/// or a PMI/PMIx launcher such as srun --mpi=pmix) or SIGHTLINE_MPI_INIT=1 is set (a singleton
/// job of one process); otherwise, and when built without MPI, the job is this process alone.
class Session {
 public:
  Session(int& argc, char**& argv);
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
  ~Session();  ///< MPI_Finalize
};

/// The ranks of the job (MPI_COMM_WORLD). Collectives are called by every rank in the same
/// order, from the thread that made the Session.
class Communicator {
 public:
  /// The job's communicator: every rank of the job under a Session that initialised MPI, else
  /// this process alone (rank 0 of 1).
  [[nodiscard]] static const Communicator& world();
  /// This process alone (rank 0 of 1), whatever the job.
  [[nodiscard]] static const Communicator& self();

  [[nodiscard]] int rank() const { return rank_; }
  [[nodiscard]] int size() const { return size_; }
  [[nodiscard]] bool is_root() const { return rank_ == 0; }

  /// Agrees on whether any rank failed: `failure` is this rank's message (empty: none). When a
  /// rank failed, throws JobFailed with the lowest failed rank's message on every rank. Waits
  /// for the other ranks idle (polling every 0.2 ms), not spinning, so that waiting ranks leave
  /// their cores to a rank still working on the same node.
  void check(std::string_view failure = {}, FailureKind kind = FailureKind::internal) const;
  /// check(), from the exception being handled (call inside a catch block): the message and
  /// kind of std::current_exception(). Always throws JobFailed.
  [[noreturn]] void fail_with_current_exception() const;

  /// Every rank's bytes, in rank order, at rank 0; an empty vector on the other ranks.
  [[nodiscard]] std::vector<std::string> gather(std::string_view bytes) const;
  /// Every rank's bytes, in rank order, on every rank.
  [[nodiscard]] std::vector<std::string> all_gather(std::string_view bytes) const;
  /// Rank 0's bytes on every rank (the argument is ignored on the others).
  [[nodiscard]] std::string broadcast(std::string_view bytes) const;

 private:
  Communicator(int rank, int size) : rank_(rank), size_(size) {}
  friend class Session;

  int rank_ = 0;
  int size_ = 1;
};

/// The half-open range [begin, end) of `count` items that `rank` of `size` takes: contiguous
/// blocks in order, the first count % size of them one item longer.
struct Block {
  std::size_t begin = 0, end = 0;
};
[[nodiscard]] Block block_of(std::size_t count, int rank, int size);

}  // namespace sightline::distributed
