// The conservative distance field: marking, the exact Euclidean distance transform, queries and
// the file format. The bound and its proof are in the header.

#include "sightline/planning/distance_field.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <istream>
#include <ostream>
#include <sstream>

#include "binary_io.hpp"
#include "sightline/geometry/error.hpp"

namespace sightline::planning {
namespace {

constexpr char kMagic[8] = {'S', 'L', 'D', 'F', 'I', 'E', 'L', 'D'};
constexpr std::uint32_t kVersion = 1;
constexpr double kRoundingMargin = 1e-6;  // [m] covers sqrt and product rounding
constexpr double kFar = 1e30;             // "no marked cell" in the transform's arithmetic

// v rounded to a float not above it: the stored bound stays a lower bound.
float round_down(double v) {
  auto f = static_cast<float>(v);
  if (static_cast<double>(f) > v) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}

// Squared distance from p to the triangle (a, b, c) (C. Ericson, Real-Time Collision Detection,
// section 5.1.5: the closest point by Voronoi regions).
double squared_distance_to_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.squaredNorm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.squaredNorm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return (ap - v * ab).squaredNorm();
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.squaredNorm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return (ap - w * ac).squaredNorm();
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return (bp - w * (c - b)).squaredNorm();
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return (ap - ab * v - ac * w).squaredNorm();
}

Eigen::AlignedBox3d obstacle_bounds(const FieldObstacles& obstacles) {
  Eigen::AlignedBox3d box;
  for (const auto* mesh : obstacles.meshes) {
    for (const auto& t : mesh->triangles) {
      for (const auto v : t) box.extend(mesh->vertices[v]);
    }
  }
  for (const auto& b : obstacles.boxes) box.extend(b);
  return box;
}

void check_options(const DistanceField::Options& o) {
  if (!std::isfinite(o.resolution) || o.resolution <= 0) {
    std::ostringstream m;
    m << "distance field resolution " << o.resolution << " m: must be finite and positive";
    throw InputError(m.str());
  }
  if (!std::isfinite(o.padding) || o.padding < 0) {
    std::ostringstream m;
    m << "distance field padding " << o.padding << " m: must be finite and not negative";
    throw InputError(m.str());
  }
}

struct Layout {
  Eigen::AlignedBox3d obstacles;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  std::array<std::int64_t, 3> size{0, 0, 0};
  std::uint64_t bytes = 0;
};

// The grid over the obstacles, or throws before anything is allocated.
Layout layout_of(const FieldObstacles& obstacles, const DistanceField::Options& o) {
  check_options(o);
  Layout l;
  l.obstacles = obstacle_bounds(obstacles);
  if (l.obstacles.isEmpty()) return l;
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(l.obstacles.min()[a]) || !std::isfinite(l.obstacles.max()[a]))
      throw InputError("distance field: an obstacle has a coordinate that is not finite");
  }
  const double pad = std::max(o.padding, o.resolution);
  const Eigen::Vector3d extent = l.obstacles.sizes() + Eigen::Vector3d::Constant(2 * pad);
  double cells = 1.0;
  for (int a = 0; a < 3; ++a) cells *= std::ceil(extent[a] / o.resolution);
  const double bytes = cells * sizeof(float);
  if (bytes > static_cast<double>(o.max_bytes)) {
    std::ostringstream m;
    m << "distance field of " << extent.x() << " x " << extent.y() << " x " << extent.z()
      << " m at resolution " << o.resolution << " m would need " << cells << " cells, "
      << bytes / (1 << 20) << " MiB, more than the limit of " << o.max_bytes / (1 << 20)
      << " MiB: choose a coarser resolution";
    throw InputError(m.str());
  }
  for (int a = 0; a < 3; ++a)
    l.size[static_cast<std::size_t>(a)] =
        static_cast<std::int64_t>(std::ceil(extent[a] / o.resolution));
  l.origin = l.obstacles.min() - Eigen::Vector3d::Constant(pad);
  l.bytes = static_cast<std::uint64_t>(bytes);
  return l;
}

// One line of the transform: d[q] = min_p (q - p)^2 + f[p] (Felzenszwalb-Huttenlocher's lower
// envelope of parabolas). Squared distances in cell units are integers below 2^53: exact.
void transform_line(const double* f, std::int64_t n, double* d, std::int64_t* v, double* z) {
  std::int64_t k = 0;
  v[0] = 0;
  z[0] = -std::numeric_limits<double>::infinity();
  z[1] = std::numeric_limits<double>::infinity();
  auto meet = [&](std::int64_t q, std::int64_t p) {
    const auto qd = static_cast<double>(q), pd = static_cast<double>(p);
    return ((f[q] + qd * qd) - (f[p] + pd * pd)) / (2 * qd - 2 * pd);
  };
  for (std::int64_t q = 1; q < n; ++q) {
    double s = meet(q, v[k]);
    while (s <= z[k]) {
      --k;
      s = meet(q, v[k]);
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = std::numeric_limits<double>::infinity();
  }
  k = 0;
  for (std::int64_t q = 0; q < n; ++q) {
    while (z[k + 1] < static_cast<double>(q)) ++k;
    const auto dq = static_cast<double>(q - v[k]);
    d[q] = dq * dq + f[v[k]];
  }
}

// The transform along axis `axis` of every line of the grid, in place. Values are kept as floats
// rounded down (conservative: a smaller squared distance).
void transform_axis(std::vector<float>& g, const std::array<std::int64_t, 3>& size, int axis) {
  const std::int64_t nx = size[0], ny = size[1], nz = size[2];
  const std::int64_t n = size[static_cast<std::size_t>(axis)];
  const std::int64_t stride = axis == 0 ? 1 : axis == 1 ? nx : nx * ny;
  const std::int64_t lines = nx * ny * nz / n;
  tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, lines, 256),
                    [&](const tbb::blocked_range<std::int64_t>& range) {
                      std::vector<double> f(static_cast<std::size_t>(n)),
                          d(static_cast<std::size_t>(n)), z(static_cast<std::size_t>(n + 1));
                      std::vector<std::int64_t> v(static_cast<std::size_t>(n));
                      for (std::int64_t line = range.begin(); line != range.end(); ++line) {
                        std::int64_t start = 0;
                        if (axis == 0) start = line * nx;
                        if (axis == 1) start = (line / nx) * nx * ny + line % nx;
                        if (axis == 2) start = line;
                        for (std::int64_t q = 0; q < n; ++q) {
                          const float x = g[static_cast<std::size_t>(start + q * stride)];
                          f[static_cast<std::size_t>(q)] = x >= 1e29f ? kFar : x;
                        }
                        transform_line(f.data(), n, d.data(), v.data(), z.data());
                        for (std::int64_t q = 0; q < n; ++q) {
                          const double x = d[static_cast<std::size_t>(q)];
                          g[static_cast<std::size_t>(start + q * stride)] =
                              x >= 1e29 ? 1e30f : round_down(x);
                        }
                      }
                    });
}

void hash_obstacles(detail::Hasher& h, const FieldObstacles& obstacles,
                    const DistanceField::Options& o) {
  h.text("sightline distance field");
  h.pod(kVersion);
  h.pod(o.resolution);
  h.pod(o.padding);
  h.pod(obstacles.meshes.size());
  for (const auto* mesh : obstacles.meshes) {
    h.pod(mesh->triangles.size());
    for (std::size_t f = 0; f < mesh->triangles.size(); ++f) {
      for (int k = 0; k < 3; ++k) h.bytes(mesh->corner(f, k).data(), 3 * sizeof(double));
    }
  }
  h.pod(obstacles.boxes.size());
  for (const auto& b : obstacles.boxes) {
    h.bytes(b.min().data(), 3 * sizeof(double));
    h.bytes(b.max().data(), 3 * sizeof(double));
  }
}

}  // namespace

std::uint64_t DistanceField::grid_bytes(const FieldObstacles& obstacles, const Options& options) {
  return layout_of(obstacles, options).bytes;
}

std::uint64_t DistanceField::fingerprint(const FieldObstacles& obstacles, const Options& options) {
  check_options(options);
  detail::Hasher h;
  hash_obstacles(h, obstacles, options);
  return h.value();
}

Eigen::AlignedBox3d DistanceField::grid_box() const {
  Eigen::Vector3d extent(static_cast<double>(size_[0]), static_cast<double>(size_[1]),
                         static_cast<double>(size_[2]));
  return {origin_, origin_ + resolution_ * extent};
}

DistanceField::DistanceField(const FieldObstacles& obstacles, const Options& options) {
  const Layout l = layout_of(obstacles, options);
  fingerprint_ = fingerprint(obstacles, options);
  resolution_ = options.resolution;
  obstacles_box_ = l.obstacles;
  if (l.obstacles.isEmpty()) return;
  origin_ = l.origin;
  size_ = l.size;
  const std::int64_t nx = size_[0], ny = size_[1], nz = size_[2];
  cells_.assign(static_cast<std::size_t>(nx * ny * nz), 1e30f);

  const double s = resolution_;
  const double h = 0.5 * std::sqrt(3.0) * s;
  // Marks the cells whose centres lie within h of the primitive with bounding box `box`
  // (`within(c)` tells whether centre c is within h).
  auto mark = [&](const Eigen::AlignedBox3d& box, const auto& within) {
    std::array<std::int64_t, 3> lo{}, hi{};
    for (int a = 0; a < 3; ++a) {
      const auto n = size_[static_cast<std::size_t>(a)];
      // Centres c = origin + (i + 0.5) s with box.min - h <= c <= box.max + h.
      lo[static_cast<std::size_t>(a)] = std::clamp<std::int64_t>(
          static_cast<std::int64_t>(std::floor((box.min()[a] - h - origin_[a]) / s - 0.5)), 0,
          n - 1);
      hi[static_cast<std::size_t>(a)] = std::clamp<std::int64_t>(
          static_cast<std::int64_t>(std::ceil((box.max()[a] + h - origin_[a]) / s - 0.5)), 0,
          n - 1);
    }
    for (std::int64_t k = lo[2]; k <= hi[2]; ++k) {
      for (std::int64_t j = lo[1]; j <= hi[1]; ++j) {
        for (std::int64_t i = lo[0]; i <= hi[0]; ++i) {
          float& cell = cells_[static_cast<std::size_t>((k * ny + j) * nx + i)];
          if (cell == 0.0f) continue;
          const Eigen::Vector3d c = origin_ + s * Eigen::Vector3d(static_cast<double>(i) + 0.5,
                                                                  static_cast<double>(j) + 0.5,
                                                                  static_cast<double>(k) + 0.5);
          if (within(c)) cell = 0.0f;
        }
      }
    }
  };
  const double h2 = h * h;
  for (const auto* mesh : obstacles.meshes) {
    for (std::size_t f = 0; f < mesh->triangles.size(); ++f) {
      const Eigen::Vector3d &a = mesh->corner(f, 0), &b = mesh->corner(f, 1),
                            &c = mesh->corner(f, 2);
      Eigen::AlignedBox3d box(a);
      box.extend(b);
      box.extend(c);
      mark(box, [&](const Eigen::Vector3d& p) {
        return squared_distance_to_triangle(p, a, b, c) <= h2;
      });
    }
  }
  for (const auto& box : obstacles.boxes) {
    mark(box, [&](const Eigen::Vector3d& p) {
      return (box.min() - p).cwiseMax(p - box.max()).cwiseMax(0.0).squaredNorm() <= h2;
    });
  }

  for (int axis = 0; axis < 3; ++axis) transform_axis(cells_, size_, axis);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells_.size(), 1 << 16),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      for (std::size_t i = range.begin(); i != range.end(); ++i) {
                        const double d = s * std::sqrt(static_cast<double>(cells_[i]));
                        cells_[i] = round_down(d - h - kRoundingMargin);
                      }
                    });
}

void DistanceField::write(std::ostream& out) const {
  detail::Writer w;
  for (const char c : kMagic) w.pod(c);
  w.pod(kVersion);
  w.pod(fingerprint_);
  w.pod(resolution_);
  for (int a = 0; a < 3; ++a) w.pod(origin_[a]);
  for (const auto n : size_) w.pod(n);
  const bool empty_box = obstacles_box_.isEmpty();
  w.pod(static_cast<std::uint8_t>(empty_box ? 0 : 1));
  for (int a = 0; a < 3; ++a) w.pod(empty_box ? 0.0 : obstacles_box_.min()[a]);
  for (int a = 0; a < 3; ++a) w.pod(empty_box ? 0.0 : obstacles_box_.max()[a]);
  w.pod(static_cast<std::uint64_t>(cells_.size()));
  detail::Hasher h;
  h.bytes(w.buffer().data(), w.buffer().size());
  h.bytes(cells_.data(), cells_.size() * sizeof(float));
  out.write(w.buffer().data(), static_cast<std::streamsize>(w.buffer().size()));
  out.write(reinterpret_cast<const char*>(cells_.data()),
            static_cast<std::streamsize>(cells_.size() * sizeof(float)));
  const std::uint64_t checksum = h.value();
  out.write(reinterpret_cast<const char*>(&checksum), sizeof checksum);
}

DistanceField DistanceField::read(std::istream& in, const std::string& source,
                                  std::uint64_t expected) {
  auto fail = [&](const std::string& why) -> InputError {
    return InputError(source + ": distance field " + why);
  };
  detail::Hasher h;
  auto get = [&](auto& v) {
    if (!in.read(reinterpret_cast<char*>(&v), sizeof v)) throw fail("is truncated");
    h.pod(v);
  };
  char magic[8];
  for (char& c : magic) get(c);
  if (!std::equal(std::begin(magic), std::end(magic), std::begin(kMagic)))
    throw fail("file has the wrong magic (not a sightline distance field)");
  std::uint32_t version = 0;
  get(version);
  if (version != kVersion) {
    throw fail("has format version " + std::to_string(version) + ", this build reads " +
               std::to_string(kVersion));
  }
  DistanceField field;
  get(field.fingerprint_);
  if (field.fingerprint_ != expected)
    throw fail("is stale: its fingerprint does not match the obstacles and options now");
  get(field.resolution_);
  for (int a = 0; a < 3; ++a) get(field.origin_[a]);
  for (auto& n : field.size_) get(n);
  std::uint8_t has_box = 0;
  get(has_box);
  Eigen::Vector3d lo, hi;
  for (int a = 0; a < 3; ++a) get(lo[a]);
  for (int a = 0; a < 3; ++a) get(hi[a]);
  if (has_box != 0) field.obstacles_box_ = Eigen::AlignedBox3d(lo, hi);
  std::uint64_t count = 0;
  get(count);
  if (!std::isfinite(field.resolution_) || field.resolution_ <= 0)
    throw fail("has a resolution that is not finite and positive");
  std::uint64_t cells = 1;
  for (const auto n : field.size_) {
    if (n < 0 || n > (std::int64_t{1} << 20)) throw fail("has an impossible grid size");
    cells *= static_cast<std::uint64_t>(n);
  }
  if (cells != count || (count > 0 && has_box == 0)) throw fail("has inconsistent sizes");
  // The cells must be in the stream before they are allocated.
  const auto here = in.tellg();
  in.seekg(0, std::ios::end);
  const auto end = in.tellg();
  in.seekg(here);
  if (here < 0 || end < here ||
      static_cast<std::uint64_t>(end - here) != count * sizeof(float) + sizeof(std::uint64_t))
    throw fail("has a size that does not match its grid");
  field.cells_.resize(count);
  if (!in.read(reinterpret_cast<char*>(field.cells_.data()),
               static_cast<std::streamsize>(count * sizeof(float))))
    throw fail("is truncated");
  h.bytes(field.cells_.data(), count * sizeof(float));
  std::uint64_t checksum = 0;
  if (!in.read(reinterpret_cast<char*>(&checksum), sizeof checksum)) throw fail("is truncated");
  if (checksum != h.value()) throw fail("checksum does not match (the file is damaged)");
  return field;
}

}  // namespace sightline::planning
