#include "sightline/geometry/mesh_builders.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <cmath>
#include <list>
#include <string>

#include "cgal_internal.hpp"
#include "sightline/geometry/error.hpp"

namespace sightline::geometry {
namespace {

using K = internal::Kernel;
struct FaceInfo {
  int nesting = -1;  // depth below the outer boundary; odd = inside the region
};
using Vb = CGAL::Triangulation_vertex_base_with_info_2<std::uint32_t, K>;
using Fbb = CGAL::Triangulation_face_base_with_info_2<FaceInfo, K>;
using Fb = CGAL::Constrained_triangulation_face_base_2<K, Fbb>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;

// Flood fill from the infinite face, crossing a constraint raises the nesting level (the
// classic CGAL "polygon with holes" domain marking).
void mark_nesting(Cdt& cdt) {
  std::list<Cdt::Edge> border;
  auto flood = [&](Cdt::Face_handle start, int level) {
    if (start->info().nesting != -1) return;
    std::list<Cdt::Face_handle> queue{start};
    while (!queue.empty()) {
      Cdt::Face_handle f = queue.front();
      queue.pop_front();
      if (f->info().nesting != -1) continue;
      f->info().nesting = level;
      for (int i = 0; i < 3; ++i) {
        Cdt::Face_handle n = f->neighbor(i);
        if (n->info().nesting != -1) continue;
        if (cdt.is_constrained({f, i})) {
          border.push_back({f, i});
        } else {
          queue.push_back(n);
        }
      }
    }
  };
  flood(cdt.infinite_face(), 0);
  while (!border.empty()) {
    const Cdt::Edge e = border.front();
    border.pop_front();
    Cdt::Face_handle n = e.first->neighbor(e.second);
    if (n->info().nesting == -1) flood(n, e.first->info().nesting + 1);
  }
}

}  // namespace

double signed_area(const Polygon2& polygon) {
  double twice = 0.0;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const auto& a = polygon[i];
    const auto& b = polygon[(i + 1) % polygon.size()];
    twice += a.x() * b.y() - a.y() * b.x();
  }
  return twice / 2.0;
}

TriangleMesh make_box(const Eigen::Vector3d& min, const Eigen::Vector3d& max) {
  if (!((max.array() > min.array()).all())) throw InputError("make_box: max must exceed min");
  const Polygon2 rectangle{
      {min.x(), min.y()}, {max.x(), min.y()}, {max.x(), max.y()}, {min.x(), max.y()}};
  return extrude_polygon(rectangle, {}, min.z(), max.z());
}

TriangleMesh extrude_polygon(const Polygon2& outer, const std::vector<Polygon2>& holes,
                             double z_min, double z_max) {
  if (!(z_max > z_min)) {
    throw InputError("extrude_polygon: z_max = " + std::to_string(z_max) +
                     " must exceed z_min = " + std::to_string(z_min));
  }
  TriangleMesh mesh;
  Cdt cdt;
  // Rings with their orientation fixed: the outer boundary counter-clockwise and holes
  // clockwise, so the region is always on the left of an edge.
  std::vector<std::vector<std::uint32_t>> rings;
  auto add_ring = [&](Polygon2 ring, bool outer_ring) {
    if (ring.size() < 3 || std::abs(signed_area(ring)) <= 0.0) {
      throw InputError(std::string("extrude_polygon: ") + (outer_ring ? "outer boundary" : "hole") +
                       " needs three or more vertices and a non-zero area");
    }
    if ((signed_area(ring) > 0.0) != outer_ring) std::reverse(ring.begin(), ring.end());
    std::vector<std::uint32_t> ids;
    std::vector<Cdt::Vertex_handle> handles;
    for (const auto& p : ring) {
      const auto id = static_cast<std::uint32_t>(mesh.vertices.size());
      mesh.vertices.emplace_back(p.x(), p.y(), z_min);
      Cdt::Vertex_handle h = cdt.insert(K::Point_2(p.x(), p.y()));
      h->info() = id;
      handles.push_back(h);
      ids.push_back(id);
    }
    for (std::size_t i = 0; i < handles.size(); ++i) {
      cdt.insert_constraint(handles[i], handles[(i + 1) % handles.size()]);
    }
    rings.push_back(std::move(ids));
  };
  add_ring(outer, true);
  for (const auto& hole : holes) add_ring(hole, false);
  if (cdt.number_of_vertices() != mesh.vertices.size()) {
    throw InputError(
        "extrude_polygon: repeated vertices or crossing edges in the outline or holes");
  }
  mark_nesting(cdt);

  const auto bottom_count = static_cast<std::uint32_t>(mesh.vertices.size());
  for (std::uint32_t i = 0; i < bottom_count; ++i) {
    Eigen::Vector3d top = mesh.vertices[i];
    top.z() = z_max;
    mesh.vertices.push_back(top);
  }
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (f->info().nesting % 2 != 1) continue;
    const std::uint32_t a = f->vertex(0)->info(), b = f->vertex(1)->info(),
                        c = f->vertex(2)->info();
    mesh.triangles.push_back({a + bottom_count, b + bottom_count, c + bottom_count});  // top, +z
    mesh.triangles.push_back({a, c, b});                                               // bottom
  }
  for (const auto& ring : rings) {
    for (std::size_t i = 0; i < ring.size(); ++i) {
      const std::uint32_t a = ring[i], b = ring[(i + 1) % ring.size()];
      // The region lies left of a->b, so the outward normal points right: (b-a) x z.
      mesh.triangles.push_back({a, b, b + bottom_count});
      mesh.triangles.push_back({a, b + bottom_count, a + bottom_count});
    }
  }
  return mesh;
}

}  // namespace sightline::geometry
