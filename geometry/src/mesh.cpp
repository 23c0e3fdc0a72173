#include "sightline/geometry/mesh.hpp"

#include <algorithm>
#include <map>
#include <numeric>
#include <utility>

namespace sightline::geometry {

Eigen::AlignedBox3d bounding_box(const TriangleMesh& mesh) {
  Eigen::AlignedBox3d box;
  for (const auto& v : mesh.vertices) box.extend(v);
  return box;
}

bool is_closed(const TriangleMesh& mesh) {
  if (mesh.triangles.empty()) return false;
  // Directed edge counts: closed and consistently oriented iff each directed edge appears once
  // and its reverse once.
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      ++directed[{t[static_cast<std::size_t>(k)], t[static_cast<std::size_t>((k + 1) % 3)]}];
    }
  }
  return std::all_of(directed.begin(), directed.end(), [&](const auto& entry) {
    if (entry.second != 1) return false;
    const auto reverse = directed.find({entry.first.second, entry.first.first});
    return reverse != directed.end() && reverse->second == 1;
  });
}

double signed_volume(const TriangleMesh& mesh) {
  double six_v = 0.0;
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    six_v += mesh.corner(f, 0).dot(mesh.corner(f, 1).cross(mesh.corner(f, 2)));
  }
  return six_v / 6.0;
}

TriangleMesh transformed(const TriangleMesh& mesh, const Eigen::Isometry3d& X) {
  TriangleMesh out = mesh;
  for (auto& v : out.vertices) v = X * v;
  return out;
}

void append(TriangleMesh& a, const TriangleMesh& b) {
  const auto offset = static_cast<std::uint32_t>(a.vertices.size());
  a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (const auto& t : b.triangles)
    a.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
}

std::vector<TriangleMesh> connected_parts(const TriangleMesh& mesh) {
  // Union-find over vertices, joined by every triangle.
  std::vector<std::uint32_t> parent(mesh.vertices.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto root = [&](std::uint32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (const auto& t : mesh.triangles) {
    for (int k = 1; k < 3; ++k) parent[root(t[static_cast<std::size_t>(k)])] = root(t[0]);
  }
  std::map<std::uint32_t, std::size_t> part_of_root;  // root vertex -> part index
  std::vector<TriangleMesh> parts;
  std::vector<std::map<std::uint32_t, std::uint32_t>> renumber;
  for (const auto& t : mesh.triangles) {
    const auto [it, added] = part_of_root.emplace(root(t[0]), parts.size());
    if (added) {
      parts.emplace_back();
      renumber.emplace_back();
    }
    TriangleMesh& part = parts[it->second];
    auto& index = renumber[it->second];
    std::array<std::uint32_t, 3> local{};
    for (std::size_t k = 0; k < 3; ++k) {
      const auto [v, fresh] = index.emplace(t[k], static_cast<std::uint32_t>(part.vertices.size()));
      if (fresh) part.vertices.push_back(mesh.vertices[t[k]]);
      local[k] = v->second;
    }
    part.triangles.push_back(local);
  }
  return parts;
}

}  // namespace sightline::geometry
