// Hole-keeping reconstructions: the planar slab (raster, contours, extrusion) and the closed
// surface of occupied voxels. No PCL here.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <unordered_map>
#include <unordered_set>

#include "reconstruction_internal.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_builders.hpp"
#include "sightline/geometry/mesh_io.hpp"

namespace sightline::perception {
namespace internal {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;
using geometry::Polygon2;
using geometry::TriangleMesh;

// ---- 2D occupancy raster ---------------------------------------------------------------------

class Raster {
 public:
  Raster(int nx, int ny)
      : nx_(nx), ny_(ny), cells_(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny), 0) {}
  [[nodiscard]] int nx() const { return nx_; }
  [[nodiscard]] int ny() const { return ny_; }
  [[nodiscard]] bool at(int i, int j) const {
    return i >= 0 && j >= 0 && i < nx_ && j < ny_ && cells_[index(i, j)] != 0;
  }
  void set(int i, int j, bool v) {
    if (i >= 0 && j >= 0 && i < nx_ && j < ny_) cells_[index(i, j)] = v ? 1 : 0;
  }

  // Morphological dilation / erosion with the 3x3 square.
  [[nodiscard]] Raster morph(bool dilate) const {
    Raster out(nx_, ny_);
    for (int i = 0; i < nx_; ++i) {
      for (int j = 0; j < ny_; ++j) {
        bool any = false, all = true;
        for (int di = -1; di <= 1; ++di) {
          for (int dj = -1; dj <= 1; ++dj) {
            const bool v = at(i + di, j + dj);
            any = any || v;
            all = all && v;
          }
        }
        out.set(i, j, dilate ? any : all);
      }
    }
    return out;
  }

  // Removes diagonal-only contacts (a 2x2 block with exactly one diagonal pair set) by setting
  // one more cell, so that every grid corner has zero or two boundary edges and the contours
  // are disjoint simple polygons ("well-composed" images).
  void make_well_composed() {
    for (int pass = 0; pass < 16; ++pass) {
      bool changed = false;
      for (int i = -1; i < nx_; ++i) {
        for (int j = -1; j < ny_; ++j) {
          const bool a = at(i, j), b = at(i + 1, j), c = at(i, j + 1), d = at(i + 1, j + 1);
          if (a && d && !b && !c) {
            set(i + 1, j, true);
            changed = true;
          } else if (b && c && !a && !d) {
            set(i, j, true);
            changed = true;
          }
        }
      }
      if (!changed) return;
    }
  }

 private:
  [[nodiscard]] std::size_t index(int i, int j) const {
    return static_cast<std::size_t>(i) * static_cast<std::size_t>(ny_) +
           static_cast<std::size_t>(j);
  }
  int nx_, ny_;
  std::vector<std::uint8_t> cells_;
};

using Corner = std::pair<int, int>;
using Loop = geometry::Polygon2;  // grid-corner coordinates
using geometry::signed_area;

// Boundary loops of the set cells, with the set cells on the left: outer contours
// counter-clockwise, holes clockwise. The raster must be well-composed.
std::vector<Loop> trace_contours(const Raster& r) {
  auto key = [&](int i, int j) {
    return static_cast<std::int64_t>(i + 1) * (r.ny() + 3) + (j + 1);
  };
  std::unordered_map<std::int64_t, Corner> next;  // corner -> the corner its outgoing edge ends at
  auto edge = [&](int i0, int j0, int i1, int j1) { next[key(i0, j0)] = {i1, j1}; };
  for (int i = 0; i < r.nx(); ++i) {
    for (int j = 0; j < r.ny(); ++j) {
      if (!r.at(i, j)) continue;
      if (!r.at(i, j - 1)) edge(i, j, i + 1, j);
      if (!r.at(i + 1, j)) edge(i + 1, j, i + 1, j + 1);
      if (!r.at(i, j + 1)) edge(i + 1, j + 1, i, j + 1);
      if (!r.at(i - 1, j)) edge(i, j + 1, i, j);
    }
  }
  std::vector<Loop> loops;
  std::unordered_set<std::int64_t> used;
  for (int i = 0; i <= r.nx(); ++i) {
    for (int j = 0; j <= r.ny(); ++j) {
      const auto start = key(i, j);
      if (!next.contains(start) || used.contains(start)) continue;
      Loop loop;
      Corner c{i, j};
      while (!used.contains(key(c.first, c.second))) {
        used.insert(key(c.first, c.second));
        loop.emplace_back(c.first, c.second);
        c = next.at(key(c.first, c.second));
      }
      loops.push_back(std::move(loop));
    }
  }
  return loops;
}

Loop drop_collinear(const Loop& loop) {
  Loop out;
  const std::size_t n = loop.size();
  for (std::size_t k = 0; k < n; ++k) {
    const Vector2d& prev = loop[(k + n - 1) % n];
    const Vector2d& p = loop[k];
    const Vector2d& nextp = loop[(k + 1) % n];
    const Vector2d d1 = p - prev, d2 = nextp - p;
    if (std::abs(d1.x() * d2.y() - d1.y() * d2.x()) > 1e-12) out.push_back(p);
  }
  return out;
}

// Douglas-Peucker on the open chain loop[first..last] (indices modulo the size).
void douglas_peucker(const Loop& loop, std::size_t first, std::size_t last, double tolerance,
                     std::vector<bool>& keep) {
  const std::size_t n = loop.size();
  if ((last + n - first) % n < 2) return;
  const Vector2d a = loop[first % n], b = loop[last % n];
  const Vector2d ab = b - a;
  double worst = -1.0;
  std::size_t worst_k = first;
  for (std::size_t k = first + 1; k < (first < last ? last : last + n); ++k) {
    const Vector2d p = loop[k % n];
    const double len = ab.norm();
    const double d =
        len > 0.0 ? std::abs(ab.x() * (p - a).y() - ab.y() * (p - a).x()) / len : (p - a).norm();
    if (d > worst) {
      worst = d;
      worst_k = k;
    }
  }
  if (worst > tolerance) {
    keep[worst_k % n] = true;
    douglas_peucker(loop, first, worst_k, tolerance, keep);
    douglas_peucker(loop, worst_k, last, tolerance, keep);
  }
}

Loop simplify(const Loop& loop, double tolerance) {
  const std::size_t n = loop.size();
  if (n <= 4) return loop;
  std::size_t far = 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((loop[k] - loop[0]).squaredNorm() > (loop[far] - loop[0]).squaredNorm()) far = k;
  }
  std::vector<bool> keep(n, false);
  keep[0] = keep[far] = true;
  douglas_peucker(loop, 0, far, tolerance, keep);
  douglas_peucker(loop, far, n, tolerance, keep);
  Loop out;
  for (std::size_t k = 0; k < n; ++k) {
    if (keep[k]) out.push_back(loop[k]);
  }
  return out.size() >= 3 ? out : loop;
}

double cross(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

bool on_segment(const Vector2d& p, const Vector2d& a, const Vector2d& b) {
  return std::min(a.x(), b.x()) <= p.x() && p.x() <= std::max(a.x(), b.x()) &&
         std::min(a.y(), b.y()) <= p.y() && p.y() <= std::max(a.y(), b.y());
}

// Closed segments ab and cd touch or cross.
bool segments_meet(const Vector2d& a, const Vector2d& b, const Vector2d& c, const Vector2d& d) {
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a), d3 = cross(d - c, a - c),
               d4 = cross(d - c, b - c);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
    return true;
  return (d1 == 0 && on_segment(c, a, b)) || (d2 == 0 && on_segment(d, a, b)) ||
         (d3 == 0 && on_segment(a, c, d)) || (d4 == 0 && on_segment(b, c, d));
}

// No two edges of the loops meet except consecutive edges of one loop at their shared vertex.
bool loops_are_simple_and_disjoint(const std::vector<Loop>& loops) {
  struct Edge {
    Vector2d a, b;
    std::size_t loop, k;
  };
  std::vector<Edge> edges;
  for (std::size_t l = 0; l < loops.size(); ++l) {
    for (std::size_t k = 0; k < loops[l].size(); ++k) {
      edges.push_back({loops[l][k], loops[l][(k + 1) % loops[l].size()], l, k});
    }
  }
  for (std::size_t e = 0; e < edges.size(); ++e) {
    for (std::size_t f = e + 1; f < edges.size(); ++f) {
      const Edge& x = edges[e];
      const Edge& y = edges[f];
      if (x.loop == y.loop) {
        const std::size_t n = loops[x.loop].size();
        if ((x.k + 1) % n == y.k || (y.k + 1) % n == x.k) continue;  // neighbours share a vertex
      }
      if (segments_meet(x.a, x.b, y.a, y.b)) return false;
    }
  }
  return true;
}

bool inside(const Loop& polygon, const Vector2d& p) {
  bool in = false;
  for (std::size_t k = 0, m = polygon.size() - 1; k < polygon.size(); m = k++) {
    const Vector2d& a = polygon[k];
    const Vector2d& b = polygon[m];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      in = !in;
    }
  }
  return in;
}

// The angle in [0, pi/2) whose rotated axes give the smallest bounding rectangle: aligns the
// raster with the edges of rectangular panels, so their contours have no staircases.
double best_raster_angle(const std::vector<Vector2d>& uv) {
  double best_angle = 0.0, best_area = std::numeric_limits<double>::infinity();
  constexpr int kSteps = 90;
  for (int s = 0; s < kSteps; ++s) {
    const double angle = 0.5 * std::numbers::pi * s / kSteps;
    const double c = std::cos(angle), sn = std::sin(angle);
    Eigen::AlignedBox2d box;
    for (const auto& p : uv) box.extend(Vector2d(c * p.x() + sn * p.y(), -sn * p.x() + c * p.y()));
    const double area = box.volume();
    if (area < best_area - 1e-12) {
      best_area = area;
      best_angle = angle;
    }
  }
  return best_angle;
}

double quantile(std::vector<double> values, double q) {
  const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(values.size() - 1));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[static_cast<std::size_t>(k)];
}

}  // namespace

PrincipalFrame principal_frame(const std::vector<Vector3d>& points) {
  PrincipalFrame f;
  for (const auto& p : points) f.mean += p;
  f.mean /= static_cast<double>(std::max<std::size_t>(points.size(), 1));
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points) cov += (p - f.mean) * (p - f.mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  f.axes = eig.eigenvectors();  // ascending eigenvalues: col(0) least spread
  if (f.axes.determinant() < 0.0) f.axes.col(0) = -f.axes.col(0);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const auto& p : points) {
    const Vector3d q = f.axes.transpose() * (p - f.mean);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  f.extents = points.empty() ? Vector3d::Zero() : Vector3d(hi - lo);
  return f;
}

TriangleMesh slab_mesh(const std::vector<Vector3d>& points, const SceneBuildOptions& options,
                       const std::vector<Vector3d>& sensor_origins_W) {
  const PrincipalFrame frame = principal_frame(points);
  const Vector3d n = frame.axes.col(0);
  // In-plane axes, turned to the best raster angle.
  std::vector<Vector2d> uv;
  uv.reserve(points.size());
  std::vector<double> w;
  w.reserve(points.size());
  for (const auto& p : points) {
    const Vector3d q = frame.axes.transpose() * (p - frame.mean);
    uv.emplace_back(q.y(), q.z());
    w.push_back(q.x());
  }
  const double angle = best_raster_angle(uv);
  const double c = std::cos(angle), s = std::sin(angle);
  const Vector3d a = c * frame.axes.col(1) + s * frame.axes.col(2);
  const Vector3d b = n.cross(a);  // (a, b, n) right-handed
  Eigen::AlignedBox2d box;
  for (const auto& p : points)
    box.extend(Vector2d((p - frame.mean).dot(a), (p - frame.mean).dot(b)));

  // Thickness: the measured spread (robust quantiles), or, for a surface seen from one side,
  // min_slab_thickness behind it as seen from the sensors.
  const double lo = quantile(w, 0.02), hi = quantile(w, 0.98);
  double w0 = lo, w1 = hi;
  if (hi - lo < options.min_slab_thickness) {
    const double mid = quantile(w, 0.5);
    double towards_sensors = 0.0;
    for (const auto& o : sensor_origins_W) towards_sensors += (o - frame.mean).normalized().dot(n);
    if (towards_sensors >= 0.0) {
      w1 = mid;
      w0 = mid - options.min_slab_thickness;
    } else {
      w0 = mid;
      w1 = mid + options.min_slab_thickness;
    }
  }

  const double cell = std::max(1.0, options.slab_cell_factor) * options.voxel;
  constexpr int kPad = 3;
  const Vector2d origin = box.min() - Vector2d::Constant(kPad * cell);
  const int nx = static_cast<int>(std::ceil(box.sizes().x() / cell)) + 2 * kPad + 1;
  const int ny = static_cast<int>(std::ceil(box.sizes().y() / cell)) + 2 * kPad + 1;
  if (static_cast<double>(nx) * ny > 4.0e7) {
    throw InputError("slab reconstruction: the object is too large for the raster cell (" +
                     std::to_string(nx) + " x " + std::to_string(ny) + " cells)");
  }
  Raster raster(nx, ny);
  for (const auto& p : points) {
    const Vector2d q((p - frame.mean).dot(a), (p - frame.mean).dot(b));
    const Vector2d g = (q - origin) / cell;
    raster.set(static_cast<int>(std::floor(g.x())), static_cast<int>(std::floor(g.y())), true);
  }
  // Closing by one cell bridges sampling gaps; openings wider than two cells survive.
  raster = raster.morph(true).morph(false);
  raster.make_well_composed();

  std::vector<Loop> loops = trace_contours(raster);
  for (auto& l : loops) l = drop_collinear(l);
  // Tiny specks (less than two cells) are noise.
  std::erase_if(loops,
                [](const Loop& l) { return l.size() < 3 || std::abs(signed_area(l)) < 2.0; });
  std::vector<Loop> simplified;
  for (const auto& l : loops) simplified.push_back(simplify(l, 0.75));
  if (loops_are_simple_and_disjoint(simplified)) loops = std::move(simplified);

  std::vector<std::size_t> outers;
  for (std::size_t k = 0; k < loops.size(); ++k) {
    if (signed_area(loops[k]) > 0.0) outers.push_back(k);
  }
  if (outers.empty()) throw InputError("slab reconstruction: no contour found");
  std::vector<std::vector<Polygon2>> holes(loops.size());
  for (std::size_t k = 0; k < loops.size(); ++k) {
    if (signed_area(loops[k]) >= 0.0) continue;
    std::size_t owner = loops.size();
    for (const std::size_t o : outers) {
      if (inside(loops[o], loops[k][0]) &&
          (owner == loops.size() || signed_area(loops[o]) < signed_area(loops[owner]))) {
        owner = o;
      }
    }
    if (owner == loops.size()) continue;  // cannot happen for a traced raster; ignore the loop
    holes[owner].push_back(loops[k]);
  }

  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();  // raster coordinates (in cells) -> world
  X.linear().col(0) = a;
  X.linear().col(1) = b;
  X.linear().col(2) = n;
  X.translation() = frame.mean + origin.x() * a + origin.y() * b;
  auto to_metres = [&](const Loop& l) {
    Polygon2 p;
    for (const auto& v : l) p.push_back(v * cell);
    return p;
  };
  TriangleMesh mesh;
  for (const std::size_t o : outers) {
    std::vector<Polygon2> metric_holes;
    for (const auto& h : holes[o]) metric_holes.push_back(to_metres(h));
    geometry::append(mesh,
                     geometry::transformed(
                         geometry::extrude_polygon(to_metres(loops[o]), metric_holes, w0, w1), X));
  }
  return mesh;
}

namespace {

struct VoxelKey {
  int x, y, z;
  bool operator==(const VoxelKey&) const = default;
};
struct VoxelHash {
  std::size_t operator()(const VoxelKey& k) const {
    return (static_cast<std::size_t>(k.x) * 73856093u) ^
           (static_cast<std::size_t>(k.y) * 19349663u) ^
           (static_cast<std::size_t>(k.z) * 83492791u);
  }
};
using VoxelSet = std::unordered_set<VoxelKey, VoxelHash>;

// Adds voxels until no 2x2x2 block holds a critical configuration (a face square with only a
// diagonal pair set, or only two opposite corners set or unset), so the voxels' boundary is a
// 2-manifold (Latecki's well-composed sets); adding is conservative for an occluder.
void make_well_composed(VoxelSet& voxels) {
  for (int pass = 0; pass < 32; ++pass) {
    std::vector<VoxelKey> add;
    std::unordered_set<VoxelKey, VoxelHash> blocks;  // block origins to examine
    for (const auto& v : voxels) {
      for (int dx = -1; dx <= 0; ++dx)
        for (int dy = -1; dy <= 0; ++dy)
          for (int dz = -1; dz <= 0; ++dz) blocks.insert({v.x + dx, v.y + dy, v.z + dz});
    }
    for (const auto& o : blocks) {
      std::array<bool, 8> set{};
      int count = 0;
      for (int k = 0; k < 8; ++k) {
        set[static_cast<std::size_t>(k)] =
            voxels.contains({o.x + (k & 1), o.y + ((k >> 1) & 1), o.z + ((k >> 2) & 1)});
        count += set[static_cast<std::size_t>(k)] ? 1 : 0;
      }
      auto corner = [&](int k) {
        return VoxelKey{o.x + (k & 1), o.y + ((k >> 1) & 1), o.z + ((k >> 2) & 1)};
      };
      bool fixed = false;
      // Face squares: the 6 faces of the block, each 4 corner indices in cyclic order.
      static const int faces[6][4] = {{0, 1, 3, 2}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                      {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 3, 7, 5}};
      for (const auto& f : faces) {
        const bool s0 = set[static_cast<std::size_t>(f[0])],
                   s1 = set[static_cast<std::size_t>(f[1])];
        const bool s2 = set[static_cast<std::size_t>(f[2])],
                   s3 = set[static_cast<std::size_t>(f[3])];
        if (s0 && s2 && !s1 && !s3) {
          add.push_back(corner(f[1]));
          fixed = true;
          break;
        }
        if (s1 && s3 && !s0 && !s2) {
          add.push_back(corner(f[0]));
          fixed = true;
          break;
        }
      }
      if (fixed) continue;
      for (int k = 0; k < 8 && !fixed; ++k) {
        const int opposite = 7 - k;
        if (count == 2 && set[static_cast<std::size_t>(k)] &&
            set[static_cast<std::size_t>(opposite)]) {
          add.push_back(corner(k ^ 1));
          fixed = true;
        } else if (count == 6 && !set[static_cast<std::size_t>(k)] &&
                   !set[static_cast<std::size_t>(opposite)]) {
          add.push_back(corner(k));
          fixed = true;
        }
      }
    }
    if (add.empty()) return;
    for (const auto& v : add) voxels.insert(v);
  }
}

}  // namespace

TriangleMesh voxel_mesh(const std::vector<Vector3d>& points, double cell) {
  VoxelSet voxels;
  for (const auto& p : points) {
    voxels.insert({static_cast<int>(std::floor(p.x() / cell)),
                   static_cast<int>(std::floor(p.y() / cell)),
                   static_cast<int>(std::floor(p.z() / cell))});
  }
  make_well_composed(voxels);
  TriangleMesh mesh;
  std::unordered_map<VoxelKey, std::uint32_t, VoxelHash> vertex_of;  // grid corner -> vertex
  auto vertex = [&](int x, int y, int z) {
    const VoxelKey k{x, y, z};
    auto [it, added] = vertex_of.try_emplace(k, static_cast<std::uint32_t>(mesh.vertices.size()));
    if (added) mesh.vertices.emplace_back(x * cell, y * cell, z * cell);
    return it->second;
  };
  // For each axis and side, the face's four corners counter-clockwise seen from outside.
  for (const auto& v : voxels) {
    for (int axis = 0; axis < 3; ++axis) {
      for (int side = 0; side < 2; ++side) {
        VoxelKey nb = v;
        (axis == 0 ? nb.x : axis == 1 ? nb.y : nb.z) += side == 0 ? -1 : 1;
        if (voxels.contains(nb)) continue;
        const int u = (axis + 1) % 3, w = (axis + 2) % 3;
        std::array<int, 3> base{v.x, v.y, v.z};
        base[static_cast<std::size_t>(axis)] += side;
        auto at = [&](int du, int dw) {
          std::array<int, 3> c = base;
          c[static_cast<std::size_t>(u)] += du;
          c[static_cast<std::size_t>(w)] += dw;
          return vertex(c[0], c[1], c[2]);
        };
        // (u, w, axis) is right-handed: counter-clockwise in (u, w) faces +axis.
        std::array<std::uint32_t, 4> q{at(0, 0), at(1, 0), at(1, 1), at(0, 1)};
        if (side == 0) std::swap(q[1], q[3]);
        mesh.triangles.push_back({q[0], q[1], q[2]});
        mesh.triangles.push_back({q[0], q[2], q[3]});
      }
    }
  }
  return mesh;
}

}  // namespace internal
}  // namespace sightline::perception
