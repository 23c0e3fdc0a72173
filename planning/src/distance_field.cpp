// The conservative distance field: marking, the exact Euclidean distance transform, queries and
// the file format. The bound and its proof are in the header.

#include "sightline/planning/distance_field.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <istream>
#include <ostream>
#include <sstream>

#include "binary_io.hpp"
#include "boundary_field_internal.hpp"
#include "sightline/geometry/error.hpp"

namespace sightline::planning {
namespace {

constexpr char kMagic[8] = {'S', 'L', 'D', 'F', 'I', 'E', 'L', 'D'};
// 2: padding and max_distance recorded; 3: the obstacles' parts recorded (local updates)
constexpr std::uint32_t kVersion = 3;
constexpr double kRoundingMargin = 1e-6;  // [m] covers sqrt and product rounding
constexpr double kFar = 1e30;             // "no marked cell" in the transform's arithmetic

// v rounded to a float not above it: the stored bound stays a lower bound.
float round_down(double v) {
  auto f = static_cast<float>(v);
  if (static_cast<double>(f) > v) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}

}  // namespace

namespace internal {

// Squared distance from p to the triangle (a, b, c) (C. Ericson, Real-Time Collision Detection,
// section 5.1.5: the closest point by Voronoi regions). Declared in boundary_field_internal.hpp.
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

}  // namespace internal

namespace {

using internal::squared_distance_to_triangle;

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
  if (std::isnan(o.max_distance) || o.max_distance < o.resolution) {
    std::ostringstream m;
    m << "distance field max_distance " << o.max_distance << " m: must be at least the resolution ("
      << o.resolution << " m), or infinite";
    throw InputError(m.str());
  }
}

struct Layout {
  Eigen::AlignedBox3d obstacles;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  std::array<std::int64_t, 3> base{0, 0, 0};  // origin = resolution * base: the grid's cells
  std::array<std::int64_t, 3> size{0, 0, 0};  // are cells of one lattice whatever the obstacles
  std::uint64_t bytes = 0;
};

// The grid over the obstacles, or throws before anything is allocated. Its corners lie on the
// lattice of cell edges (multiples of the resolution), so that the grids of two scenes share
// their cells where they overlap (a local update then keeps them when the grid changes).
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
  const double s = o.resolution;
  Eigen::Vector3d lo, hi;
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::floor((l.obstacles.min()[a] - pad) / s);
    hi[a] = std::ceil((l.obstacles.max()[a] + pad) / s);
    if (std::abs(lo[a]) > 0x1p52 || std::abs(hi[a]) > 0x1p52) {
      std::ostringstream m;
      m << "distance field: the obstacles lie too far from the origin (" << l.obstacles.min()[a]
        << " .. " << l.obstacles.max()[a] << " m) for cells of " << s << " m";
      throw InputError(m.str());
    }
  }
  const Eigen::Vector3d extent = s * (hi - lo);
  double cells = 1.0;
  for (int a = 0; a < 3; ++a) cells *= hi[a] - lo[a];
  const double bytes = cells * sizeof(float);
  if (bytes > static_cast<double>(o.max_bytes)) {
    std::ostringstream m;
    m << "distance field of " << extent.x() << " x " << extent.y() << " x " << extent.z()
      << " m at resolution " << o.resolution << " m would need " << cells << " cells, "
      << bytes / (1 << 20) << " MiB, more than the limit of " << o.max_bytes / (1 << 20)
      << " MiB: choose a coarser resolution";
    throw InputError(m.str());
  }
  for (int a = 0; a < 3; ++a) {
    const auto k = static_cast<std::size_t>(a);
    l.base[k] = static_cast<std::int64_t>(lo[a]);
    l.size[k] = static_cast<std::int64_t>(hi[a] - lo[a]);
    l.origin[a] = s * static_cast<double>(l.base[k]);
  }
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
  h.pod(o.max_distance);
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

namespace {

bool part_less(const DistanceField::Part& a, const DistanceField::Part& b) {
  if (a.digest != b.digest) return a.digest < b.digest;
  for (int k = 0; k < 3; ++k) {
    if (a.box.min()[k] != b.box.min()[k]) return a.box.min()[k] < b.box.min()[k];
  }
  for (int k = 0; k < 3; ++k) {
    if (a.box.max()[k] != b.box.max()[k]) return a.box.max()[k] < b.box.max()[k];
  }
  return false;
}

bool box_less(const Eigen::AlignedBox3d& a, const Eigen::AlignedBox3d& b) {
  for (int k = 0; k < 3; ++k) {
    if (a.min()[k] != b.min()[k]) return a.min()[k] < b.min()[k];
  }
  for (int k = 0; k < 3; ++k) {
    if (a.max()[k] != b.max()[k]) return a.max()[k] < b.max()[k];
  }
  return false;
}

}  // namespace

std::vector<DistanceField::Part> DistanceField::parts(const FieldObstacles& obstacles) {
  std::vector<Part> out;
  for (const auto* mesh : obstacles.meshes) {
    detail::Hasher h;
    h.text("mesh");
    h.pod(mesh->triangles.size());
    Part part;
    for (std::size_t f = 0; f < mesh->triangles.size(); ++f) {
      for (int k = 0; k < 3; ++k) {
        h.bytes(mesh->corner(f, k).data(), 3 * sizeof(double));
        part.box.extend(mesh->corner(f, k));
      }
    }
    part.digest = h.value();
    out.push_back(part);
  }
  // The boxes by chunk (of their centres), each chunk's boxes in a canonical order.
  using Key = std::array<std::int64_t, 3>;
  std::vector<std::pair<Key, Eigen::AlignedBox3d>> keyed;
  keyed.reserve(obstacles.boxes.size());
  for (const auto& b : obstacles.boxes) {
    const Eigen::Vector3d c = b.center() / kPartChunk;
    Key key{};
    for (int k = 0; k < 3; ++k) {
      const double f = std::floor(c[k]);
      key[static_cast<std::size_t>(k)] =
          std::isfinite(f) ? static_cast<std::int64_t>(std::clamp(f, -1e15, 1e15)) : 0;
    }
    keyed.emplace_back(key, b);
  }
  std::sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) {
    if (a.first != b.first) return a.first < b.first;
    return box_less(a.second, b.second);
  });
  for (std::size_t i = 0; i < keyed.size();) {
    std::size_t j = i;
    detail::Hasher h;
    h.text("boxes");
    h.pod(keyed[i].first);
    Part part;
    for (; j < keyed.size() && keyed[j].first == keyed[i].first; ++j) {
      h.bytes(keyed[j].second.min().data(), 3 * sizeof(double));
      h.bytes(keyed[j].second.max().data(), 3 * sizeof(double));
      part.box.extend(keyed[j].second);
    }
    part.digest = h.value();
    out.push_back(part);
    i = j;
  }
  std::sort(out.begin(), out.end(), part_less);
  return out;
}

std::vector<Eigen::AlignedBox3d> DistanceField::changed_boxes(const std::vector<Part>& a,
                                                              const std::vector<Part>& b) {
  std::vector<Part> sa = a, sb = b;
  std::sort(sa.begin(), sa.end(), part_less);
  std::sort(sb.begin(), sb.end(), part_less);
  std::vector<Eigen::AlignedBox3d> out;
  std::size_t i = 0, j = 0;
  while (i < sa.size() || j < sb.size()) {
    if (j == sb.size() || (i < sa.size() && part_less(sa[i], sb[j]))) {
      out.push_back(sa[i++].box);
    } else if (i == sa.size() || part_less(sb[j], sa[i])) {
      out.push_back(sb[j++].box);
    } else {
      ++i;
      ++j;
    }
  }
  return out;
}

Eigen::AlignedBox3d DistanceField::grid_box() const {
  Eigen::Vector3d extent(static_cast<double>(size_[0]), static_cast<double>(size_[1]),
                         static_cast<double>(size_[2]));
  return {origin_, origin_ + resolution_ * extent};
}

namespace {

// Cells lo .. lo + n - 1 of the grid along each axis.
struct Window {
  std::array<std::int64_t, 3> lo{0, 0, 0}, n{0, 0, 0};
  [[nodiscard]] std::int64_t count() const { return n[0] * n[1] * n[2]; }
  [[nodiscard]] bool empty() const { return n[0] <= 0 || n[1] <= 0 || n[2] <= 0; }
};

Window intersect(const Window& a, const Window& b) {
  Window w;
  for (std::size_t k = 0; k < 3; ++k) {
    w.lo[k] = std::max(a.lo[k], b.lo[k]);
    w.n[k] = std::min(a.lo[k] + a.n[k], b.lo[k] + b.n[k]) - w.lo[k];
  }
  return w;
}

Window grown(const Window& a, std::int64_t by) {
  Window w = a;
  for (std::size_t k = 0; k < 3; ++k) {
    w.lo[k] -= by;
    w.n[k] += 2 * by;
  }
  return w;
}

// The grid geometry the build steps share. Cell (i, j, k) is lattice cell base + (i, j, k); its
// centre is computed from the lattice index alone, so that two grids over one lattice compute
// the same centres bit for bit (a local update into another grid equals a full build).
struct Grid {
  Eigen::Vector3d origin;
  std::array<std::int64_t, 3> size;
  double s;  // cell edge
  double h;  // half the cell diagonal
  std::array<std::int64_t, 3> base;
  Grid(const Eigen::Vector3d& o, const std::array<std::int64_t, 3>& n, double edge)
      : origin(o), size(n), s(edge), h(0.5 * std::sqrt(3.0) * edge), base{} {
    for (int a = 0; a < 3; ++a) base[static_cast<std::size_t>(a)] = std::llround(o[a] / edge);
  }
  [[nodiscard]] Window all() const { return {{0, 0, 0}, size}; }
  [[nodiscard]] Eigen::Vector3d centre(std::int64_t i, std::int64_t j, std::int64_t k) const {
    return s * Eigen::Vector3d(static_cast<double>(base[0] + i) + 0.5,
                               static_cast<double>(base[1] + j) + 0.5,
                               static_cast<double>(base[2] + k) + 0.5);
  }
  // The cells whose centres c satisfy box.min - h <= c <= box.max + h, and one more on each
  // side against rounding, clamped to the grid (conservative: a cell within h of the box is
  // always in it). In lattice indices, so that every grid of the lattice picks the same cells.
  [[nodiscard]] Window near(const Eigen::AlignedBox3d& box) const {
    Window w;
    for (int a = 0; a < 3; ++a) {
      const auto k = static_cast<std::size_t>(a);
      const double lo = std::floor((box.min()[a] - h) / s - 0.5) - 1;
      const double hi = std::ceil((box.max()[a] + h) / s - 0.5) + 1;
      const auto clamp = [&](double v) {
        const double b = static_cast<double>(base[k]);
        return static_cast<std::int64_t>(std::clamp(v - b, 0.0, static_cast<double>(size[k] - 1)));
      };
      w.lo[k] = clamp(lo);
      w.n[k] = clamp(hi) - w.lo[k] + 1;
    }
    return w;
  }
};

// Marks (sets to 0) the cells of `clip` whose centres lie within h of an obstacle; `g` holds the
// cells of `win` (x fastest), clip inside win.
void mark(std::vector<float>& g, const Window& win, const Window& clip, const Grid& grid,
          const FieldObstacles& obstacles) {
  const double h2 = grid.h * grid.h;
  auto visit = [&](const Eigen::AlignedBox3d& box, const auto& within) {
    const Window w = intersect(grid.near(box), clip);
    if (w.empty()) return;
    for (std::int64_t k = w.lo[2]; k < w.lo[2] + w.n[2]; ++k) {
      for (std::int64_t j = w.lo[1]; j < w.lo[1] + w.n[1]; ++j) {
        for (std::int64_t i = w.lo[0]; i < w.lo[0] + w.n[0]; ++i) {
          float& cell = g[static_cast<std::size_t>(
              ((k - win.lo[2]) * win.n[1] + (j - win.lo[1])) * win.n[0] + (i - win.lo[0]))];
          if (cell == 0.0f) continue;
          if (within(grid.centre(i, j, k))) cell = 0.0f;
        }
      }
    }
  };
  for (const auto* mesh : obstacles.meshes) {
    for (std::size_t f = 0; f < mesh->triangles.size(); ++f) {
      const Eigen::Vector3d &a = mesh->corner(f, 0), &b = mesh->corner(f, 1),
                            &c = mesh->corner(f, 2);
      Eigen::AlignedBox3d box(a);
      box.extend(b);
      box.extend(c);
      visit(box, [&](const Eigen::Vector3d& p) {
        return squared_distance_to_triangle(p, a, b, c) <= h2;
      });
    }
  }
  for (const auto& box : obstacles.boxes) {
    visit(box, [&](const Eigen::Vector3d& p) {
      return (box.min() - p).cwiseMax(p - box.max()).cwiseMax(0.0).squaredNorm() <= h2;
    });
  }
}

// The stored value of a cell from its squared transform distance in cell units: the same
// expression for a full build and a local update, so that both give the same bits.
float stored_value(float squared, const Grid& grid, double max_distance) {
  const double d = std::min(grid.s * std::sqrt(static_cast<double>(squared)), max_distance);
  return round_down(d - grid.h - kRoundingMargin);
}

}  // namespace

DistanceField::DistanceField(const FieldObstacles& obstacles, const Options& options) {
  const Layout l = layout_of(obstacles, options);
  fingerprint_ = fingerprint(obstacles, options);
  resolution_ = options.resolution;
  padding_ = options.padding;
  max_distance_ = options.max_distance;
  obstacles_box_ = l.obstacles;
  parts_ = parts(obstacles);
  if (l.obstacles.isEmpty()) return;
  origin_ = l.origin;
  size_ = l.size;
  const Grid grid(origin_, size_, resolution_);
  cells_.assign(static_cast<std::size_t>(grid.all().count()), 1e30f);
  mark(cells_, grid.all(), grid.all(), grid, obstacles);
  for (int axis = 0; axis < 3; ++axis) transform_axis(cells_, size_, axis);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells_.size(), 1 << 16),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      for (std::size_t i = range.begin(); i != range.end(); ++i)
                        cells_[i] = stored_value(cells_[i], grid, max_distance_);
                    });
}

DistanceField DistanceField::updated(const FieldObstacles& now,
                                     const std::vector<Eigen::AlignedBox3d>& changed,
                                     const Options& options, UpdateStats* stats) const {
  return updated_with(now, changed, options, stats, parts(now));
}

DistanceField DistanceField::updated(const FieldObstacles& now, const Options& options,
                                     UpdateStats* stats) const {
  auto now_parts = parts(now);
  const auto changed = changed_boxes(parts_, now_parts);  // before now_parts is moved from
  return updated_with(now, changed, options, stats, std::move(now_parts));
}

DistanceField DistanceField::updated_with(const FieldObstacles& now,
                                          const std::vector<Eigen::AlignedBox3d>& changed,
                                          const Options& options, UpdateStats* stats,
                                          std::vector<Part> now_parts) const {
  const Layout l = layout_of(now, options);
  const Grid old_grid(origin_, size_, resolution_);
  // Marks are read back from the stored values: unmarked cells must store a positive value.
  const bool local = !cells_.empty() && std::isfinite(options.max_distance) &&
                     options.resolution == resolution_ && options.padding == padding_ &&
                     options.max_distance == max_distance_ &&
                     old_grid.s - old_grid.h - kRoundingMargin > 0 && !l.obstacles.isEmpty();
  if (stats) *stats = {};
  auto anew = [&] {
    DistanceField fresh(now, options);
    if (stats) stats->cells_computed = stats->cells_written = fresh.cells_.size();
    return fresh;
  };
  if (!local) return anew();
  const Grid grid(l.origin, l.size, resolution_);  // the grid of `now`
  // The old grid's cells in the new one (both on one lattice): kept; the others are new.
  Window kept;
  for (std::size_t k = 0; k < 3; ++k) {
    kept.lo[k] = old_grid.base[k] - grid.base[k];
    kept.n[k] = size_[k];
  }
  kept = intersect(kept, grid.all());
  if (kept.empty()) return anew();
  const auto m = static_cast<std::int64_t>(std::ceil(max_distance_ / grid.s));
  // The regions whose marks may have changed, merged while a merge costs no more cells than
  // the two apart (a merged region is larger, and still exact: it is marked anew from `now`):
  // around the changed primitives, and the new grid's cells outside the old grid (slabs).
  auto cost = [&](const Window& r) { return intersect(grown(r, 2 * m), grid.all()).count(); };
  std::vector<Window> regions;
  for (const auto& box : changed) {
    if (!box.isEmpty()) regions.push_back(grid.near(box));
  }
  for (std::size_t k = 0; k < 3; ++k) {
    Window below = grid.all(), above = grid.all();
    below.n[k] = kept.lo[k];
    above.lo[k] = kept.lo[k] + kept.n[k];
    above.n[k] = grid.size[k] - above.lo[k];
    for (const auto& w : {below, above}) {
      if (!w.empty()) regions.push_back(w);
    }
  }
  for (bool merged = true; merged;) {
    merged = false;
    for (std::size_t a = 0; a < regions.size() && !merged; ++a) {
      for (std::size_t b = a + 1; b < regions.size() && !merged; ++b) {
        Window u;
        for (std::size_t k = 0; k < 3; ++k) {
          u.lo[k] = std::min(regions[a].lo[k], regions[b].lo[k]);
          u.n[k] =
              std::max(regions[a].lo[k] + regions[a].n[k], regions[b].lo[k] + regions[b].n[k]) -
              u.lo[k];
        }
        if (cost(u) <= cost(regions[a]) + cost(regions[b])) {
          regions[a] = u;
          regions.erase(regions.begin() + static_cast<std::ptrdiff_t>(b));
          merged = true;
        }
      }
    }
  }
  std::int64_t work = 0;
  for (const auto& r : regions) work += cost(r);
  if (work > grid.all().count()) return anew();  // more than a full build
  DistanceField out;
  if (l.size == size_ && l.origin == origin_) {
    out = *this;
  } else {
    out.resolution_ = resolution_;
    out.padding_ = padding_;
    out.max_distance_ = max_distance_;
    out.origin_ = l.origin;
    out.size_ = l.size;
    // New cells: unmarked (a positive value) until their region is marked anew.
    out.cells_.assign(static_cast<std::size_t>(grid.all().count()), 1.0f);
    for (std::int64_t k = kept.lo[2]; k < kept.lo[2] + kept.n[2]; ++k) {
      for (std::int64_t j = kept.lo[1]; j < kept.lo[1] + kept.n[1]; ++j) {
        const std::int64_t ok = k + grid.base[2] - old_grid.base[2],
                           oj = j + grid.base[1] - old_grid.base[1],
                           oi = kept.lo[0] + grid.base[0] - old_grid.base[0];
        const auto from =
            cells_.begin() + static_cast<std::ptrdiff_t>((ok * size_[1] + oj) * size_[0] + oi);
        std::copy(from, from + kept.n[0],
                  out.cells_.begin() +
                      static_cast<std::ptrdiff_t>((k * l.size[1] + j) * l.size[0] + kept.lo[0]));
      }
    }
  }
  out.obstacles_box_ = l.obstacles;
  out.fingerprint_ = fingerprint(now, options);
  out.parts_ = std::move(now_parts);
  if (stats) stats->local = true;
  std::vector<float> g;
  for (const Window& r : regions) {  // cells whose mark may have changed
    const Window written = intersect(grown(r, m), grid.all());
    const Window win = intersect(grown(r, 2 * m), grid.all());
    g.assign(static_cast<std::size_t>(win.count()), 1e30f);
    for (std::int64_t k = 0; k < win.n[2]; ++k) {
      for (std::int64_t j = 0; j < win.n[1]; ++j) {
        for (std::int64_t i = 0; i < win.n[0]; ++i) {
          const std::int64_t gi = i + win.lo[0], gj = j + win.lo[1], gk = k + win.lo[2];
          const bool in_r = gi >= r.lo[0] && gi < r.lo[0] + r.n[0] && gj >= r.lo[1] &&
                            gj < r.lo[1] + r.n[1] && gk >= r.lo[2] && gk < r.lo[2] + r.n[2];
          if (in_r) continue;  // marked anew below
          if (out.cells_[static_cast<std::size_t>((gk * out.size_[1] + gj) * out.size_[0] + gi)] <
              0)
            g[static_cast<std::size_t>((k * win.n[1] + j) * win.n[0] + i)] = 0.0f;
        }
      }
    }
    mark(g, win, r, grid, now);
    for (int axis = 0; axis < 3; ++axis) transform_axis(g, win.n, axis);
    for (std::int64_t k = written.lo[2]; k < written.lo[2] + written.n[2]; ++k) {
      for (std::int64_t j = written.lo[1]; j < written.lo[1] + written.n[1]; ++j) {
        for (std::int64_t i = written.lo[0]; i < written.lo[0] + written.n[0]; ++i) {
          const float squared = g[static_cast<std::size_t>(
              ((k - win.lo[2]) * win.n[1] + (j - win.lo[1])) * win.n[0] + (i - win.lo[0]))];
          out.cells_[static_cast<std::size_t>((k * out.size_[1] + j) * out.size_[0] + i)] =
              stored_value(squared, grid, max_distance_);
        }
      }
    }
    if (stats) {
      stats->cells_computed += static_cast<std::uint64_t>(win.count());
      stats->cells_written += static_cast<std::uint64_t>(written.count());
    }
  }
  return out;
}

void DistanceField::write(std::ostream& out) const {
  detail::CheckedWriter w(out, kMagic, kVersion, fingerprint_);
  w.pod(resolution_);
  w.pod(padding_);
  w.pod(max_distance_);
  for (int a = 0; a < 3; ++a) w.pod(origin_[a]);
  for (const auto n : size_) w.pod(n);
  const bool empty_box = obstacles_box_.isEmpty();
  w.pod(static_cast<std::uint8_t>(empty_box ? 0 : 1));
  for (int a = 0; a < 3; ++a) w.pod(empty_box ? 0.0 : obstacles_box_.min()[a]);
  for (int a = 0; a < 3; ++a) w.pod(empty_box ? 0.0 : obstacles_box_.max()[a]);
  w.pod(static_cast<std::uint64_t>(parts_.size()));
  for (const auto& p : parts_) {
    w.pod(p.digest);
    for (int a = 0; a < 3; ++a) w.pod(p.box.min()[a]);
    for (int a = 0; a < 3; ++a) w.pod(p.box.max()[a]);
  }
  w.pod(static_cast<std::uint64_t>(cells_.size()));
  w.bytes(cells_.data(), cells_.size() * sizeof(float));
  w.finish();
}

DistanceField DistanceField::read(std::istream& in, const std::string& source,
                                  std::uint64_t expected) {
  detail::CheckedReader r(in, source, "distance field", kMagic, kVersion, expected);
  DistanceField field;
  field.fingerprint_ = r.fingerprint();
  r.get(field.resolution_);
  r.get(field.padding_);
  r.get(field.max_distance_);
  for (int a = 0; a < 3; ++a) r.get(field.origin_[a]);
  for (auto& n : field.size_) r.get(n);
  const auto has_box = r.pod<std::uint8_t>();
  Eigen::Vector3d lo, hi;
  for (int a = 0; a < 3; ++a) r.get(lo[a]);
  for (int a = 0; a < 3; ++a) r.get(hi[a]);
  if (has_box != 0) field.obstacles_box_ = Eigen::AlignedBox3d(lo, hi);
  constexpr std::uint64_t kPartBytes = sizeof(std::uint64_t) + 6 * sizeof(double);
  const auto part_count = r.pod<std::uint64_t>();
  if (part_count > r.body_left() / kPartBytes) throw r.fail("has a size that does not match");
  field.parts_.resize(part_count);
  for (auto& p : field.parts_) {
    r.get(p.digest);
    Eigen::Vector3d a, b;
    for (int k = 0; k < 3; ++k) r.get(a[k]);
    for (int k = 0; k < 3; ++k) r.get(b[k]);
    p.box = Eigen::AlignedBox3d(a, b);
  }
  const auto count = r.pod<std::uint64_t>();
  try {
    check_options({.resolution = field.resolution_,
                   .padding = field.padding_,
                   .max_distance = field.max_distance_});
  } catch (const InputError& e) {
    throw r.fail(std::string("has bad options (") + e.what() + ")");
  }
  if (!field.origin_.allFinite() || !lo.allFinite() || !hi.allFinite())
    throw r.fail("has a coordinate that is not finite");
  std::uint64_t cells = 1;
  for (const auto n : field.size_) {
    if (n < 0 || n > (std::int64_t{1} << 20)) throw r.fail("has an impossible grid size");
    cells *= static_cast<std::uint64_t>(n);
  }
  if (cells != count || (count > 0 && has_box == 0)) throw r.fail("has inconsistent sizes");
  // The cells must be in the stream before they are allocated.
  if (r.body_left() != count * sizeof(float))
    throw r.fail("has a size that does not match its grid");
  field.cells_.resize(count);
  r.bytes(field.cells_.data(), count * sizeof(float));
  r.finish();
  return field;
}

}  // namespace sightline::planning
