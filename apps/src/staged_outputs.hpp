#pragma once
// Internal: output files of one command, written together. Each is written to a temporary
// file beside its destination and renamed into place by commit(), so a command that fails
// before commit() leaves none of them (and the files they would replace unchanged).

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <utility>
#include <vector>

namespace sightline::apps::internal {

class StagedOutputs {
 public:
  StagedOutputs() = default;
  StagedOutputs(const StagedOutputs&) = delete;
  StagedOutputs& operator=(const StagedOutputs&) = delete;
  /// Removes the temporary files that were not committed.
  ~StagedOutputs();

  /// Calls `writer` with the temporary path that stands for `destination` until commit() (for
  /// writers that take a file name). Errors name `destination`.
  void write_to(const std::filesystem::path& destination,
                const std::function<void(const std::filesystem::path&)>& writer);
  /// Writes `write`'s output to the temporary file of `destination`.
  void write(const std::filesystem::path& destination,
             const std::function<void(std::ostream&)>& write);
  /// Renames every staged file into place, in the order staged. Throws FileError.
  void commit();

 private:
  std::vector<std::pair<std::filesystem::path, std::filesystem::path>>
      files_;  // temporary, destination
};

}  // namespace sightline::apps::internal
