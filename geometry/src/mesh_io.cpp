// Mesh readers, writers and validation. CGAL's polygon-soup readers (PLY, OBJ, STL) and soup
// repair do the work; ASCII OFF is read here (see read_off); this file adds the checks and the
// diagnostics.

#include "sightline/geometry/mesh_io.hpp"

#include <CGAL/IO/OBJ.h>
#include <CGAL/IO/PLY.h>
#include <CGAL/IO/STL.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "cgal_internal.hpp"
#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/limits.hpp"

namespace sightline::geometry {
namespace {

namespace PMP = CGAL::Polygon_mesh_processing;
using internal::Point3;
using SurfaceMesh = CGAL::Surface_mesh<Point3>;
using Polygons = std::vector<std::vector<std::size_t>>;

std::string plural(std::size_t n, const std::string& word) {
  if (n == 1) return "1 " + word;
  const bool ex =
      word.size() >= 2 && word.compare(word.size() - 2, 2, "ex") == 0;  // vertex -> vertices
  return std::to_string(n) + " " + (ex ? word.substr(0, word.size() - 2) + "ices" : word + "s");
}

void add(ValidatedMesh& out, MeshDiagnostic::Kind kind, std::string_view source,
         const std::string& what) {
  out.diagnostics.push_back({kind, std::string(source) + ": " + what});
}

// Drops repeated consecutive indices; returns false if fewer than three distinct remain.
bool clean_polygon(std::vector<std::size_t>& polygon) {
  std::vector<std::size_t> cleaned;
  for (std::size_t v : polygon) {
    if (cleaned.empty() || cleaned.back() != v) cleaned.push_back(v);
  }
  while (cleaned.size() > 1 && cleaned.front() == cleaned.back()) cleaned.pop_back();
  polygon = std::move(cleaned);
  return std::set<std::size_t>(polygon.begin(), polygon.end()).size() >= 3 &&
         polygon.size() == std::set<std::size_t>(polygon.begin(), polygon.end()).size();
}

// Ear clipping costs O(n^2) per polygon; faces with more vertices are refused.
constexpr std::size_t kMaxPolygonVertices = 4096;

// Ear clipping of one polygon, in the plane of its Newell normal, keeping its winding. Written
// here because CGAL 5.5's triangulate_faces, given a polygon that folds over itself in its
// projection, returned invalid meshes and read through a null pointer inside its constrained
// triangulation (found by fuzz_mesh); ear clipping always ends with n - 2 triangles. Where no
// ear is left (a self-overlapping remainder) the rest is fanned: the triangles may overlap, and
// the mesh checks after this see the surface as it is.
std::vector<std::vector<std::size_t>> triangulate_polygon(const std::vector<Point3>& points,
                                                          const std::vector<std::size_t>& polygon) {
  const auto at = [&](std::size_t v) { return internal::to_eigen(points[polygon[v]]); };
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < polygon.size(); ++i)
    normal += at(i).cross(at((i + 1) % polygon.size()));
  const Eigen::Vector3d u = normal.unitOrthogonal(), v = normal.normalized().cross(u);
  std::vector<Eigen::Vector2d> flat;
  for (std::size_t i = 0; i < polygon.size(); ++i) flat.emplace_back(at(i).dot(u), at(i).dot(v));
  const auto cross = [&](std::size_t a, std::size_t b, std::size_t c) {
    const Eigen::Vector2d ab = flat[b] - flat[a], ac = flat[c] - flat[a];
    return ab.x() * ac.y() - ab.y() * ac.x();
  };
  std::vector<std::size_t> left(polygon.size());
  for (std::size_t i = 0; i < left.size(); ++i) left[i] = i;
  std::vector<std::vector<std::size_t>> triangles;
  const auto emit = [&](std::size_t a, std::size_t b, std::size_t c) {
    triangles.push_back({polygon[a], polygon[b], polygon[c]});
  };
  // The scan goes on from the last ear (one step back, as that vertex may have become one), so
  // a convex polygon costs one emptiness test per triangle.
  for (std::size_t i = 0, misses = 0; left.size() > 3;) {
    if (misses == left.size()) {
      for (std::size_t k = 1; k + 1 < left.size(); ++k) emit(left[0], left[k], left[k + 1]);
      return triangles;
    }
    i %= left.size();
    const std::size_t a = left[(i + left.size() - 1) % left.size()], b = left[i],
                      c = left[(i + 1) % left.size()];
    bool ear = cross(a, b, c) > 0.0;  // not reflex or flat (also false when the normal is zero)
    for (std::size_t k = 0; ear && k < left.size(); ++k) {
      const std::size_t p = left[k];
      ear = p == a || p == b || p == c || cross(a, b, p) < 0.0 || cross(b, c, p) < 0.0 ||
            cross(c, a, p) < 0.0;
    }
    if (ear) {
      emit(a, b, c);
      left.erase(left.begin() + static_cast<std::ptrdiff_t>(i));
      i += left.size() - 1;
      misses = 0;
    } else {
      ++i;
      ++misses;
    }
  }
  emit(left[0], left[1], left[2]);
  return triangles;
}

SurfaceMesh to_surface_mesh(const std::vector<Point3>& points, const Polygons& polygons) {
  SurfaceMesh mesh;
  PMP::polygon_soup_to_polygon_mesh(points, polygons, mesh);
  return mesh;
}

// ASCII OFF is read here rather than by CGAL: CGAL 5.5's OFF scanner converts counts, vertex
// indices and colours from double to integer types, which is undefined for negative, huge or
// NaN values (File_scanner_OFF.h; tests/fuzz/fuzz_mesh found three such inputs), and it
// accepts a keyword followed by any punctuation. OFF is small enough that reading it exactly
// costs less than re-checking it for CGAL. Accepted: the keyword [ST][C][N]OFF, with the counts
// on its line or the next; one vertex per line, whose first three numbers are x y z (normals,
// colours and texture coordinates after them are ignored); one face per line, "k i1 ... ik"
// with anything after the indices (a colour) ignored; '#' starts a comment. The file is read a
// line at a time, so its keyword and counts are judged before the rest is read.
PolygonSoup read_off(std::istream& in, std::string_view source) {
  const std::string file(source);
  // The bytes left in the stream when it can tell (a file), to bound the counts.
  std::uint64_t bytes = std::numeric_limits<std::uint32_t>::max();
  if (const auto here = in.tellg(); here != std::streampos(-1) && in.seekg(0, std::ios::end)) {
    bytes = static_cast<std::uint64_t>(in.tellg() - here);
    in.seekg(here);
  }
  in.clear();
  std::size_t number = 0;  // of the line last read
  std::vector<std::string> w;
  const auto next = [&] {  // the words of the next line that has any; false at the end
    for (std::string line; std::getline(in, line);) {
      ++number;
      if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
      std::istringstream words(line);
      w.clear();
      for (std::string t; words >> t;) w.push_back(t);
      if (!w.empty()) return true;
    }
    if (in.bad()) throw FileError(file + ": read error");
    return false;
  };
  const auto at = [&] { return file + ": OFF line " + std::to_string(number) + ": "; };
  const auto count = [](const std::string& word,
                        std::uint64_t limit) -> std::optional<std::uint64_t> {
    std::uint64_t v = 0;
    const auto [end, error] = std::from_chars(word.data(), word.data() + word.size(), v);
    if (error != std::errc() || end != word.data() + word.size() || v > limit) return std::nullopt;
    return v;
  };
  if (!next()) throw InputError(file + ": empty OFF file");
  std::vector<std::string> header = w;
  const std::string keyword = header[0];
  static const std::set<std::string> keywords = {"OFF",   "COFF",   "NOFF",   "CNOFF",
                                                 "STOFF", "STCOFF", "STNOFF", "STCNOFF"};
  if (!keywords.count(keyword)) {
    if (keyword.size() >= 3 && keyword.compare(keyword.size() - 3, 3, "OFF") == 0) {
      throw InputError(at() + "OFF variant '" + keyword + "' is not supported");
    }
    throw InputError(at() + "not an OFF file (it must begin with the keyword OFF)");
  }
  if (std::find(header.begin(), header.end(), "BINARY") != header.end()) {
    throw InputError(at() + "binary OFF is not supported");
  }
  header.erase(header.begin());
  if (header.empty()) {
    if (!next()) throw InputError(file + ": OFF file without counts");
    header = w;
  }
  // A vertex or face takes a line of at least two bytes.
  const std::uint64_t limit = bytes / 2;
  const auto vertices = header.size() == 3 ? count(header[0], limit) : std::nullopt;
  const auto faces = header.size() == 3 ? count(header[1], limit) : std::nullopt;
  if (!vertices || !faces || *vertices + *faces > limit ||
      !count(header[2], std::numeric_limits<std::uint32_t>::max())) {
    std::string words;
    for (const auto& word : header) words += (words.empty() ? "" : " ") + word;
    throw InputError(at() + "counts '" + words +
                     "' are not 'vertices faces edges' that fit the file");
  }
  const auto truncated = [&] {
    return InputError(file + ": truncated OFF file (fewer lines than the counts say)");
  };
  constexpr std::uint64_t kReserve = 1 << 16;  // the counts are not trusted with memory
  PolygonSoup soup;
  soup.points.reserve(std::min(*vertices, kReserve));
  for (std::uint64_t i = 0; i < *vertices; ++i) {
    if (!next()) throw truncated();
    Eigen::Vector3d p;
    for (int c = 0; c < 3; ++c) {
      const std::string_view word = c < static_cast<int>(w.size()) ? std::string_view(w[c]) : "";
      const std::string_view digits = !word.empty() && word[0] == '+' ? word.substr(1) : word;
      double v = 0.0;
      const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
      if (digits.empty() || error != std::errc() || end != digits.data() + digits.size() ||
          !std::isfinite(v)) {
        throw InputError(at() + "a vertex needs three finite coordinates");
      }
      if (!within_workspace(v)) throw InputError(at() + workspace_problem("'" + w[c] + "'"));
      p[c] = v;
    }
    soup.points.push_back(p);
  }
  soup.polygons.reserve(std::min(*faces, kReserve));
  for (std::uint64_t i = 0; i < *faces; ++i) {
    if (!next()) throw truncated();
    const auto k = count(w[0], 1u << 16);
    if (!k || w.size() < 1 + *k) throw InputError(at() + "malformed face");
    std::vector<std::size_t> polygon;
    for (std::size_t j = 1; j <= *k; ++j) {
      const auto index = count(w[j], std::numeric_limits<std::uint64_t>::max());
      if (!index || *index >= *vertices) {
        throw InputError(at() + "vertex index '" + w[j] + "' is not in [0, " +
                         std::to_string(*vertices) + ")");
      }
      polygon.push_back(*index);
    }
    soup.polygons.push_back(std::move(polygon));
  }
  return soup;
}

// CGAL 5.5's PLY reader trusts the header (a malformed one leads it into undefined behaviour,
// found by tests/fuzz/fuzz_mesh), so the header grammar is checked first; the stream is left
// where it was. Returns what is wrong, or an empty string.
std::string ply_header_problem(std::istream& in) {
  const auto start = in.tellg();
  std::string line;
  std::size_t number = 0;
  bool in_element = false, ended = false, format = false;
  std::size_t elements = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string t; words >> t;) w.push_back(t);
    const std::string at = "PLY header line " + std::to_string(number) + ": ";
    if (number == 1) {
      if (line != "ply") return "not a PLY file (no 'ply' on the first line)";
      continue;
    }
    if (w.empty()) return at + "empty";
    if (w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "format") {
      if (w.size() != 3 ||
          (w[1] != "ascii" && w[1] != "binary_little_endian" && w[1] != "binary_big_endian")) {
        return at + "malformed format line";
      }
      format = true;
    } else if (w[0] == "element") {
      if (w.size() != 3 || w[2].find_first_not_of("0123456789") != std::string::npos ||
          w[2].size() > 12) {
        return at + "malformed element line";
      }
      in_element = true;
      ++elements;
    } else if (w[0] == "property") {
      if (!in_element) return at + "property before any element";
      if (!(w.size() == 3 || (w.size() == 5 && w[1] == "list")))
        return at + "malformed property line";
      // CGAL sizes a list by its count before reading it: a 32-bit count can ask for gigabytes.
      static const std::set<std::string> small_counts = {"char",  "uchar",  "int8",  "uint8",
                                                         "short", "ushort", "int16", "uint16"};
      if (w.size() == 5 && !small_counts.count(w[2])) {
        return at + "list count of type '" + w[2].substr(0, 32) + "' (expected uchar or ushort)";
      }
      // CGAL reads vertex coordinates as float or double only (anything else crashes it).
      const bool coordinate = w.size() == 3 && (w[2] == "x" || w[2] == "y" || w[2] == "z");
      if (coordinate && w[1] != "float" && w[1] != "double" && w[1] != "float32" &&
          w[1] != "float64") {
        return at + "coordinate '" + w[2] + "' of type '" + w[1] + "' (expected float or double)";
      }
    } else if (w[0] == "end_header") {
      ended = true;
      break;
    } else {
      return at + "unknown keyword '" + w[0].substr(0, 32) + "'";
    }
  }
  if (!ended) return "PLY header has no end_header";
  if (!format) return "PLY header has no format line";
  if (elements == 0) return "PLY header declares no elements";
  in.clear();
  in.seekg(start);
  return {};
}

}  // namespace

MeshFormat mesh_format_from_path(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".off") return MeshFormat::off;
  if (ext == ".ply") return MeshFormat::ply;
  if (ext == ".obj") return MeshFormat::obj;
  if (ext == ".stl") return MeshFormat::stl;
  throw InputError(path.string() + ": unknown mesh format '" + ext +
                   "' (expected .off, .ply, .obj or .stl)");
}

ValidatedMesh validate_mesh(PolygonSoup soup, std::string_view source) {
  ValidatedMesh out;
  if (soup.points.empty() || soup.polygons.empty()) {
    throw InputError(std::string(source) + ": empty mesh (" + plural(soup.points.size(), "vertex") +
                     ", " + plural(soup.polygons.size(), "face") + ")");
  }
  for (std::size_t i = 0; i < soup.points.size(); ++i) {
    if (!soup.points[i].allFinite()) {
      throw InputError(std::string(source) + ": vertex " + std::to_string(i) +
                       " has a non-finite coordinate");
    }
    for (const double v : soup.points[i]) {
      if (!within_workspace(v)) {
        throw InputError(std::string(source) + ": vertex " + std::to_string(i) + ": " +
                         workspace_problem(v));
      }
    }
  }
  for (std::size_t f = 0; f < soup.polygons.size(); ++f) {
    if (soup.polygons[f].size() > kMaxPolygonVertices) {
      throw InputError(std::string(source) + ": face " + std::to_string(f) + " has " +
                       plural(soup.polygons[f].size(), "vertex") + " (at most " +
                       std::to_string(kMaxPolygonVertices) + " are supported)");
    }
    for (std::size_t v : soup.polygons[f]) {
      if (v >= soup.points.size()) {
        throw InputError(std::string(source) + ": face " + std::to_string(f) +
                         " refers to vertex " + std::to_string(v) + " of " +
                         std::to_string(soup.points.size()));
      }
    }
  }

  std::vector<Point3> points;
  points.reserve(soup.points.size());
  for (const auto& p : soup.points) points.push_back(internal::to_cgal(p));
  Polygons polygons = std::move(soup.polygons);

  const std::size_t merged = PMP::merge_duplicate_points_in_polygon_soup(points, polygons);
  if (merged > 0) {
    add(out, MeshDiagnostic::Kind::duplicate_vertices_merged, source,
        plural(merged, "duplicate vertex") + " merged");
  }

  std::size_t degenerate = 0;
  auto drop_degenerate = [&] {
    const std::size_t before = polygons.size();
    std::erase_if(polygons, [&](std::vector<std::size_t>& polygon) {
      if (!clean_polygon(polygon)) return true;
      return polygon.size() == 3 &&
             CGAL::collinear(points[polygon[0]], points[polygon[1]], points[polygon[2]]);
    });
    degenerate += before - polygons.size();
  };
  drop_degenerate();
  // Duplicates are merged before triangulating (two copies of a polygon may be cut along
  // different diagonals) and after (a quad and a triangle of it).
  std::size_t duplicates = PMP::merge_duplicate_polygons_in_polygon_soup(points, polygons);

  std::size_t polygons_before = 0;
  Polygons triangles;
  for (const auto& polygon : polygons) {
    if (polygon.size() == 3) {
      triangles.push_back(polygon);
    } else {
      ++polygons_before;
      for (auto& t : triangulate_polygon(points, polygon)) triangles.push_back(std::move(t));
    }
  }
  if (polygons_before > 0) {
    add(out, MeshDiagnostic::Kind::polygons_triangulated, source,
        plural(polygons_before, "polygon") + " triangulated into " +
            plural(triangles.size() - (polygons.size() - polygons_before), "triangle"));
    polygons = std::move(triangles);
    drop_degenerate();
  }
  duplicates += PMP::merge_duplicate_polygons_in_polygon_soup(points, polygons);
  degenerate += duplicates;
  if (degenerate > 0) {
    add(out, MeshDiagnostic::Kind::degenerate_faces_removed, source,
        plural(degenerate, "degenerate or duplicate face") + " removed");
  }
  if (polygons.empty()) {
    throw InputError(std::string(source) + ": every face is degenerate (zero area)");
  }
  if (!PMP::is_polygon_soup_a_polygon_mesh(polygons)) {
    const std::size_t before = points.size();
    PMP::orient_polygon_soup(points, polygons);
    if (points.size() > before) {
      add(out, MeshDiagnostic::Kind::non_manifold_split, source,
          "non-manifold: " + plural(points.size() - before, "vertex") +
              " duplicated to make the surface manifold");
    } else {
      add(out, MeshDiagnostic::Kind::orientation_made_consistent, source,
          "inconsistent face orientation repaired");
    }
  }

  SurfaceMesh mesh = to_surface_mesh(points, polygons);
  auto component_of = mesh.add_property_map<SurfaceMesh::Face_index, std::size_t>("f:cc", 0).first;
  const std::size_t component_count = PMP::connected_components(mesh, component_of);
  std::vector<bool> component_open(component_count, false);
  std::size_t border_edges = 0;
  for (auto h : mesh.halfedges()) {
    if (mesh.is_border(h)) {
      ++border_edges;
      component_open[component_of[mesh.face(mesh.opposite(h))]] = true;
    }
  }
  // Orientation per closed component by the sign of its enclosed volume (robust to components
  // that touch or overlap, unlike a global nesting analysis).
  std::vector<double> six_volume(component_count, 0.0);
  for (auto f : mesh.faces()) {
    const auto h = mesh.halfedge(f);
    const auto a = internal::to_eigen(mesh.point(mesh.source(h)));
    const auto b = internal::to_eigen(mesh.point(mesh.target(h)));
    const auto c = internal::to_eigen(mesh.point(mesh.target(mesh.next(h))));
    six_volume[component_of[f]] += a.dot(b.cross(c));
  }
  std::vector<SurfaceMesh::Face_index> to_reverse;
  std::size_t reversed_components = 0;
  for (std::size_t c = 0; c < component_count; ++c) {
    if (!component_open[c] && six_volume[c] < 0.0) ++reversed_components;
  }
  if (reversed_components > 0) {
    for (auto f : mesh.faces()) {
      const std::size_t c = component_of[f];
      if (!component_open[c] && six_volume[c] < 0.0) to_reverse.push_back(f);
    }
    PMP::reverse_face_orientations(to_reverse, mesh);
    add(out, MeshDiagnostic::Kind::inward_orientation_reversed, source,
        "inward orientation reversed on " + plural(reversed_components, "closed component"));
  }
  const auto open_components =
      static_cast<std::size_t>(std::count(component_open.begin(), component_open.end(), true));
  out.closed = open_components == 0;
  if (!out.closed) {
    add(out, MeshDiagnostic::Kind::open_mesh, source,
        "open mesh (" + plural(border_edges, "border edge") + " on " +
            plural(open_components, "component") + "): its back faces will not occlude");
  }

  out.mesh.vertices.reserve(mesh.number_of_vertices());
  for (auto v : mesh.vertices()) out.mesh.vertices.push_back(internal::to_eigen(mesh.point(v)));
  for (auto f : mesh.faces()) {
    std::array<std::uint32_t, 3> t{};
    std::size_t k = 0;
    for (auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
      if (k == 3) throw InputError(std::string(source) + ": a face could not be triangulated");
      t[k++] = static_cast<std::uint32_t>(v.idx());
    }
    out.mesh.triangles.push_back(t);
  }
  return out;
}

ValidatedMesh validate_mesh(const TriangleMesh& mesh, std::string_view source) {
  PolygonSoup soup;
  soup.points = mesh.vertices;
  for (const auto& t : mesh.triangles) soup.polygons.push_back({t[0], t[1], t[2]});
  return validate_mesh(std::move(soup), source);
}

ValidatedMesh read_mesh(std::istream& in, MeshFormat format, std::string_view source) {
  std::vector<Point3> points;
  Polygons polygons;
  const auto quiet = CGAL::parameters::verbose(false);
  if (format == MeshFormat::off) return validate_mesh(read_off(in, source), source);
  if (format == MeshFormat::ply) {
    if (const std::string problem = ply_header_problem(in); !problem.empty()) {
      throw InputError(std::string(source) + ": " + problem);
    }
  }
  // CGAL's readers throw the standard library's exceptions on some malformed data (a negative
  // list count ends in vector::resize's length_error, found by fuzz_mesh): still bad input.
  bool ok = false;
  try {
    if (format == MeshFormat::ply) ok = CGAL::IO::read_PLY(in, points, polygons, quiet);
    if (format == MeshFormat::obj) ok = CGAL::IO::read_OBJ(in, points, polygons, quiet);
    if (format == MeshFormat::stl) ok = CGAL::IO::read_STL(in, points, polygons, quiet);
  } catch (const std::exception& e) {
    throw InputError(std::string(source) + ": malformed mesh file (" + e.what() + ")");
  }
  if (!ok) throw InputError(std::string(source) + ": malformed or truncated mesh file");
  PolygonSoup soup;
  soup.points.reserve(points.size());
  for (const auto& p : points) soup.points.push_back(internal::to_eigen(p));
  soup.polygons = std::move(polygons);
  return validate_mesh(std::move(soup), source);
}

ValidatedMesh read_mesh(const std::filesystem::path& path) {
  const MeshFormat format = mesh_format_from_path(path);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw FileError(path.string() + ": no such file");
  }
  check_file_size(path, kMaxDataFileBytes, "mesh file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path.string() + ": cannot open for reading");
  return read_mesh(in, format, path.string());
}

void write_mesh(const std::filesystem::path& path, const TriangleMesh& mesh) {
  const MeshFormat format = mesh_format_from_path(path);
  std::vector<Point3> points;
  points.reserve(mesh.vertices.size());
  for (const auto& v : mesh.vertices) points.push_back(internal::to_cgal(v));
  std::vector<std::array<std::size_t, 3>> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) triangles.push_back({t[0], t[1], t[2]});
  write_file_atomically(path, [&](std::ostream& os) {
    const auto precise = CGAL::parameters::stream_precision(17);
    bool ok = false;
    switch (format) {
      case MeshFormat::off:
        ok = CGAL::IO::write_OFF(os, points, triangles, precise);
        break;
      case MeshFormat::ply:
        ok = CGAL::IO::write_PLY(os, points, triangles, precise);
        break;
      case MeshFormat::obj:
        ok = CGAL::IO::write_OBJ(os, points, triangles, precise);
        break;
      case MeshFormat::stl:
        CGAL::IO::set_mode(os, CGAL::IO::BINARY);
        ok = CGAL::IO::write_STL(os, points, triangles);
        break;
    }
    if (!ok) throw FileError(path.string() + ": writing the mesh failed");
  });
}

void write_coloured_ply(const std::filesystem::path& path, const TriangleMesh& mesh,
                        const std::vector<FaceColour>& face_colours) {
  // Hand-written because CGAL's soup writer has no per-face properties, and Surface_mesh (whose
  // writer has them) cannot hold the non-manifold fans a boundary may contain.
  if (face_colours.size() != mesh.triangles.size()) {
    throw InputError(path.string() + ": " + std::to_string(face_colours.size()) +
                     " face colours for " + std::to_string(mesh.triangles.size()) + " faces");
  }
  write_file_atomically(path, [&](std::ostream& os) {
    os.precision(17);
    os << "ply\nformat ascii 1.0\ncomment sightline occlusion boundary\n"
       << "element vertex " << mesh.vertices.size() << "\nproperty double x\nproperty double y\n"
       << "property double z\nelement face " << mesh.triangles.size()
       << "\nproperty list uchar int vertex_indices\nproperty uchar red\nproperty uchar green\n"
       << "property uchar blue\nend_header\n";
    for (const auto& v : mesh.vertices) os << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
      const auto& t = mesh.triangles[f];
      const auto& c = face_colours[f];
      os << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << ' ' << int{c.r} << ' ' << int{c.g} << ' '
         << int{c.b} << '\n';
    }
  });
}

}  // namespace sightline::geometry
