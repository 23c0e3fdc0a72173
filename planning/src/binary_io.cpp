// The checksummed files of planning's formats.

#include "binary_io.hpp"

#include <fstream>
#include <iterator>

#include "sightline/geometry/atomic_file.hpp"

namespace sightline::planning::detail {

void write_checksummed(const std::filesystem::path& path, const std::string& body) {
  Hasher h;
  h.bytes(body.data(), body.size());
  const std::uint64_t checksum = h.value();
  write_file_atomically(path, [&](std::ostream& os) {
    os.write(body.data(), static_cast<std::streamsize>(body.size()));
    os.write(reinterpret_cast<const char*>(&checksum), sizeof checksum);
  });
}

std::string read_checksummed(const std::filesystem::path& path, const char (&magic)[8], std::uint32_t version,
                             const std::string& what) {
  const std::string source = path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw FileError(source + ": no such file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(source + ": cannot open for reading");
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  constexpr std::size_t kHeader = sizeof magic + sizeof(std::uint32_t);
  if (data.size() < kHeader + sizeof(std::uint64_t) || data.compare(0, sizeof magic, magic, sizeof magic) != 0) {
    throw InputError(source + ": not a sightline " + what);
  }
  std::uint32_t found = 0;
  std::memcpy(&found, data.data() + sizeof magic, sizeof found);
  if (found > version) {
    throw InputError(source + ": " + what + " format version " + std::to_string(found) +
                     " is newer than this sightline reads (" + std::to_string(version) + ")");
  }
  if (found != version) throw InputError(source + ": unsupported " + what + " format version " + std::to_string(found));
  const std::size_t body = data.size() - sizeof(std::uint64_t);
  std::uint64_t stored = 0;
  std::memcpy(&stored, data.data() + body, sizeof stored);
  Hasher h;
  h.bytes(data.data(), body);
  if (h.value() != stored) throw InputError(source + ": truncated or corrupted " + what + " (checksum mismatch)");
  data.resize(body);
  return data;
}

}  // namespace sightline::planning::detail
