#include "sightline/perception/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "sightline/geometry/error.hpp"

namespace sightline::perception {
namespace {

using Eigen::Vector3d;

// A small bounding-volume hierarchy over the scene's triangles. Written here rather than
// reusing geometry's CGAL AABB tree, which is internal to geometry; median splits are enough for
// scenes of a few thousand triangles.
class TriangleCaster {
 public:
  explicit TriangleCaster(const std::vector<geometry::TriangleMesh>& scene) {
    for (const auto& mesh : scene) {
      for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
        triangles_.push_back({mesh.corner(f, 0), mesh.corner(f, 1), mesh.corner(f, 2)});
      }
    }
    order_.resize(triangles_.size());
    std::iota(order_.begin(), order_.end(), std::size_t{0});
    if (!triangles_.empty()) {
      nodes_.emplace_back();
      build(0, 0, triangles_.size());
    }
  }

  // Distance t along o + t d (d need not be unit) to the nearest hit with t > 0, or +inf.
  [[nodiscard]] double cast(const Vector3d& o, const Vector3d& d) const {
    double best = std::numeric_limits<double>::infinity();
    if (nodes_.empty()) return best;
    const Vector3d inv = d.cwiseInverse();
    std::size_t stack[64];
    std::size_t top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& node = nodes_[stack[--top]];
      if (!hits_box(node.box, o, inv, best)) continue;
      if (node.count > 0) {
        for (std::size_t i = node.first; i < node.first + node.count; ++i) {
          best = std::min(best, hit_triangle(triangles_[order_[i]], o, d));
        }
      } else {
        stack[top++] = node.left;
        stack[top++] = node.left + 1;
      }
    }
    return best;
  }

 private:
  struct Triangle {
    Vector3d a, b, c;
  };
  struct Node {
    Eigen::AlignedBox3d box;
    std::size_t first = 0, count = 0;  // leaf: triangles order_[first, first + count)
    std::size_t left = 0;              // inner: children left, left + 1
  };

  Vector3d centroid(std::size_t t) const {
    return (triangles_[t].a + triangles_[t].b + triangles_[t].c) / 3.0;
  }

  void build(std::size_t slot, std::size_t first, std::size_t last) {
    Eigen::AlignedBox3d box;
    Eigen::AlignedBox3d centres;
    for (std::size_t i = first; i < last; ++i) {
      const Triangle& t = triangles_[order_[i]];
      box.extend(t.a).extend(t.b).extend(t.c);
      centres.extend(centroid(order_[i]));
    }
    nodes_[slot].box = box;
    constexpr std::size_t kLeafSize = 4;
    if (last - first <= kLeafSize) {
      nodes_[slot].first = first;
      nodes_[slot].count = last - first;
      return;
    }
    int axis = 0;
    centres.sizes().maxCoeff(&axis);
    const std::size_t mid = (first + last) / 2;
    const auto begin = order_.begin();
    std::nth_element(
        begin + static_cast<std::ptrdiff_t>(first), begin + static_cast<std::ptrdiff_t>(mid),
        begin + static_cast<std::ptrdiff_t>(last),
        [&](std::size_t p, std::size_t q) { return centroid(p)[axis] < centroid(q)[axis]; });
    const std::size_t left = nodes_.size();
    nodes_[slot].left = left;
    nodes_.emplace_back();
    nodes_.emplace_back();
    build(left, first, mid);
    build(left + 1, mid, last);
  }

  static bool hits_box(const Eigen::AlignedBox3d& box, const Vector3d& o, const Vector3d& inv,
                       double t_max) {
    double t0 = 0.0, t1 = t_max;
    for (int k = 0; k < 3; ++k) {
      double near = (box.min()[k] - o[k]) * inv[k];
      double far = (box.max()[k] - o[k]) * inv[k];
      if (near > far) std::swap(near, far);
      if (std::isnan(near) || std::isnan(far)) {  // ray parallel to the slab, origin on its plane
        if (o[k] < box.min()[k] || o[k] > box.max()[k]) return false;
        continue;
      }
      t0 = std::max(t0, near);
      t1 = std::min(t1, far);
      if (t0 > t1) return false;
    }
    return true;
  }

  // Moeller-Trumbore; both sides of the face.
  static double hit_triangle(const Triangle& t, const Vector3d& o, const Vector3d& d) {
    const Vector3d e1 = t.b - t.a, e2 = t.c - t.a;
    const Vector3d p = d.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-18) return std::numeric_limits<double>::infinity();
    const double inv = 1.0 / det;
    const Vector3d s = o - t.a;
    const double u = s.dot(p) * inv;
    if (u < 0.0 || u > 1.0) return std::numeric_limits<double>::infinity();
    const Vector3d q = s.cross(e1);
    const double v = d.dot(q) * inv;
    if (v < 0.0 || u + v > 1.0) return std::numeric_limits<double>::infinity();
    const double dist = e2.dot(q) * inv;
    return dist > 1e-12 ? dist : std::numeric_limits<double>::infinity();
  }

  std::vector<Triangle> triangles_;
  std::vector<std::size_t> order_;
  std::vector<Node> nodes_;
};

// splitmix64: a per-pixel random stream that depends only on (seed, pixel), so the result does
// not depend on the order pixels are processed in.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

double uniform(std::uint64_t& state) {
  state = mix(state);
  return static_cast<double>(state >> 11) * (1.0 / 9007199254740992.0);  // [0, 1)
}

double gaussian(std::uint64_t& state) {  // Box-Muller
  const double u1 = std::max(uniform(state), 1e-300);
  const double u2 = uniform(state);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
}

void check_camera(const DepthCamera& c) {
  auto bad = [](const std::string& what) { throw InputError("depth camera: " + what); };
  if (c.width == 0 || c.height == 0) bad("width and height must be positive");
  if (c.width * c.height > 100'000'000) bad("more than 1e8 pixels");
  if (!(c.fx > 0.0) || !(c.fy > 0.0) || !std::isfinite(c.fx) || !std::isfinite(c.fy))
    bad("fx and fy must be positive");
  if (!std::isfinite(c.cx) || !std::isfinite(c.cy)) bad("cx and cy must be finite");
  if (!(c.min_range >= 0.0) || !(c.max_range > c.min_range) || !std::isfinite(c.max_range)) {
    bad("the range needs 0 <= min < max (finite)");
  }
  if (!(c.noise_sigma >= 0.0) || !(c.noise_quadratic >= 0.0) || !std::isfinite(c.noise_sigma) ||
      !std::isfinite(c.noise_quadratic)) {
    bad("noise must be finite and non-negative");
  }
  if (!(c.dropout >= 0.0 && c.dropout <= 1.0)) bad("dropout must be in [0, 1]");
}

}  // namespace

Scan simulate_scan(const std::vector<geometry::TriangleMesh>& scene, const DepthCamera& camera,
                   const Eigen::Isometry3d& X_WC) {
  check_camera(camera);
  if (!X_WC.matrix().allFinite()) throw InputError("depth camera: the pose is not finite");
  const TriangleCaster caster(scene);
  Scan scan;
  scan.X_WS = X_WC;
  scan.width = camera.width;
  scan.height = camera.height;
  scan.points_in = camera.width * camera.height;
  scan.points_W.assign(scan.points_in,
                       Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  const Vector3d o_W = X_WC.translation();
  const Eigen::Matrix3d R_WC = X_WC.linear();
  for (std::size_t v = 0; v < camera.height; ++v) {
    for (std::size_t u = 0; u < camera.width; ++u) {
      const std::size_t index = v * camera.width + u;
      // Ray with unit depth: the hit parameter is the depth z in C.
      const Vector3d d_C((static_cast<double>(u) - camera.cx) / camera.fx,
                         (static_cast<double>(v) - camera.cy) / camera.fy, 1.0);
      double z = caster.cast(o_W, R_WC * d_C);
      if (!std::isfinite(z)) continue;
      std::uint64_t state = mix(camera.seed ^ mix(index));
      if (camera.dropout > 0.0 && uniform(state) < camera.dropout) continue;
      const double sigma = camera.noise_sigma + camera.noise_quadratic * z * z;
      if (sigma > 0.0) z += sigma * gaussian(state);
      if (z < camera.min_range || z > camera.max_range) continue;
      scan.points_W[index] = (o_W + R_WC * (z * d_C)).cast<float>();
    }
  }
  return scan;
}

Eigen::Isometry3d look_at(const Eigen::Vector3d& eye_W, const Eigen::Vector3d& at_W,
                          const Eigen::Vector3d& up_W) {
  const Vector3d z = at_W - eye_W;
  if (z.norm() < 1e-12) throw InputError("look_at: the eye is at the point looked at");
  const Vector3d zn = z.normalized();
  Vector3d x = zn.cross(up_W);  // right = forward x up, so that -y (image up) is near up_W
  if (x.norm() < 1e-9 * std::max(1.0, up_W.norm()))
    throw InputError("look_at: the view direction is parallel to up");
  x.normalize();
  const Vector3d y = zn.cross(x);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear().col(0) = x;
  X.linear().col(1) = y;
  X.linear().col(2) = zn;
  X.translation() = eye_W;
  return X;
}

}  // namespace sightline::perception
