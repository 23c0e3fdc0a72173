#pragma once
// Internal: the binary helpers of planning's file formats (roadmaps, edge weights, distance
// fields, sphere models).

#include <Eigen/Geometry>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>

#include "sightline/geometry/error.hpp"

namespace sightline::planning::detail {

// FNV-1a, 64 bit: a fingerprint and checksum, not a cryptographic hash.
class Hasher {
 public:
  void bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
      value_ ^= p[i];
      value_ *= 1099511628211ULL;
    }
  }
  template <typename T>
  void pod(const T& v) {
    bytes(&v, sizeof v);
  }
  void text(std::string_view s) {
    pod(s.size());
    bytes(s.data(), s.size());
  }
  void isometry(const Eigen::Isometry3d& X) { bytes(X.matrix().data(), sizeof(double) * 16); }
  [[nodiscard]] std::uint64_t value() const { return value_; }

 private:
  std::uint64_t value_ = 14695981039346656037ULL;
};

// Little-endian binary helpers for the file format.
class Writer {
 public:
  template <typename T>
  void pod(const T& v) {
    const auto* p = reinterpret_cast<const char*>(&v);
    buffer_.append(p, sizeof v);
  }
  void text(const std::string& s) {
    pod(static_cast<std::uint32_t>(s.size()));
    buffer_.append(s);
  }
  [[nodiscard]] const std::string& buffer() const { return buffer_; }

 private:
  std::string buffer_;
};

class Reader {
 public:
  Reader(const std::string& data, std::size_t end, std::string source, std::string what)
      : data_(data), end_(end), source_(std::move(source)), what_(std::move(what)) {}
  template <typename T>
  T pod() {
    if (offset_ + sizeof(T) > end_) throw InputError(source_ + ": truncated " + what_);
    T v;
    std::memcpy(&v, data_.data() + offset_, sizeof v);
    offset_ += sizeof v;
    return v;
  }
  std::string text() {
    const auto n = pod<std::uint32_t>();
    if (offset_ + n > end_) throw InputError(source_ + ": truncated " + what_);
    std::string s = data_.substr(offset_, n);
    offset_ += n;
    return s;
  }
  [[nodiscard]] std::size_t remaining() const { return end_ - offset_; }

 private:
  const std::string& data_;
  std::size_t end_;
  std::size_t offset_ = 0;
  std::string source_;
  std::string what_;
};

// The checked stream format of the distance field and the sphere model:
//   magic (8 bytes), format version (u32), fingerprint (u64), body, checksum (u64: FNV-1a of
//   every byte before it).
// The fingerprint is a digest of what the content was made from; a reader given the expected
// one refuses a stale file from its header, before the body is read.
class CheckedWriter {
 public:
  CheckedWriter(std::ostream& out, const char (&magic)[8], std::uint32_t version,
                std::uint64_t fingerprint);
  template <typename T>
  void pod(const T& v) {
    bytes(&v, sizeof v);
  }
  void bytes(const void* data, std::size_t n);
  // Writes the checksum. Throws FileError when the stream failed.
  void finish();

 private:
  std::ostream& out_;
  Hasher hash_;
};

class CheckedReader {
 public:
  // Reads and judges the header. Throws InputError "SOURCE: WHAT ..." when the magic or the
  // version is wrong or the file is truncated, and when `expected` is given and the file's
  // fingerprint is another ("is stale").
  CheckedReader(std::istream& in, std::string source, std::string what, const char (&magic)[8],
                std::uint32_t version, std::optional<std::uint64_t> expected);
  template <typename T>
  T pod() {
    T v;
    bytes(&v, sizeof v);
    return v;
  }
  template <typename T>
  void get(T& v) {
    v = pod<T>();
  }
  void bytes(void* data, std::size_t n);
  // Bytes left in the stream before the checksum (so that a size is checked against the file
  // before anything is allocated for it).
  [[nodiscard]] std::uint64_t body_left();
  // Reads the checksum and compares it; throws when it does not match or bytes are left over.
  void finish();
  [[nodiscard]] InputError fail(const std::string& why) const;
  [[nodiscard]] std::uint64_t fingerprint() const { return fingerprint_; }

 private:
  std::istream& in_;
  std::string source_, what_;
  Hasher hash_;
  std::uint64_t fingerprint_ = 0;
};

/// Writes `body` followed by its FNV-1a checksum, atomically.
void write_checksummed(const std::filesystem::path& path, const std::string& body);

/// Reads a file written by write_checksummed that starts with `magic` and a version number in
/// [oldest, newest]. The header is judged before the file is read whole. Returns its bytes
/// without the checksum. Throws FileError (missing, unreadable) or InputError naming the file:
/// not this kind of file, another version, checksum mismatch. `what` names the kind ("roadmap
/// file").
[[nodiscard]] std::string read_checksummed(const std::filesystem::path& path,
                                           const char (&magic)[8], std::uint32_t oldest,
                                           std::uint32_t newest, const std::string& what);
[[nodiscard]] inline std::string read_checksummed(const std::filesystem::path& path,
                                                  const char (&magic)[8], std::uint32_t version,
                                                  const std::string& what) {
  return read_checksummed(path, magic, version, version, what);
}

}  // namespace sightline::planning::detail
