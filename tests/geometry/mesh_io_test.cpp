#include "sightline/geometry/mesh_io.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "../support/expect_throws.hpp"
#include "../support/temp_dir.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/limits.hpp"
#include "sightline/geometry/mesh_builders.hpp"

namespace sightline::geometry {
namespace {

using Kind = MeshDiagnostic::Kind;

bool has(const ValidatedMesh& m, Kind kind) {
  return std::any_of(m.diagnostics.begin(), m.diagnostics.end(),
                     [&](const MeshDiagnostic& d) { return d.kind == kind; });
}

// A unit cube as OFF with quads, outward (counter-clockwise seen from outside).
const char* kCubeOff = R"(OFF
8 6 0
0 0 0
1 0 0
1 1 0
0 1 0
0 0 1
1 0 1
1 1 1
0 1 1
4 0 3 2 1
4 4 5 6 7
4 0 1 5 4
4 1 2 6 5
4 2 3 7 6
4 3 0 4 7
)";

TEST(MeshIo, ReadsQuadCubeTriangulatedClosedOutward) {
  test::TempDir dir;
  const auto m = read_mesh(dir.write("cube.off", kCubeOff));
  EXPECT_EQ(m.mesh.triangles.size(), 12u);
  EXPECT_TRUE(m.closed);
  EXPECT_NEAR(signed_volume(m.mesh), 1.0, 1e-12);
  EXPECT_TRUE(has(m, Kind::polygons_triangulated));
  EXPECT_FALSE(has(m, Kind::inward_orientation_reversed));
}

TEST(MeshIo, RoundTripsEveryFormat) {
  test::TempDir dir;
  const auto box = make_box({-0.5, 0.25, 1.0}, {0.5, 0.75, 1.125});
  for (const char* name : {"m.off", "m.ply", "m.obj", "m.stl", "M.PLY"}) {
    SCOPED_TRACE(name);
    write_mesh(dir.file(name), box);
    const auto m = read_mesh(dir.file(name));
    EXPECT_EQ(m.mesh.triangles.size(), box.triangles.size());
    EXPECT_TRUE(m.closed);
    EXPECT_NEAR(signed_volume(m.mesh), signed_volume(box), 1e-9);
    EXPECT_TRUE(m.diagnostics.empty()) << m.diagnostics.front().message;
  }
}

TEST(MeshIo, RepairsInwardOrientationWithADiagnostic) {
  test::TempDir dir;
  auto box = make_box({0, 0, 0}, {1, 1, 1});
  for (auto& t : box.triangles) std::swap(t[1], t[2]);
  write_mesh(dir.file("inward.ply"), box);
  const auto m = read_mesh(dir.file("inward.ply"));
  EXPECT_TRUE(has(m, Kind::inward_orientation_reversed));
  EXPECT_NEAR(signed_volume(m.mesh), 1.0, 1e-12);
}

TEST(MeshIo, RepairsInconsistentOrientationWithADiagnostic) {
  auto box = make_box({0, 0, 0}, {1, 1, 1});
  std::swap(box.triangles[3][1], box.triangles[3][2]);  // one face flipped
  const auto m = validate_mesh(box, "mixed");
  EXPECT_TRUE(has(m, Kind::orientation_made_consistent));
  EXPECT_TRUE(m.closed);
  EXPECT_NEAR(signed_volume(m.mesh), 1.0, 1e-12);
}

TEST(MeshIo, AcceptsOpenMeshWithADiagnostic) {
  auto box = make_box({0, 0, 0}, {1, 1, 1});
  box.triangles.resize(10);  // drop one side
  const auto m = validate_mesh(box, "open.off");
  EXPECT_FALSE(m.closed);
  EXPECT_TRUE(has(m, Kind::open_mesh));
  EXPECT_NE(m.diagnostics.back().message.find("open.off"), std::string::npos);
}

TEST(MeshIo, RemovesDegenerateFacesWithADiagnostic) {
  auto box = make_box({0, 0, 0}, {1, 1, 1});
  box.vertices.push_back({0.5, 0, 0});
  const auto mid = static_cast<std::uint32_t>(box.vertices.size() - 1);
  box.triangles.push_back({0, 0, 1});    // repeated vertex
  box.triangles.push_back({0, mid, 1});  // collinear, zero area
  const auto m = validate_mesh(box, "sliver");
  EXPECT_TRUE(has(m, Kind::degenerate_faces_removed));
  EXPECT_EQ(m.mesh.triangles.size(), 12u);
  EXPECT_TRUE(m.closed);
}

TEST(MeshIo, KeepsOneOfAPolygonRepeatedTheOtherWayRound) {
  // Two copies of a pentagon, opposite ways round (CGAL's triangulate_faces made an invalid
  // mesh of them): one is dropped before triangulating.
  PolygonSoup soup{{{0, 0, 0}, {2, 0, 0}, {3, 1, 0}, {1, 2, 0}, {-1, 1, 0}},
                   {{0, 1, 2, 3, 4}, {4, 3, 2, 1, 0}}};
  const auto m = validate_mesh(soup, "pillow");
  EXPECT_TRUE(has(m, Kind::degenerate_faces_removed));
  EXPECT_TRUE(has(m, Kind::polygons_triangulated));
  EXPECT_EQ(m.mesh.triangles.size(), 3u);
  EXPECT_FALSE(m.closed);
}

// Polygons are cut by ear clipping (CGAL's triangulate_faces read through a null pointer on a
// polygon that folds over itself, found by fuzz_mesh). Oracle: the triangles of a simple
// polygon cover exactly its area, keep its winding, and number n - 2.
TEST(MeshIo, TriangulatesNonConvexAndFoldedPolygons) {
  // An L-shaped hexagon and a star-shaped octagon, tilted out of the xy plane.
  const Eigen::Matrix3d tilt =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const std::vector<std::vector<Eigen::Vector2d>> shapes = {
      {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}},
      {{0, -3}, {1, -1}, {3, 0}, {1, 1}, {0, 3}, {-1, 1}, {-3, 0}, {-1, -1}}};
  for (const auto& shape : shapes) {
    PolygonSoup soup;
    double area = 0.0;
    for (std::size_t i = 0; i < shape.size(); ++i) {
      soup.points.push_back(tilt * Eigen::Vector3d(shape[i].x(), shape[i].y(), 0.0));
      const auto& a = shape[i];
      const auto& b = shape[(i + 1) % shape.size()];
      area += 0.5 * (a.x() * b.y() - a.y() * b.x());
    }
    soup.polygons.push_back({});
    for (std::size_t i = 0; i < shape.size(); ++i) soup.polygons.back().push_back(i);
    const auto m = validate_mesh(soup, "polygon");
    ASSERT_EQ(m.mesh.triangles.size(), shape.size() - 2);
    Eigen::Vector3d covered = Eigen::Vector3d::Zero();  // sum of signed triangle areas, as vectors
    for (const auto& t : m.mesh.triangles) {
      const auto& v = m.mesh.vertices;
      const Eigen::Vector3d n = 0.5 * (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]);
      EXPECT_GT(n.dot(tilt.col(2)), 0.0);  // every triangle keeps the polygon's winding
      covered += n;
    }
    EXPECT_NEAR(covered.norm(), area, 1e-9);
  }
  // A convex 4096-gon is cut into a fan of 4094; one more vertex is refused.
  for (const std::size_t n : {4096u, 4097u}) {
    PolygonSoup circle;
    circle.polygons.push_back({});
    for (std::size_t i = 0; i < n; ++i) {
      const double angle = 2.0 * M_PI * static_cast<double>(i) / static_cast<double>(n);
      circle.points.emplace_back(std::cos(angle), std::sin(angle), 0.0);
      circle.polygons.back().push_back(i);
    }
    if (n == 4096) {
      EXPECT_EQ(validate_mesh(circle, "circle").mesh.triangles.size(), n - 2);
    } else {
      EXPECT_THROWS_MESSAGE(validate_mesh(circle, "circle"), InputError,
                            "circle: face 0 has 4097 vertices (at most 4096 are supported)");
    }
  }
  // Folded over itself in its projection, with one coordinate 10 orders above the rest: it
  // loads, as at most n - 2 triangles (degenerate ones are dropped). Found by fuzz_mesh at
  // this size, which is now beyond the workspace bound; scaled by 1e-5 it is within it.
  PolygonSoup folded{{{0, 5, 0}, {1, 7.8e10, 0}, {1, 7770, 0}, {1, 0, 0}, {0, 0, 1}},
                     {{0, 1, 3, 4, 2}}};
  EXPECT_THROWS_MESSAGE(validate_mesh(folded, "folded"), InputError,
                        "folded: vertex 1: 7.8e+10 is beyond the workspace bound");
  for (auto& p : folded.points) p *= 1e-5;
  const auto m = validate_mesh(folded, "folded");
  EXPECT_LE(m.mesh.triangles.size(), 3u);
  EXPECT_GE(m.mesh.triangles.size(), 1u);
}

TEST(MeshIo, SplitsNonManifoldEdgeWithADiagnostic) {
  // Two cubes sharing one edge: four faces meet at it.
  auto a = make_box({0, 0, 0}, {1, 1, 1});
  append(a, make_box({1, 1, 0}, {2, 2, 1}));
  PolygonSoup soup;
  soup.points = a.vertices;
  for (const auto& t : a.triangles) soup.polygons.push_back({t[0], t[1], t[2]});
  const auto m = validate_mesh(soup, "two_cubes");  // duplicate points merged, edge shared
  EXPECT_TRUE(has(m, Kind::duplicate_vertices_merged));
  EXPECT_TRUE(has(m, Kind::non_manifold_split));
  EXPECT_TRUE(m.closed);
  EXPECT_NEAR(signed_volume(m.mesh), 2.0, 1e-12);
}

TEST(MeshIo, RefusesMissingEmptyMalformedAndUnknownFiles) {
  test::TempDir dir;
  EXPECT_THROWS_MESSAGE(read_mesh(dir.file("missing.off")), FileError, "missing.off: no such file");
  EXPECT_THROWS_MESSAGE(read_mesh(dir.file("x.dae")), InputError, "unknown mesh format");
  for (const char* name : {"empty.off", "empty.ply", "empty.obj", "empty.stl"}) {
    EXPECT_THROWS_MESSAGE(read_mesh(dir.write(name, "")), InputError, name);
  }
  EXPECT_THROWS_MESSAGE(read_mesh(dir.write("garbage.off", "OFF\nthis is not a mesh\n")),
                        InputError, "garbage.off");
  EXPECT_THROWS_MESSAGE(read_mesh(dir.write("garbage.ply", "ply\nformat ascii 1.0\nbogus\n")),
                        InputError, "garbage.ply");
  EXPECT_THROWS_MESSAGE(read_mesh(dir.write("garbage.stl", std::string(90, '\x01'))), InputError,
                        "garbage.stl");
  EXPECT_THROWS_MESSAGE(read_mesh(dir.write("garbage.obj", "v 0 0 0\nv 1 0 0\nf 1 2 9\n")),
                        InputError, "garbage.obj");
  EXPECT_THROWS_MESSAGE(read_mesh(dir.write("words.obj", "hello world\n")), InputError,
                        "words.obj");
  // Truncated: the header promises more faces than there are.
  const std::string truncated = std::string(kCubeOff).substr(0, std::string(kCubeOff).size() - 40);
  EXPECT_THROWS_MESSAGE(read_mesh(dir.write("truncated.off", truncated)), InputError,
                        "truncated.off");
  // A binary STL cut short.
  write_mesh(dir.file("full.stl"), make_box({0, 0, 0}, {1, 1, 1}));
  std::ifstream in(dir.file("full.stl"), std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_THROWS_MESSAGE(read_mesh(dir.write("cut.stl", bytes.substr(0, bytes.size() / 2))),
                        InputError, "cut.stl");
}

TEST(MeshIo, RefusesPlyHeadersCgalWouldMisread) {
  // Both crashed CGAL 5.5's PLY reader (found by tests/fuzz/fuzz_mesh).
  test::TempDir dir;
  const std::string body =
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  EXPECT_THROWS_MESSAGE(
      read_mesh(
          dir.write("int.ply",
                    "ply\nformat ascii 1.0\nelement vertex 3\nproperty int x\nproperty int y\n"
                    "property int z\n" +
                        body)),
      InputError, "int.ply: PLY header line 4: coordinate 'x' of type 'int'");
  EXPECT_THROWS_MESSAGE(
      read_mesh(dir.write("junk.ply", "ply\nformat ascii 1.0\nelement\x01pl vertex 3\n" + body)),
      InputError, "junk.ply: PLY header line 3");
  EXPECT_THROWS_MESSAGE(
      read_mesh(dir.write("open.ply", "ply\nformat ascii 1.0\nelement vertex 3\n")), InputError,
      "no end_header");
  const std::string vertices =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float "
      "z\n";
  // A list count of 32 bits can make CGAL allocate gigabytes before it reads the list.
  EXPECT_THROWS_MESSAGE(
      read_mesh(dir.write("count.ply", vertices +
                                           "element face 1\nproperty list uint int vertex_indices\n"
                                           "end_header\n0 0 0\n1 0 0\n0 1 0\n4000000000 0 1 2\n")),
      InputError,
      "count.ply: PLY header line 8: list count of type 'uint' (expected uchar or ushort)");
  // A negative list count: CGAL's resize throws std::length_error, reported as bad input (found
  // by fuzz_mesh).
  EXPECT_THROWS_MESSAGE(
      read_mesh(dir.write("negative.ply",
                          vertices + "element face 1\nproperty list char int vertex_indices\n"
                                     "end_header\n0 0 0\n1 0 0\n0 1 0\n-3 0 1 2\n")),
      InputError, "negative.ply: malformed");
}

TEST(MeshIo, RefusesNonFiniteAndOutOfRangeAndAllDegenerate) {
  test::TempDir dir;
  EXPECT_THROWS_MESSAGE(
      read_mesh(dir.write("nan.off", "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n")), InputError,
      "nan.off");
  PolygonSoup soup{{{0, 0, 0}, {NAN, 0, 0}, {0, 1, 0}}, {{0, 1, 2}}};
  EXPECT_THROWS_MESSAGE(validate_mesh(soup, "scan.ply"), InputError,
                        "scan.ply: vertex 1 has a non-finite coordinate");
  EXPECT_THROWS_MESSAGE(
      read_mesh(dir.write("range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")), InputError,
      "range.off");
  EXPECT_THROWS_MESSAGE(
      read_mesh(dir.write("flat.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n2 0 0\n3 0 1 2\n")), InputError,
      "flat.off: every face is degenerate");
}

// A finite coordinate beyond the workspace bound would overflow later (squared, or in CGAL's
// exact predicates: SIGFPE); every reader refuses it through validate_mesh or the OFF reader.
TEST(MeshIo, RefusesCoordinatesBeyondTheWorkspaceBound) {
  test::TempDir dir;
  const std::string faces = "3 0 1 2\n";
  EXPECT_THROWS_MESSAGE(
      read_mesh(dir.write("far.off", "OFF\n3 1 0\n0 0 0\n1e308 0 0\n0 1 0\n" + faces)), InputError,
      "far.off: OFF line 4: '1e308' is beyond the workspace bound (|value| <= 1e+06)");
  EXPECT_THROWS_MESSAGE(read_mesh(dir.write("far.obj", "v 0 0 0\nv 0 -2e6 0\nv 0 0 1\nf 1 2 3\n")),
                        InputError, "far.obj: vertex 1: -2000000 is beyond the workspace bound");
  PolygonSoup soup{{{0, 0, 0}, {kMaxAbsCoordinate, 0, 0}, {0, 1, 0}}, {{0, 1, 2}}};
  EXPECT_NO_THROW((void)validate_mesh(soup, "edge.ply"));  // the bound itself is inside
  soup.points[1].x() = std::nextafter(kMaxAbsCoordinate, 2 * kMaxAbsCoordinate);
  EXPECT_THROWS_MESSAGE(validate_mesh(soup, "edge.ply"), InputError,
                        "edge.ply: vertex 1: 1000000 is beyond");
}

// The size first: a 2 GiB file (sparse, so the test neither writes nor reads it) is refused
// before a byte of it is read.
TEST(MeshIo, RefusesFilesLargerThanTheLimitBeforeReadingThem) {
  test::TempDir dir;
  for (const char* name : {"big.off", "big.ply", "big.obj", "big.stl"}) {
    const auto path = dir.write(name, "OFF\n3 1 0\n");
    std::filesystem::resize_file(path, kMaxDataFileBytes + 1);
    EXPECT_THROWS_MESSAGE(read_mesh(path), InputError,
                          std::string(name) +
                              ": too large (1073741825 bytes; the limit for mesh "
                              "files is 1073741824)");
  }
}

// The OFF reader goes a line at a time: a stream that is not a file (no size to bound the
// counts with) still reads, and the keyword is judged from the first line.
TEST(MeshIo, ReadsOffFromAStreamALineAtATime) {
  std::istringstream good("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_EQ(read_mesh(good, MeshFormat::off, "stream").mesh.triangles.size(), 1u);
  std::istringstream huge("OFF\n4000000000 4000000000 0\n0 0 0\n");
  EXPECT_THROWS_MESSAGE(read_mesh(huge, MeshFormat::off, "huge"), InputError,
                        "huge: OFF line 2: counts '4000000000 4000000000 0' are not");
  std::istringstream short_counts("OFF\n1000 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_THROWS_MESSAGE(read_mesh(short_counts, MeshFormat::off, "short"), InputError,
                        "short: OFF line 2: counts '1000 1 0' are not");
}

// OFF is read by our own reader because CGAL's scanner converts counts, indices and colours
// from double to integer types (undefined for negative and huge values, found by fuzz_mesh).
TEST(MeshIo, RefusesOffCountsAndIndicesCgalCannotRead) {
  test::TempDir dir;
  const std::string corner = "0 0 0\n1 0 0\n0 1 0\n";
  for (const auto& [content, message] : std::vector<std::pair<std::string, std::string>>{
           {"OFF\n-3 1 0\n" + corner + "3 0 1 2\n", "OFF line 2: counts '-3 1 0'"},
           {"OFF\n3 1e26 0\n" + corner + "3 0 1 2\n", "OFF line 2: counts '3 1e26 0'"},
           {"OFF\n3 1 0\n" + corner + "3 0 -1 2\n",
            "OFF line 6: vertex index '-1' is not in [0, 3)"},
           {"OFF\n3 1 0\n" + corner + "3 0 1 2.5\n", "OFF line 6: vertex index '2.5'"},
           {"OFF\n3 1 0\n" + corner + "-3 0 1 2\n", "OFF line 6: malformed face"},
           {"OFF\n3 2 0\n" + corner + "3 0 1 2\n", "truncated OFF file"},
           {"OFF\n3 1\n" + corner + "3 0 1 2\n", "OFF line 2: counts '3 1' are not"},
           {"OFF 3 1 0 7\n" + corner + "3 0 1 2\n", "OFF line 1: counts '3 1 0 7'"},
           {"OFF.\n3 1 0\n" + corner + "3 0 1 2\n", "OFF line 1: not an OFF file"},
           {"4OFF\n3 1 0\n" + corner + "3 0 1 2\n",
            "OFF line 1: OFF variant '4OFF' is not supported"},
           {"OFF\n3 1 0\n0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
            "OFF line 3: a vertex needs three finite coordinates"},
           {"OFF\n3 1 0\n0 0 inf\n1 0 0\n0 1 0\n3 0 1 2\n", "OFF line 3: a vertex needs three"},
           {"OFF\n3 1 0\n" + corner + "3 0 1 555555555555555555555555555555555000000000002\n",
            "OFF line 6: vertex index '5555"},
           {"OFF BINARY\n", "OFF line 1: binary OFF is not supported"}}) {
    SCOPED_TRACE(content);
    EXPECT_THROWS_MESSAGE(read_mesh(dir.write("bad.off", content)), InputError,
                          "bad.off: " + message);
  }
  // Comments, counts on the keyword's line and colours after the indices stay readable.
  const auto m = read_mesh(
      dir.write("ok.off", "OFF 3 1 0 # counts here\n# a comment\n" + corner + "3 0 1 2 255 0 0\n"));
  EXPECT_EQ(m.mesh.triangles.size(), 1u);
  // Colours and normals after the coordinates are ignored, whatever their values (a colour of
  // 300.0 made CGAL's scanner convert 76500 to unsigned char).
  const auto c = read_mesh(dir.write("c.off",
                                     "CNOFF\n3 1 0\n0 0 0 0 0 1 300.0 -2 1e9\n+1 0 0 0 0 1 1 1 1\n"
                                     "0 1.0e0 0 0 0 1 0 0 0\n3 0 1 2 1.5 nan 7\n"));
  ASSERT_EQ(c.mesh.vertices.size(), 3u);
  EXPECT_EQ(c.mesh.vertices[1], Eigen::Vector3d(1, 0, 0));
  EXPECT_EQ(c.mesh.triangles.size(), 1u);
}

TEST(MeshIo, WriteIsAtomicAndLeavesNoPartialFile) {
  test::TempDir dir;
  EXPECT_THROW(write_mesh(dir.path() / "no_such_dir" / "m.off", make_box({0, 0, 0}, {1, 1, 1})),
               FileError);
  EXPECT_THROW(write_mesh(dir.file("m.xyz"), make_box({0, 0, 0}, {1, 1, 1})), InputError);
  EXPECT_EQ(dir.file_count(), 0u);
  write_mesh(dir.file("m.off"), make_box({0, 0, 0}, {1, 1, 1}));
  EXPECT_EQ(dir.file_count(), 1u);
}

}  // namespace
}  // namespace sightline::geometry
