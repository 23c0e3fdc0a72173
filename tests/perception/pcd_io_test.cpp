// load_pcd / save_pcd: round trips in every format, the sensor pose, real scans, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "expect_throws.hpp"
#include "perception_test_support.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/perception/scan.hpp"
#include "temp_dir.hpp"

namespace sightline::perception {
namespace {

using test::TempDir;

Scan small_scan() {
  Scan s;
  s.width = 3;
  s.height = 2;
  s.X_WS = parse_pose("0.5,-0.2,1.0,0.9238795,0,0.3826834,0");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  s.points_W = {{1.0f, 2.0f, 3.0f},    {-1.5f, 0.25f, 2.0f}, {nan, nan, nan},
                {0.125f, -0.5f, 4.0f}, {2.0f, 2.0f, 2.0f},   {0.0f, 0.0f, 1.0f}};
  s.points_in = 6;
  return s;
}

class RoundTrip : public ::testing::TestWithParam<PcdFormat> {};

TEST_P(RoundTrip, PointsPoseAndLayoutSurvive) {
  const TempDir dir;
  const Scan s = small_scan();
  const auto file = dir.file("scan.pcd");
  save_pcd(file, s, GetParam());
  EXPECT_EQ(dir.file_count(), 1u);  // no temporary file left behind
  const Scan r = load_pcd(file);
  EXPECT_EQ(r.width, 3u);
  EXPECT_EQ(r.height, 2u);
  EXPECT_EQ(r.points_in, 6u);
  EXPECT_EQ(r.finite_points(), 5u);
  EXPECT_TRUE(r.X_WS.isApprox(s.X_WS, 1e-6));
  ASSERT_EQ(r.points_W.size(), s.points_W.size());
  for (std::size_t i = 0; i < s.points_W.size(); ++i) {
    if (!s.points_W[i].allFinite()) {
      EXPECT_FALSE(r.points_W[i].allFinite());
      continue;
    }
    EXPECT_LT((r.points_W[i] - s.points_W[i]).norm(), 1e-5f) << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, RoundTrip,
                         ::testing::Values(PcdFormat::ascii, PcdFormat::binary,
                                           PcdFormat::binary_compressed),
                         [](const ::testing::TestParamInfo<PcdFormat>& param_info) {
                           return std::string(param_info.param == PcdFormat::ascii ? "ascii"
                                              : param_info.param == PcdFormat::binary
                                                  ? "binary"
                                                  : "binary_compressed");
                         });

TEST(LoadPcd, GivenPoseWinsOverViewpoint) {
  const TempDir dir;
  const Scan s = small_scan();
  save_pcd(dir.file("scan.pcd"), s);
  const Eigen::Isometry3d X = parse_pose("1,2,3,0,0,0");
  const Scan r = load_pcd(dir.file("scan.pcd"), X);
  EXPECT_TRUE(r.X_WS.isApprox(X));
  // The points are stored in the sensor frame: with the new pose they move rigidly.
  const Eigen::Vector3d p_S = s.X_WS.inverse() * s.points_W[0].cast<double>();
  EXPECT_LT((r.points_W[0].cast<double>() - X * p_S).norm(), 1e-5);
}

TEST(LoadPcd, ReadsAsciiWithExtraFieldsAndNoViewpointWhenPoseGiven) {
  const TempDir dir;
  const auto file = dir.write(
      "rgb.pcd",
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
      "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3 4.2e-38\n4 5 6 4.2e-38\n");
  const Scan r = load_pcd(file, Eigen::Isometry3d::Identity());
  ASSERT_EQ(r.points_W.size(), 2u);
  EXPECT_FLOAT_EQ(r.points_W[1].y(), 5.0f);
}

std::string header(const std::string& fields, std::size_t n, bool viewpoint,
                   const std::string& data = "ascii") {
  std::string h = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " +
                  std::to_string(n) + "\nHEIGHT 1\n";
  if (viewpoint) h += "VIEWPOINT 0 0 0 1 0 0 0\n";
  static_cast<void>(fields);
  return h + "POINTS " + std::to_string(n) + "\nDATA " + data + "\n";
}

TEST(LoadPcd, BadInputNamesTheFileAndTheProblem) {
  const TempDir dir;
  EXPECT_THROWS_MESSAGE(load_pcd(dir.file("missing.pcd")), FileError, "missing.pcd: no such file");
  const auto garbled = dir.write("garbled.pcd", "VERSION 0.7\nFIELDZ x y z\nDATA ascii\n1 2 3\n");
  EXPECT_THROWS_MESSAGE(load_pcd(garbled), InputError,
                        "garbled.pcd: line 2: unknown header entry 'FIELDZ'");
  const auto not_pcd = dir.write("mesh.pcd", "ply\nformat ascii 1.0\n");
  EXPECT_THROWS_MESSAGE(load_pcd(not_pcd), InputError,
                        "mesh.pcd: line 1: unknown header entry 'ply'");
  const auto no_data = dir.write("nodata.pcd", "VERSION 0.7\nFIELDS x y z\n");
  EXPECT_THROWS_MESSAGE(load_pcd(no_data), InputError, "nodata.pcd: no DATA line");
  const auto no_xyz =
      dir.write("noxyz.pcd",
                "VERSION 0.7\nFIELDS a b c\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                "WIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1 2 3\n");
  EXPECT_THROWS_MESSAGE(load_pcd(no_xyz), InputError,
                        "noxyz.pcd: the header has no x, y and z fields");
  const auto zero = dir.write("zero.pcd", header("x y z", 0, true));
  EXPECT_THROWS_MESSAGE(load_pcd(zero), InputError, "zero.pcd: the scan has zero points");
  const auto nan = dir.write("nan.pcd", header("x y z", 2, true) + "nan nan nan\nnan 1 inf\n");
  EXPECT_THROWS_MESSAGE(load_pcd(nan), InputError, "nan.pcd: no finite point");
  const auto absurd = dir.write("absurd.pcd", header("x y z", 2, true) + "1 2 3\n1 2 3e7\n");
  EXPECT_THROWS_MESSAGE(load_pcd(absurd), InputError,
                        "absurd.pcd: point 1 has an absurd coordinate");
  const auto no_viewpoint = dir.write("noview.pcd", header("x y z", 1, false) + "1 2 3\n");
  EXPECT_THROWS_MESSAGE(load_pcd(no_viewpoint), InputError,
                        "noview.pcd: no VIEWPOINT line and no sensor pose");
  EXPECT_NO_THROW(static_cast<void>(load_pcd(no_viewpoint, Eigen::Isometry3d::Identity())));
  const auto short_ascii = dir.write("short.pcd", header("x y z", 3, true) + "1 2 3\n");
  EXPECT_THROWS_MESSAGE(load_pcd(short_ascii), InputError, "short.pcd: ");
}

TEST(SavePcd, UnwritablePathIsAFileError) {
  const TempDir dir;
  // A missing folder is refused before PCL is asked to write (PCL throws for some formats and
  // returns -1 for others).
  for (const auto format : {PcdFormat::ascii, PcdFormat::binary, PcdFormat::binary_compressed}) {
    EXPECT_THROWS_MESSAGE(save_pcd(dir.file("no/such/dir/s.pcd"), small_scan(), format), FileError,
                          "s.pcd: cannot open for writing (no folder");
  }
}

TEST(LoadPcd, TruncatedBinaryFilesAreRefused) {
  const TempDir dir;
  Scan s = small_scan();
  for (const auto format : {PcdFormat::binary, PcdFormat::binary_compressed}) {
    const auto file = dir.file("full.pcd");
    save_pcd(file, s, format);
    std::ifstream in(file, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto cut = dir.write("cut.pcd", bytes.substr(0, bytes.size() - 10));
    EXPECT_THROWS_MESSAGE(load_pcd(cut), InputError, "cut.pcd: ");
  }
}

// A valid two-point ASCII file; each case below breaks one thing in it.
const std::string kValidAscii =
    "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
    "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n1 2 3\n4 5 6\n";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

struct BadHeader {
  const char* name;
  std::string contents;
  const char* message;
};

TEST(LoadPcd, HeaderChecksRefuseWhatPclWouldMisread) {
  const TempDir dir;
  ASSERT_NO_THROW(static_cast<void>(load_pcd(dir.write("valid.pcd", kValidAscii))));
  const std::string& v = kValidAscii;
  const std::vector<BadHeader> cases{
      {"twice", replaced(v, "WIDTH 2\n", "WIDTH 2\nWIDTH 2\n"), "line 7: WIDTH appears twice"},
      {"order", replaced(v, "FIELDS x y z\nSIZE 4 4 4\n", "SIZE 4 4 4\nFIELDS x y z\n"),
       "line 2: SIZE has 3 values for 0 FIELDS"},
      {"order2", replaced(v, "WIDTH 2\nHEIGHT 1\n", "HEIGHT 1\nWIDTH 2\n"),
       "line 7: WIDTH comes after HEIGHT"},
      {"blank", replaced(v, "WIDTH 2\n", "\t \r\nWIDTH 2\n"), "line 6: a blank line of whitespace"},
      {"nosize", replaced(v, "SIZE 4 4 4\n", ""), "line 3: TYPE before SIZE"},
      {"notype", replaced(v, "TYPE F F F\n", ""), "no TYPE line"},
      {"nowidth", replaced(v, "WIDTH 2\n", ""), "no WIDTH line"},
      {"nopoints", replaced(v, "POINTS 2\n", ""), "no POINTS line"},
      {"sizelen", replaced(v, "SIZE 4 4 4", "SIZE 4 4"), "line 3: SIZE has 2 values for 3 FIELDS"},
      {"typelen", replaced(v, "TYPE F F F", "TYPE F F F F"), "line 4: TYPE has 4 values"},
      {"countlen", replaced(v, "COUNT 1 1 1", "COUNT 1"), "line 5: COUNT has 1 values"},
      {"size3", replaced(v, "SIZE 4 4 4", "SIZE 4 3 4"), "line 3: SIZE '3' is not 1, 2, 4 or 8"},
      {"typeq", replaced(v, "TYPE F F F", "TYPE F Q F"), "line 4: TYPE 'Q' is not I, U or F"},
      {"f2", replaced(v, "SIZE 4 4 4", "SIZE 4 2 4"),
       "line 4: field 'y' of TYPE F needs SIZE 4 or 8"},
      {"count0", replaced(v, "COUNT 1 1 1", "COUNT 0 1 1"), "line 5: COUNT '0' is not an integer"},
      {"manyfields",
       replaced(
           v, "FIELDS x y z",
           "FIELDS x y z" +
               [] {
                 std::string f;
                 for (int i = 0; i < 300; ++i) f += " f" + std::to_string(i);
                 return f;
               }()),
       "line 2: more than 256 FIELDS"},
      {"widthabc", replaced(v, "WIDTH 2", "WIDTH abc"), "line 6: WIDTH needs a non-negative"},
      {"widthneg", replaced(v, "WIDTH 2", "WIDTH -1"), "line 6: WIDTH needs a non-negative"},
      {"width15", replaced(v, "WIDTH 2", "WIDTH 1.5"), "line 6: WIDTH needs a non-negative"},
      {"huge", replaced(v, "POINTS 2", "POINTS 99999999999"),
       "line 9: POINTS 99999999999 is above"},
      {"product", replaced(v, "HEIGHT 1", "HEIGHT 2"),
       "WIDTH * HEIGHT (2 * 2) differs from POINTS 2"},
      {"overflow",
       replaced(replaced(v, "WIDTH 2", "WIDTH 4611686018427387904"), "HEIGHT 1", "HEIGHT 4"),
       "line 6: WIDTH 4611686018427387904 is above"},
      {"vp6", replaced(v, "VIEWPOINT 0 0 0 1 0 0 0", "VIEWPOINT 0 0 0 1 0 0"),
       "VIEWPOINT is not a valid pose (line 8: needs 7 numbers"},
      {"vpnan", replaced(v, "VIEWPOINT 0 0 0 1", "VIEWPOINT nan 0 0 1"),
       "VIEWPOINT is not a valid pose (line 8: value 'nan' is not a finite number)"},
      {"vpbig", replaced(v, "VIEWPOINT 0 0 0 1", "VIEWPOINT 1e39 0 0 1"),
       "VIEWPOINT is not a valid pose (line 8: value '1e39'"},
      {"vpzero", replaced(v, "VIEWPOINT 0 0 0 1", "VIEWPOINT 0 0 0 0"),
       "VIEWPOINT is not a valid pose (line 8: zero quaternion)"},
      {"data", replaced(v, "DATA ascii", "DATA asci"),
       "malformed point data: line 10: DATA must be ascii, binary"},
      {"control", replaced(v, "FIELDS x y z", std::string("FIELDS x y\0 z", 13)),
       "line 2: control or non-ASCII byte"},
      {"row", replaced(v, "4 5 6\n", "4 5\n"),
       "malformed point data: line 12: data row has 2 values, the header needs 3"},
      {"token", replaced(v, "4 5 6\n", "4 5x 6\n"),
       "malformed point data: line 12: data value '5x' is not a number"},
      {"extra", v + "7 8 9\n", "malformed point data: line 13: more data rows than POINTS 2"},
      {"fewer", replaced(v, "4 5 6\n", ""),
       "malformed point data: ascii data has 1 rows, POINTS is 2"},
      {"lines", replaced(replaced(v, "WIDTH 2", "WIDTH 1000000"), "POINTS 2", "POINTS 1000000"),
       "malformed point data: POINTS 1000000 but only 3 data lines"},
      {"binary", replaced(v, "DATA ascii", "DATA binary"),
       "malformed point data: binary data is 12 bytes, POINTS needs 24"},
      {"nowords", replaced(v, "DATA ascii\n1 2 3\n4 5 6\n", "DATA binary_compressed\n1234"),
       "malformed point data: binary_compressed data has no size words"},
      {"uncompressed",
       replaced(v, "DATA ascii\n1 2 3\n4 5 6\n",
                std::string("DATA binary_compressed\n\x04\0\0\0\x19\0\0\0abcd", 35)),
       "malformed point data: binary_compressed uncompressed size 25 differs from POINTS * point "
       "size 24"},
      {"compressed",
       replaced(v, "DATA ascii\n1 2 3\n4 5 6\n",
                std::string("DATA binary_compressed\n\x05\0\0\0\x18\0\0\0abcd", 35)),
       "malformed point data: binary_compressed compressed size 5 does not fit the 4 bytes"},
      {"afterdata",
       replaced(v, "DATA ascii\n1 2 3\n4 5 6\n", "DATA binary\nCOLUMNS a b c\n0123456789ab"),
       "malformed point data: the binary data after DATA starts like a header line"},
  };
  for (const auto& c : cases) {
    const std::string name = std::string(c.name) + ".pcd";
    const auto file = dir.write(name, c.contents);
    const std::string expected = name + ": " + c.message;
    try {
      static_cast<void>(load_pcd(file));
      ADD_FAILURE() << c.name << ": loaded";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos)
          << "expected: " << expected << "\n  actual: " << e.what();
    }
  }
}

TEST(LoadPcd, HeaderLeniencyMatchesPclsWriter) {
  const TempDir dir;
  // COUNT and VERSION may be left out (COUNT means 1 each); comments are skipped.
  std::string no_count = replaced(kValidAscii, "COUNT 1 1 1\n", "");
  no_count = replaced(no_count, "VERSION 0.7\n", "# a comment\n");
  EXPECT_EQ(load_pcd(dir.write("nocount.pcd", no_count)).points_in, 2u);
  // COUNT 2 doubles the values per row.
  const std::string count2 =
      replaced(replaced(kValidAscii, "FIELDS x y z", "FIELDS x y z n"), "1 1 1\n", "1 1 1 2\n");
  const std::string count2_full = replaced(
      replaced(replaced(count2, "SIZE 4 4 4", "SIZE 4 4 4 4"), "TYPE F F F", "TYPE F F F U"),
      "1 2 3\n4 5 6\n", "1 2 3 7 8\n4 5 6 7 8\n");
  EXPECT_EQ(load_pcd(dir.write("count2.pcd", count2_full)).points_W[1].z(), 6.0f);
}

TEST(LoadPcd, CheckedInScansStillLoad) {
  std::vector<std::filesystem::path> files;
  const std::filesystem::path root = SIGHTLINE_SOURCE_DIR;
  for (const auto& d : std::filesystem::directory_iterator(root / "datasets")) {
    if (!std::filesystem::is_directory(d.path() / "scans")) continue;
    for (const auto& f : std::filesystem::directory_iterator(d.path() / "scans")) {
      if (f.path().extension() == ".pcd") files.push_back(f.path());
    }
  }
  // The fuzz seeds load, and the inputs that once crashed PCL (regression-*) are refused.
  std::size_t regressions = 0;
  for (const auto& f : std::filesystem::directory_iterator(root / "tests/fuzz/corpus/fuzz_pcd")) {
    if (f.path().filename().string().starts_with("regression-")) {
      ++regressions;
      EXPECT_THROW(static_cast<void>(load_pcd(f.path(), Eigen::Isometry3d::Identity())), InputError)
          << f.path();
    } else {
      files.push_back(f.path());
    }
  }
  EXPECT_GE(regressions, 10u);
  ASSERT_GE(files.size(), 10u);
  for (const auto& f : files) {
    EXPECT_NO_THROW(static_cast<void>(load_pcd(f, Eigen::Isometry3d::Identity()))) << f;
  }
}

TEST(LoadPcd, RealScansLoad) {
  const auto dir = test::shared_scans_dir();
  if (!dir) GTEST_SKIP() << "shared scans absent";
  const Scan table = load_pcd(*dir / "table_scene_mug_stereo_textured.pcd");
  EXPECT_EQ(table.width, 640u);
  EXPECT_EQ(table.height, 480u);
  EXPECT_EQ(table.points_in, 307200u);
  EXPECT_EQ(table.finite_points(), 307200u - 97920u);  // MANIFEST.md
  // VIEWPOINT 0 0 0 0 1 0 0: 180 degrees about x. Sample point 153920 (MANIFEST) in the world.
  const Eigen::Vector3f p = table.points_W[153920];
  EXPECT_NEAR(p.x(), 0.000189f, 1e-5f);
  EXPECT_NEAR(p.y(), -0.016286f, 1e-5f);
  EXPECT_NEAR(p.z(), -0.94408f, 1e-5f);
  const Scan room = load_pcd(*dir / "room_scan1.pcd");
  EXPECT_EQ(room.points_in, 112586u);
  EXPECT_EQ(room.finite_points(), 112586u);
  EXPECT_NEAR(room.points_W[56293].x(), -2.398785f, 1e-5f);
}

}  // namespace
}  // namespace sightline::perception
