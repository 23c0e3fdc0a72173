#pragma once
/// @file
/// Bytes between the ranks of one job (the same binary on every rank, so values go as their
/// object representation: doubles bit for bit, which keeps distributed results identical to a
/// single process's).

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

namespace sightline::distributed {

class MessageWriter {
 public:
  template <typename T>
  requires std::is_trivially_copyable_v<T>
  void put(const T& v) { bytes_.append(reinterpret_cast<const char*>(&v), sizeof v); }
  void put_text(std::string_view s) {
    put(static_cast<std::uint64_t>(s.size()));
    bytes_.append(s);
  }
  [[nodiscard]] const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

/// Reads what a MessageWriter wrote, in the same order; throws std::runtime_error past the end
/// (a defect: ranks run the same code).
class MessageReader {
 public:
  explicit MessageReader(std::string_view bytes) : bytes_(bytes) {}
  template <typename T>
  requires std::is_trivially_copyable_v<T> T get() {
    T v;
    std::memcpy(&v, take(sizeof v).data(), sizeof v);
    return v;
  }
  std::string get_text() { return std::string(take(get<std::uint64_t>())); }
  [[nodiscard]] bool done() const { return at_ == bytes_.size(); }

 private:
  std::string_view take(std::size_t n) {
    if (bytes_.size() - at_ < n) throw std::runtime_error("distributed message: truncated");
    const std::string_view piece = bytes_.substr(at_, n);
    at_ += n;
    return piece;
  }
  std::string_view bytes_;
  std::size_t at_ = 0;
};

}  // namespace sightline::distributed
