// The checksummed files of planning's formats.

#include "binary_io.hpp"

#include <fstream>
#include <istream>
#include <iterator>
#include <ostream>

#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/limits.hpp"

namespace sightline::planning::detail {

CheckedWriter::CheckedWriter(std::ostream& out, const char (&magic)[8], std::uint32_t version,
                             std::uint64_t fingerprint)
    : out_(out) {
  bytes(magic, sizeof magic);
  pod(version);
  pod(fingerprint);
}

void CheckedWriter::bytes(const void* data, std::size_t n) {
  hash_.bytes(data, n);
  out_.write(static_cast<const char*>(data), static_cast<std::streamsize>(n));
}

void CheckedWriter::finish() {
  const std::uint64_t checksum = hash_.value();
  out_.write(reinterpret_cast<const char*>(&checksum), sizeof checksum);
  if (!out_) throw FileError("write error");
}

CheckedReader::CheckedReader(std::istream& in, std::string source, std::string what,
                             const char (&magic)[8], std::uint32_t version,
                             std::optional<std::uint64_t> expected)
    : in_(in), source_(std::move(source)), what_(std::move(what)) {
  char found[8];
  bytes(found, sizeof found);
  if (std::memcmp(found, magic, sizeof found) != 0)
    throw fail("file has the wrong magic (not a sightline " + what_ + ")");
  const auto v = pod<std::uint32_t>();
  if (v != version) {
    throw fail("has format version " + std::to_string(v) + ", this build reads " +
               std::to_string(version));
  }
  get(fingerprint_);
  if (expected && fingerprint_ != *expected)
    throw fail("is stale: its fingerprint does not match what it would be made from now");
}

InputError CheckedReader::fail(const std::string& why) const {
  return InputError(source_ + ": " + what_ + " " + why);
}

void CheckedReader::bytes(void* data, std::size_t n) {
  if (!in_.read(static_cast<char*>(data), static_cast<std::streamsize>(n)))
    throw fail("is truncated");
  hash_.bytes(data, n);
}

std::uint64_t CheckedReader::body_left() {
  const auto here = in_.tellg();
  in_.seekg(0, std::ios::end);
  const auto end = in_.tellg();
  in_.seekg(here);
  if (here < 0 || end < here || static_cast<std::uint64_t>(end - here) < sizeof(std::uint64_t))
    throw fail("is truncated");
  return static_cast<std::uint64_t>(end - here) - sizeof(std::uint64_t);
}

void CheckedReader::finish() {
  const std::uint64_t computed = hash_.value();
  std::uint64_t checksum = 0;
  if (!in_.read(reinterpret_cast<char*>(&checksum), sizeof checksum)) throw fail("is truncated");
  if (checksum != computed) throw fail("checksum does not match (the file is damaged)");
  if (in_.peek() != std::char_traits<char>::eof()) throw fail("has bytes after its checksum");
}

void write_checksummed(const std::filesystem::path& path, const std::string& body) {
  Hasher h;
  h.bytes(body.data(), body.size());
  const std::uint64_t checksum = h.value();
  write_file_atomically(path, [&](std::ostream& os) {
    os.write(body.data(), static_cast<std::streamsize>(body.size()));
    os.write(reinterpret_cast<const char*>(&checksum), sizeof checksum);
  });
}

std::string read_checksummed(const std::filesystem::path& path, const char (&magic)[8],
                             std::uint32_t oldest, std::uint32_t newest, const std::string& what) {
  const std::string source = path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw FileError(source + ": no such file");
  geometry::check_file_size(path, geometry::kMaxDataFileBytes, what + " file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(source + ": cannot open for reading");
  // The header first: a file of another kind is refused before it is read whole.
  constexpr std::size_t kHeader = sizeof magic + sizeof(std::uint32_t);
  std::string data(kHeader, '\0');
  in.read(data.data(), static_cast<std::streamsize>(kHeader));
  if (static_cast<std::size_t>(in.gcount()) != kHeader ||
      data.compare(0, sizeof magic, magic, sizeof magic) != 0) {
    throw InputError(source + ": not a sightline " + what);
  }
  std::uint32_t found = 0;
  std::memcpy(&found, data.data() + sizeof magic, sizeof found);
  if (found > newest) {
    throw InputError(source + ": " + what + " format version " + std::to_string(found) +
                     " is newer than this sightline reads (" + std::to_string(newest) + ")");
  }
  if (found < oldest) {
    throw InputError(source + ": unsupported " + what + " format version " + std::to_string(found) +
                     " (this sightline reads " + std::to_string(oldest) + " to " +
                     std::to_string(newest) + ")");
  }
  data.append(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (in.bad()) throw FileError(source + ": read error");
  if (data.size() < kHeader + sizeof(std::uint64_t))
    throw InputError(source + ": truncated " + what);
  const std::size_t body = data.size() - sizeof(std::uint64_t);
  std::uint64_t stored = 0;
  std::memcpy(&stored, data.data() + body, sizeof stored);
  Hasher h;
  h.bytes(data.data(), body);
  if (h.value() != stored)
    throw InputError(source + ": truncated or corrupted " + what + " (checksum mismatch)");
  data.resize(body);
  return data;
}

}  // namespace sightline::planning::detail
