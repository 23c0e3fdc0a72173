// PCD reading and writing with PCL. This and scene_build.cpp are the only sources that include
// PCL headers (they compile slowly and their types must not leave perception).
#include <pcl/PCLPointCloud2.h>
#include <pcl/common/io.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "pcl_console_internal.hpp"
#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/limits.hpp"
#include "sightline/perception/scan.hpp"

namespace sightline::perception {

std::size_t Scan::finite_points() const {
  std::size_t n = 0;
  for (const auto& p : points_W) n += p.allFinite() ? 1 : 0;
  return n;
}

namespace {

// What we check in the file ourselves before PCL reads it. PCL 1.13 trusts the header: a SIZE
// line before FIELDS, a zero COUNT, a POINTS larger than the data, or a lying binary_compressed
// size make it read freed memory, overflow buffers or allocate gigabytes. So the whole header
// (PCD 0.7) and the size of the data are validated here, and PCL only sees files that pass.
// PCL also fills in an identity VIEWPOINT when the line is missing, so "no viewpoint" is only
// visible in the text.
struct HeaderFacts {
  bool has_viewpoint = false;
  bool has_x = false, has_y = false, has_z = false;
  long long points = -1;
  long long width = -1, height = -1;
};

std::string where(const std::filesystem::path& path) { return path.string() + ": "; }

constexpr std::size_t kMaxHeaderLines = 256;
constexpr std::size_t kMaxFields = 256;
constexpr std::uint64_t kMaxCount = 1u << 16;        // elements of one field
constexpr std::uint64_t kMaxPoints = 100'000'000;    // far above any scan we handle
constexpr std::uint64_t kMaxDataBytes = 1ull << 32;  // POINTS * point_step
// lzf (PCL's binary_compressed) turns at most 3 input bytes into 264 output bytes.
constexpr std::uint64_t kMaxLzfExpansion = 88;

// The header keys of PCD 0.7 in the order the format (and PCL's writer) puts them.
constexpr std::array<std::string_view, 10> kKeys{
    "VERSION", "FIELDS", "SIZE", "TYPE", "COUNT", "WIDTH", "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
enum Key : std::size_t {
  kVersion,
  kFields,
  kSize,
  kType,
  kCount,
  kWidth,
  kHeight,
  kViewpoint,
  kPoints,
  kData
};

// PCL splits header and ASCII data lines on exactly these characters.
std::vector<std::string_view> split_tokens(std::string_view line) {
  std::vector<std::string_view> tokens;
  std::size_t i = 0;
  while (i < line.size()) {
    const std::size_t start = line.find_first_not_of(" \t\r", i);
    if (start == std::string_view::npos) break;
    std::size_t end = line.find_first_of(" \t\r", start);
    if (end == std::string_view::npos) end = line.size();
    tokens.push_back(line.substr(start, end - start));
    i = end;
  }
  return tokens;
}

std::optional<std::uint64_t> parse_unsigned(std::string_view token) {
  std::uint64_t v = 0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
  if (ec != std::errc() || end != token.data() + token.size()) return std::nullopt;
  return v;
}

std::optional<double> parse_number(std::string_view token) {
  double v = 0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
  if (ec != std::errc() || end != token.data() + token.size()) return std::nullopt;
  return v;
}

std::string read_file(const std::filesystem::path& path) {
  geometry::check_file_size(path, geometry::kMaxDataFileBytes, "PCD file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(where(path) + "cannot open for reading");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (in.bad()) throw FileError(where(path) + "cannot read");
  return std::move(bytes).str();
}

class HeaderChecker {
 public:
  explicit HeaderChecker(const std::filesystem::path& path) : path_(path) {}

  HeaderFacts check(std::string_view file) {
    std::size_t pos = 0;
    bool any_line = false;
    std::size_t last_key = 0;
    bool seen_key = false;
    while (pos < file.size()) {
      ++line_;
      if (line_ > kMaxHeaderLines)
        fail("more than " + std::to_string(kMaxHeaderLines) + " header lines without a DATA line");
      std::size_t eol = file.find('\n', pos);
      const bool last = eol == std::string_view::npos;
      if (last) eol = file.size();
      const std::string_view line = file.substr(pos, eol - pos);
      pos = last ? file.size() : eol + 1;
      any_line = true;
      const auto tokens = split_tokens(line);
      // PCL skips empty lines but ends its header at a line of only spaces, tabs or '\r'.
      if (tokens.empty() && !line.empty()) fail_line("a blank line of whitespace in the header");
      if (tokens.empty() || tokens[0][0] == '#') continue;
      std::size_t key = kKeys.size();
      for (std::size_t k = 0; k < kKeys.size(); ++k) {
        if (kKeys[k] == tokens[0]) key = k;
      }
      if (key == kKeys.size()) {
        fail_line("unknown header entry '" + std::string(tokens[0].substr(0, 40)) +
                  "' (not a PCD file, or a garbled header)");
      }
      for (const char c : line) {
        const auto u = static_cast<unsigned char>(c);
        if ((u < 0x20 || u > 0x7e) && c != '\t' && c != '\r') {
          fail_line("control or non-ASCII byte in a header line");
        }
      }
      if (seen_key && key <= last_key) {
        fail_line(std::string(kKeys[key]) + (key == last_key
                                                 ? " appears twice"
                                                 : " comes after " + std::string(kKeys[last_key]) +
                                                       " (PCD 0.7 fixes the order of the header)"));
      }
      seen_key = true;
      last_key = key;
      const std::vector<std::string_view> values(tokens.begin() + 1, tokens.end());
      parse_entry(static_cast<Key>(key), values);
      if (key == kData) return finish(file, pos, last);
    }
    if (!any_line) throw InputError(where(path_) + "empty file (not a PCD file)");
    throw InputError(where(path_) +
                     "no DATA line in the header (not a PCD file, or a garbled header)");
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw InputError(where(path_) + what); }
  [[noreturn]] void fail_line(const std::string& what) const {
    fail("line " + std::to_string(line_) + ": " + what);
  }

  // Bad point data (checked here, before PCL reads it) and a bad pose.
  [[noreturn]] void fail_data(const std::string& what) const {
    fail("malformed point data: " + what);
  }
  [[noreturn]] void fail_viewpoint(const std::string& what) const {
    fail("VIEWPOINT is not a valid pose (line " + std::to_string(line_) + ": " + what + ")");
  }

  void need_list(Key key, const std::vector<std::string_view>& values) const {
    if (values.empty()) fail_line(std::string(kKeys[key]) + " has no values");
    if (key != kFields && values.size() != fields_.size()) {
      fail_line(std::string(kKeys[key]) + " has " + std::to_string(values.size()) + " values for " +
                std::to_string(fields_.size()) + " FIELDS");
    }
  }

  std::uint64_t need_integer(Key key, const std::vector<std::string_view>& values) const {
    const auto v = values.size() == 1 ? parse_unsigned(values[0]) : std::nullopt;
    if (!v) fail_line(std::string(kKeys[key]) + " needs a non-negative integer");
    if (*v > kMaxPoints) {
      fail_line(std::string(kKeys[key]) + " " + std::to_string(*v) + " is above the limit of " +
                std::to_string(kMaxPoints));
    }
    return *v;
  }

  void parse_entry(Key key, const std::vector<std::string_view>& values) {
    switch (key) {
      case kVersion:
        if (values.size() != 1) fail_line("VERSION needs one value");
        break;
      case kFields:
        need_list(key, values);
        if (values.size() > kMaxFields) {
          fail_line("more than " + std::to_string(kMaxFields) + " FIELDS");
        }
        for (const auto f : values) {
          fields_.push_back(f);
          facts_.has_x = facts_.has_x || f == "x";
          facts_.has_y = facts_.has_y || f == "y";
          facts_.has_z = facts_.has_z || f == "z";
        }
        break;
      case kSize:
        need_list(key, values);
        for (const auto s : values) {
          const auto v = parse_unsigned(s);
          if (!v || (*v != 1 && *v != 2 && *v != 4 && *v != 8)) {
            fail_line("SIZE '" + std::string(s.substr(0, 20)) + "' is not 1, 2, 4 or 8");
          }
          sizes_.push_back(*v);
        }
        break;
      case kType:
        if (sizes_.empty()) fail_line("TYPE before SIZE");
        need_list(key, values);
        for (std::size_t i = 0; i < values.size(); ++i) {
          const auto t = values[i];
          if (t != "I" && t != "U" && t != "F") {
            fail_line("TYPE '" + std::string(t.substr(0, 20)) + "' is not I, U or F");
          }
          if (t == "F" && sizes_[i] != 4 && sizes_[i] != 8) {
            fail_line("field '" + std::string(fields_[i].substr(0, 40)) +
                      "' of TYPE F needs SIZE 4 or 8");
          }
        }
        has_type_ = true;
        break;
      case kCount:
        need_list(key, values);
        counts_.clear();
        for (const auto c : values) {
          const auto v = parse_unsigned(c);
          if (!v || *v < 1 || *v > kMaxCount) {
            fail_line("COUNT '" + std::string(c.substr(0, 20)) + "' is not an integer in [1, " +
                      std::to_string(kMaxCount) + "]");
          }
          counts_.push_back(*v);
        }
        break;
      case kWidth:
        facts_.width = static_cast<long long>(need_integer(key, values));
        break;
      case kHeight:
        facts_.height = static_cast<long long>(need_integer(key, values));
        break;
      case kViewpoint: {
        if (values.size() != 7) fail_viewpoint("needs 7 numbers x y z qw qx qy qz");
        std::array<float, 7> v{};
        for (std::size_t i = 0; i < 7; ++i) {
          const auto d = parse_number(values[i]);
          if (!d || !std::isfinite(*d) || !std::isfinite(static_cast<float>(*d))) {
            fail_viewpoint("value '" + std::string(values[i].substr(0, 20)) +
                           "' is not a finite number");
          }
          v[i] = static_cast<float>(*d);
        }
        if (std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]) < 1e-6f) {
          fail_viewpoint("zero quaternion");
        }
        facts_.has_viewpoint = true;
        break;
      }
      case kPoints:
        facts_.points = static_cast<long long>(need_integer(key, values));
        break;
      case kData:
        if (values.size() != 1 ||
            (values[0] != "ascii" && values[0] != "binary" && values[0] != "binary_compressed")) {
          fail_data("line " + std::to_string(line_) +
                    ": DATA must be ascii, binary or binary_compressed");
        }
        data_ = values[0];
        break;
    }
  }

  HeaderFacts finish(std::string_view file, std::size_t data_start, bool no_newline) {
    if (fields_.empty()) fail("no FIELDS line");
    if (sizes_.empty()) fail("no SIZE line");
    if (!has_type_) fail("no TYPE line");
    if (counts_.empty()) counts_.assign(fields_.size(), 1);  // COUNT may be left out: all 1
    if (facts_.width < 0) fail("no WIDTH line");
    if (facts_.height < 0) fail("no HEIGHT line");
    if (facts_.points < 0) fail("no POINTS line");
    if (!facts_.has_x || !facts_.has_y || !facts_.has_z) {
      throw InputError(where(path_) + "the header has no x, y and z fields");
    }
    // Both are at most kMaxPoints, so the product fits in 64 bits.
    const auto w = static_cast<std::uint64_t>(facts_.width);
    const auto h = static_cast<std::uint64_t>(facts_.height);
    const auto n = static_cast<std::uint64_t>(facts_.points);
    if (w * h != n) {
      fail("WIDTH * HEIGHT (" + std::to_string(w) + " * " + std::to_string(h) +
           ") differs from POINTS " + std::to_string(n));
    }
    if (n == 0) throw InputError(where(path_) + "the scan has zero points");
    std::uint64_t point_step = 0;
    std::uint64_t elements = 0;
    for (std::size_t i = 0; i < fields_.size(); ++i) {
      point_step += sizes_[i] * counts_[i];
      elements += counts_[i];
    }
    const std::uint64_t data_bytes = n * point_step;  // <= 1e8 * 256 * 8 * 2^16 < 2^64
    if (data_bytes > kMaxDataBytes) {
      fail("POINTS * point size (" + std::to_string(data_bytes) + " bytes) is above the limit");
    }
    const std::uint64_t remaining = no_newline ? 0 : file.size() - data_start;
    if (data_ != "ascii") check_not_header_like(file.substr(no_newline ? file.size() : data_start));
    if (data_ == "binary") {
      if (remaining < data_bytes) {
        fail_data("binary data is " + std::to_string(remaining) + " bytes, POINTS needs " +
                  std::to_string(data_bytes) + " (truncated file)");
      }
    } else if (data_ == "binary_compressed") {
      check_compressed(file.substr(data_start), data_bytes);
    } else {
      check_ascii(file.substr(no_newline ? file.size() : data_start), n, elements);
    }
    return facts_;
  }

  // PCL's readHeader does not stop at DATA: it goes on reading lines while they are empty,
  // comments or start with a header key (by prefix, "COLUMNS" too), and parses those as header
  // entries. Binary data that looks like that would be parsed against a header we never saw.
  void check_not_header_like(std::string_view data) const {
    static constexpr std::array<std::string_view, 12> kPclPrefixes{
        "VERSION", "FIELDS", "COLUMNS",   "SIZE",   "TYPE", "COUNT",
        "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA", "#"};
    std::size_t pos = 0;
    for (std::size_t i = 0; i < kMaxHeaderLines && pos < data.size(); ++i) {
      std::size_t eol = data.find('\n', pos);
      if (eol == std::string_view::npos) eol = data.size();
      std::string_view line = data.substr(pos, eol - pos);
      pos = eol + 1;
      const std::size_t start = line.find_first_not_of(" \t\r\v\f");
      if (start == std::string_view::npos) continue;  // PCL skips (or stops at) blank lines
      line.remove_prefix(start);
      bool header_like = false;
      for (const auto key : kPclPrefixes) header_like = header_like || line.starts_with(key);
      if (!header_like) return;
      if (line[0] == '#') continue;
      fail_data("the " + std::string(data_) + " data after DATA starts like a header line");
    }
    if (pos < data.size()) {
      fail_data("the " + std::string(data_) + " data after DATA starts with too many blank lines");
    }
  }

  void check_compressed(std::string_view data, std::uint64_t data_bytes) const {
    if (data.size() < 8) fail_data("binary_compressed data has no size words (truncated file)");
    std::uint32_t compressed = 0, uncompressed = 0;
    std::memcpy(&compressed, data.data(), 4);
    std::memcpy(&uncompressed, data.data() + 4, 4);
    if (uncompressed != data_bytes) {
      fail_data("binary_compressed uncompressed size " + std::to_string(uncompressed) +
                " differs from POINTS * point size " + std::to_string(data_bytes));
    }
    if (compressed == 0 || compressed > data.size() - 8) {
      fail_data("binary_compressed compressed size " + std::to_string(compressed) +
                " does not fit the " + std::to_string(data.size() - 8) + " bytes of data");
    }
    if (uncompressed > std::uint64_t{compressed} * kMaxLzfExpansion + 64) {
      fail_data("binary_compressed sizes are impossible for lzf (" + std::to_string(compressed) +
                " -> " + std::to_string(uncompressed) + " bytes)");
    }
  }

  void check_ascii(std::string_view data, std::uint64_t points, std::uint64_t elements) {
    // Cheap bound first: every point needs its own line.
    const auto lines = static_cast<std::uint64_t>(std::count(data.begin(), data.end(), '\n')) + 1;
    if (points > lines) {
      fail_data("POINTS " + std::to_string(points) + " but only " + std::to_string(lines) +
                " data lines");
    }
    std::uint64_t rows = 0;
    std::size_t pos = 0;
    while (pos < data.size()) {
      ++line_;
      std::size_t eol = data.find('\n', pos);
      if (eol == std::string_view::npos) eol = data.size();
      const auto tokens = split_tokens(data.substr(pos, eol - pos));
      pos = eol + 1;
      if (tokens.empty()) continue;
      if (tokens.size() != elements) {
        fail_data("line " + std::to_string(line_) + ": " + "data row has " +
                  std::to_string(tokens.size()) + " values, the header needs " +
                  std::to_string(elements));
      }
      for (const auto t : tokens) {
        if (!parse_number(t)) {
          fail_data("line " + std::to_string(line_) + ": " + "data value '" +
                    std::string(t.substr(0, 20)) + "' is not a number");
        }
      }
      if (++rows > points)
        fail_data("line " + std::to_string(line_) + ": " + "more data rows than POINTS " +
                  std::to_string(points));
    }
    if (rows != points) {
      fail_data("ascii data has " + std::to_string(rows) + " rows, POINTS is " +
                std::to_string(points));
    }
  }

  const std::filesystem::path& path_;
  std::size_t line_ = 0;
  HeaderFacts facts_;
  std::vector<std::string_view> fields_;
  std::vector<std::uint64_t> sizes_;
  std::vector<std::uint64_t> counts_;
  bool has_type_ = false;
  std::string_view data_;
};

HeaderFacts check_header(const std::filesystem::path& path) {
  const std::string file = read_file(path);
  return HeaderChecker(path).check(file);
}

// Reads coordinate `offset` of field type `datatype` at `p`.
double read_coordinate(const std::uint8_t* p, std::uint8_t datatype) {
  if (datatype == pcl::PCLPointField::FLOAT64) {
    double v;
    std::memcpy(&v, p, sizeof v);
    return v;
  }
  float v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

const pcl::PCLPointField& coordinate_field(const pcl::PCLPointCloud2& cloud,
                                           const std::string& name,
                                           const std::filesystem::path& path) {
  for (const auto& f : cloud.fields) {
    if (f.name != name) continue;
    if (f.datatype != pcl::PCLPointField::FLOAT32 && f.datatype != pcl::PCLPointField::FLOAT64) {
      throw InputError(where(path) + "field '" + name + "' must be of type F (size 4 or 8)");
    }
    return f;
  }
  throw InputError(where(path) + "the header has no '" + name + "' field");
}

}  // namespace

Scan load_pcd(const std::filesystem::path& path, const std::optional<Eigen::Isometry3d>& X_WS) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw FileError(where(path) + "no such file");
  const HeaderFacts facts = check_header(path);
  if (!facts.has_viewpoint && !X_WS) {
    throw InputError(where(path) +
                     "no VIEWPOINT line and no sensor pose given (use FILE@x,y,z,qw,qx,qy,qz)");
  }

  pcl::PCLPointCloud2 cloud;
  Eigen::Vector4f origin = Eigen::Vector4f::Zero();
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
  int version = 0;
  int status = -1;
  {
    const internal::QuietPcl quiet;
    pcl::PCDReader reader;
    try {
      status = reader.read(path.string(), cloud, origin, orientation, version, 0);
    } catch (const std::exception& e) {
      throw InputError(where(path) + "PCL cannot read the file: " + e.what());
    }
  }
  if (status < 0) throw InputError(where(path) + "malformed point data (PCL cannot read it)");
  const std::size_t n = static_cast<std::size_t>(cloud.width) * cloud.height;
  if (n == 0) throw InputError(where(path) + "the scan has zero points");
  if (cloud.data.size() < n * cloud.point_step) throw InputError(where(path) + "truncated data");

  Scan scan;
  scan.source = path;
  scan.width = cloud.width;
  scan.height = cloud.height;
  scan.points_in = n;
  if (X_WS) {
    scan.X_WS = *X_WS;
  } else {
    if (!origin.head<3>().allFinite() || !orientation.coeffs().allFinite() ||
        orientation.norm() < 1e-6) {
      throw InputError(where(path) + "VIEWPOINT is not a valid pose");
    }
    for (const float v : origin.head<3>()) {
      if (!geometry::within_workspace(v))
        throw InputError(where(path) + "VIEWPOINT: " + geometry::workspace_problem(v));
    }
    scan.X_WS = Eigen::Translation3d(origin.head<3>().cast<double>()) *
                orientation.cast<double>().normalized();
  }
  const auto& fx = coordinate_field(cloud, "x", path);
  const auto& fy = coordinate_field(cloud, "y", path);
  const auto& fz = coordinate_field(cloud, "z", path);
  scan.points_W.resize(n);
  std::size_t finite = 0;
  const Eigen::Isometry3d& X = scan.X_WS;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* base = cloud.data.data() + i * cloud.point_step;
    const Eigen::Vector3d p_S(read_coordinate(base + fx.offset, fx.datatype),
                              read_coordinate(base + fy.offset, fy.datatype),
                              read_coordinate(base + fz.offset, fz.datatype));
    if (!p_S.allFinite()) {
      scan.points_W[i].setConstant(std::numeric_limits<float>::quiet_NaN());
      continue;
    }
    if (p_S.cwiseAbs().maxCoeff() > kMaxAbsCoordinate) {
      std::ostringstream msg;
      msg << where(path) << "point " << i << " has an absurd coordinate (" << p_S.transpose()
          << "; the limit is " << kMaxAbsCoordinate << " m)";
      throw InputError(msg.str());
    }
    const Eigen::Vector3d p_W = X * p_S;
    if (!(p_W.cwiseAbs().array() <= geometry::kMaxAbsCoordinate).all()) {
      throw InputError(where(path) + "point " + std::to_string(i) + " in the world frame: " +
                       geometry::workspace_problem(p_W.cwiseAbs().maxCoeff()));
    }
    scan.points_W[i] = p_W.cast<float>();
    ++finite;
  }
  if (finite == 0)
    throw InputError(where(path) + "no finite point (all " + std::to_string(n) +
                     " are NaN or inf)");
  return scan;
}

void save_pcd(const std::filesystem::path& path, const Scan& scan, PcdFormat format) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  const std::size_t n = scan.points_W.size();
  if (n == 0) throw InputError(where(path) + "cannot write a scan with zero points");
  const bool organized = scan.width * scan.height == n && scan.height > 0;
  cloud.width = static_cast<std::uint32_t>(organized ? scan.width : n);
  cloud.height = static_cast<std::uint32_t>(organized ? scan.height : 1);
  cloud.is_dense = true;
  cloud.points.resize(n);
  const Eigen::Isometry3d X_SW = scan.X_WS.inverse();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f& p_W = scan.points_W[i];
    if (!p_W.allFinite()) {
      const float nan = std::numeric_limits<float>::quiet_NaN();
      cloud.points[i].x = cloud.points[i].y = cloud.points[i].z = nan;
      cloud.is_dense = false;
      continue;
    }
    const Eigen::Vector3f p_S = (X_SW * p_W.cast<double>()).cast<float>();
    cloud.points[i].x = p_S.x();
    cloud.points[i].y = p_S.y();
    cloud.points[i].z = p_S.z();
  }
  cloud.sensor_origin_ << scan.X_WS.translation().cast<float>(), 0.0f;
  cloud.sensor_orientation_ = Eigen::Quaternionf(scan.X_WS.rotation().cast<float>());

  // PCL writes to a file name, not to our stream: it writes the staged file.
  OutputTransaction outputs;
  outputs.write_to(path, [&](const std::filesystem::path& staged) {
    int status = -1;
    std::string pcl_error;
    try {
      const internal::QuietPcl quiet;
      pcl::PCDWriter writer;
      switch (format) {
        case PcdFormat::ascii:
          status = writer.writeASCII(staged.string(), cloud, 9);
          break;
        case PcdFormat::binary:
          status = writer.writeBinary(staged.string(), cloud);
          break;
        case PcdFormat::binary_compressed:
          status = writer.writeBinaryCompressed(staged.string(), cloud);
          break;
      }
    } catch (const std::exception& e) {  // pcl::PCLException derives from std::runtime_error
      status = -1;
      pcl_error = e.what();
    }
    if (status < 0) {
      throw FileError(where(path) + "cannot write the PCD file" +
                      (pcl_error.empty() ? std::string() : ": " + pcl_error));
    }
  });
  outputs.commit();
}

}  // namespace sightline::perception
