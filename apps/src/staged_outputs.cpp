#include "staged_outputs.hpp"

#include <unistd.h>

#include <atomic>
#include <string>
#include <system_error>

#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"

namespace sightline::apps::internal {

StagedOutputs::~StagedOutputs() {
  for (const auto& [temporary, destination] : files_) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
  }
}

void StagedOutputs::write_to(const std::filesystem::path& destination,
                             const std::function<void(const std::filesystem::path&)>& writer) {
  static std::atomic<unsigned> counter{0};
  const std::filesystem::path parent =
      destination.parent_path().empty() ? "." : destination.parent_path();
  const std::filesystem::path temporary =
      parent / ("." + destination.filename().string() + ".staged." + std::to_string(::getpid()) +
                "." + std::to_string(counter++));
  files_.emplace_back(temporary, destination);
  try {
    writer(temporary);
  } catch (const FileError& e) {
    // Name the destination, not the temporary file.
    std::string message = e.what();
    if (const auto at = message.find(temporary.string()); at != std::string::npos) {
      message.replace(at, temporary.string().size(), destination.string());
    }
    throw FileError(message);
  }
}

void StagedOutputs::write(const std::filesystem::path& destination,
                          const std::function<void(std::ostream&)>& write) {
  write_to(destination, [&](const std::filesystem::path& temporary) {
    write_file_atomically(temporary, write);
  });
}

void StagedOutputs::commit() {
  for (auto it = files_.begin(); it != files_.end(); it = files_.erase(it)) {
    std::error_code ec;
    std::filesystem::rename(it->first, it->second, ec);
    if (ec)
      throw FileError(it->second.string() +
                      ": cannot move the new file into place: " + ec.message());
  }
}

}  // namespace sightline::apps::internal
