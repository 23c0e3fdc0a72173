// The checksummed files of planning's formats.

#include "binary_io.hpp"

#include <fstream>
#include <iterator>

#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/limits.hpp"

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
