#pragma once
// For loaders that take a path: the input is written to a per-process scratch file, or into a
// per-process scratch folder for loaders that take a folder; both are removed when the process
// exits normally.
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <vector>

inline void fuzz_remove_at_exit(const std::filesystem::path& path) {
  static struct Scratch {
    std::vector<std::filesystem::path> paths;
    ~Scratch() {
      std::error_code ignored;
      for (const auto& p : paths) std::filesystem::remove_all(p, ignored);
    }
  } scratch;
  if (std::find(scratch.paths.begin(), scratch.paths.end(), path) == scratch.paths.end()) {
    scratch.paths.push_back(path);
  }
}

inline void fuzz_write(const std::filesystem::path& path, const std::uint8_t* data,
                       std::size_t size) {
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

inline std::filesystem::path fuzz_file(const std::uint8_t* data, std::size_t size,
                                       const char* extension) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("sightline-fuzz-" + std::to_string(::getpid()) + extension);
  fuzz_remove_at_exit(path);
  fuzz_write(path, data, size);
  return path;
}

/// The per-process scratch folder `sightline-fuzz-<pid>-<name>` (created when missing).
inline std::filesystem::path fuzz_folder(const char* name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("sightline-fuzz-" + std::to_string(::getpid()) + "-" + name);
  fuzz_remove_at_exit(dir);
  std::filesystem::create_directories(dir);
  return dir;
}
