// PCD reading and writing with PCL. This and scene_build.cpp are the only sources that include
// PCL headers (they compile slowly and their types must not leave perception).
#include <pcl/PCLPointCloud2.h>
#include <pcl/common/io.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>

#include "pcl_console_internal.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/perception/scan.hpp"

namespace sightline::perception {

std::size_t Scan::finite_points() const {
  std::size_t n = 0;
  for (const auto& p : points_W) n += p.allFinite() ? 1 : 0;
  return n;
}

namespace {

// What we check in the header ourselves before PCL reads it: PCL accepts some garbage silently,
// and it fills in an identity VIEWPOINT when the line is missing, so "no viewpoint" is only
// visible in the text.
struct HeaderFacts {
  bool has_viewpoint = false;
  bool has_x = false, has_y = false, has_z = false;
  long long points = -1;
  long long width = -1, height = -1;
};

std::string where(const std::filesystem::path& path) { return path.string() + ": "; }

HeaderFacts check_header(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(where(path) + "cannot open for reading");
  static const std::array<std::string, 10> keys{"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                                "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
  HeaderFacts facts;
  std::string line;
  std::size_t number = 0;
  constexpr std::size_t kMaxHeaderLines = 256;
  while (std::getline(in, line)) {
    ++number;
    if (number > kMaxHeaderLines) break;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string key;
    if (!(words >> key) || key[0] == '#') continue;
    bool known = false;
    for (const auto& k : keys) known = known || k == key;
    if (!known) {
      throw InputError(where(path) + "line " + std::to_string(number) + ": unknown header entry '" +
                       key.substr(0, 40) + "' (not a PCD file, or a garbled header)");
    }
    if (key == "FIELDS") {
      std::string f;
      while (words >> f) {
        facts.has_x = facts.has_x || f == "x";
        facts.has_y = facts.has_y || f == "y";
        facts.has_z = facts.has_z || f == "z";
      }
    } else if (key == "VIEWPOINT") {
      facts.has_viewpoint = true;
    } else if (key == "POINTS" || key == "WIDTH" || key == "HEIGHT") {
      long long v = -1;
      if (!(words >> v) || v < 0) {
        throw InputError(where(path) + "line " + std::to_string(number) + ": " + key +
                         " needs a non-negative integer");
      }
      (key == "POINTS" ? facts.points : key == "WIDTH" ? facts.width : facts.height) = v;
    } else if (key == "DATA") {
      if (!facts.has_x || !facts.has_y || !facts.has_z) {
        throw InputError(where(path) + "the header has no x, y and z fields");
      }
      const long long n =
          facts.points >= 0 ? facts.points : facts.width * std::max(facts.height, 1LL);
      if (n == 0 || facts.width == 0 || facts.height == 0)
        throw InputError(where(path) + "the scan has zero points");
      return facts;
    }
  }
  if (number == 0) throw InputError(where(path) + "empty file (not a PCD file)");
  throw InputError(where(path) +
                   "no DATA line in the header (not a PCD file, or a garbled header)");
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
    status = reader.read(path.string(), cloud, origin, orientation, version, 0);
  }
  if (status < 0)
    throw InputError(where(path) + "PCL cannot read the data (truncated or malformed file)");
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
    scan.points_W[i] = (X * p_S).cast<float>();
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

  // Same pattern as write_file_atomically (PCL writes to a file name, not to our stream).
  static std::atomic<unsigned> counter{0};
  std::filesystem::path tmp = path;
  tmp += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  int status = -1;
  {
    const internal::QuietPcl quiet;
    pcl::PCDWriter writer;
    switch (format) {
      case PcdFormat::ascii:
        status = writer.writeASCII(tmp.string(), cloud, 9);
        break;
      case PcdFormat::binary:
        status = writer.writeBinary(tmp.string(), cloud);
        break;
      case PcdFormat::binary_compressed:
        status = writer.writeBinaryCompressed(tmp.string(), cloud);
        break;
    }
  }
  std::error_code ec;
  if (status < 0) {
    std::filesystem::remove(tmp, ec);
    throw FileError(where(path) + "cannot write the PCD file");
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw FileError(where(path) + "cannot rename the temporary file: " + ec.message());
  }
}

}  // namespace sightline::perception
