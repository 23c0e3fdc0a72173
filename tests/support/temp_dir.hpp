#pragma once
// A fresh temporary folder per test, removed afterwards; and a file read back whole.

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

namespace sightline::test {

/// The whole content of `file` (binary; empty if it cannot be read).
inline std::string slurp(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() / ("sightline-test-" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  [[nodiscard]] std::filesystem::path file(const std::string& name) const { return path_ / name; }
  std::filesystem::path write(const std::string& name, const std::string& content) const {
    std::ofstream(file(name), std::ios::binary) << content;
    return file(name);
  }
  /// Regular files in the folder (to check that no partial output was left behind).
  [[nodiscard]] std::size_t file_count() const {
    std::size_t n = 0;
    for (const auto& e : std::filesystem::directory_iterator(path_))
      n += e.is_regular_file() ? 1 : 0;
    return n;
  }

 private:
  std::filesystem::path path_;
};

}  // namespace sightline::test
