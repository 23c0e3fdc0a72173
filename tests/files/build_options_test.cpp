// The scene build options file: read and written from one definition (build_options_yaml.hpp).

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <functional>

#include "compare.hpp"
#include "expect_throws.hpp"
#include "sightline/files/scene_build_config.hpp"
#include "sightline/geometry/error.hpp"
#include "temp_dir.hpp"

namespace sightline::apps {
namespace {

using perception::SceneBuildOptions;

BuildConfig read_text(const std::string& text) {
  return read_embedded_build_config(text, "scene.yaml", "build_options");
}

TEST(BuildOptions, ReadOfWriteIsIdentityWithEveryFieldSet) {
  const SceneBuildOptions every = test::every_build_option_set();
  const std::string text = build_options_yaml(every);
  test::expect_same(read_text(text).options, every);
  // The same from a file.
  sightline::test::TempDir dir;
  test::expect_same(read_build_config(dir.write("build.yaml", text)).options, every);
  // And the text is a fixed point.
  EXPECT_EQ(build_options_yaml(read_text(text).options), text);
}

TEST(BuildOptions, DefaultsAreWrittenAsScenesStoreThem) {
  // Byte for byte what scenes built before the options had one definition store (and so what
  // their provenance compares against).
  EXPECT_EQ(build_options_yaml(SceneBuildOptions{}),
            "{voxel: 0.01, outliers: {mean_k: 20, stddev: 2}, planes: {enabled: true, distance: "
            "0.02, min_inliers: 500, min_area: 2, max: 3}, clusters: {tolerance: "
            "0.029999999999999999, min_size: 30, max_size: 5000000}, method: auto, methods: [], "
            "thin_ratio: 0.14999999999999999, max_slab_thickness: 0.080000000000000002, "
            "min_slab_thickness: 0.01, slab_cell_factor: 1.5, octree: {resolution: "
            "0.050000000000000003, max_range: -1}, non_occluding: [], self_filter: {boxes: [], "
            "spheres: []}, id_prefix: object_}");
  test::expect_same(read_text(build_options_yaml(SceneBuildOptions{})).options,
                    SceneBuildOptions{});
}

TEST(BuildOptions, AMissingKeyKeepsTheDefault) {
  SceneBuildOptions expected;
  expected.voxel = 0.02;
  expected.plane_distance = 0.05;
  test::expect_same(read_text("voxel: 0.02\nplanes: {distance: 0.05}\n").options, expected);
  test::expect_same(read_text("").options, SceneBuildOptions{});
}

TEST(BuildOptions, ScansAndTargetsOfTheFile) {
  sightline::test::TempDir dir;
  const auto c = read_build_config(dir.write(
      "b.yaml", "scans: [a.pcd, 'b.pcd@0,0,1,1,0,0,0']\ntargets: [[1, 2, 3]]\nvoxel: 0.02\n"));
  ASSERT_EQ(c.scans.size(), 2u);
  EXPECT_EQ(c.scans[0], (dir.path() / "a.pcd").string());
  EXPECT_EQ(c.scans[1], (dir.path() / "b.pcd").string() + "@0,0,1,1,0,0,0");
  ASSERT_EQ(c.targets.size(), 1u);
  EXPECT_EQ(c.targets[0], Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(c.options.voxel, 0.02);
}

TEST(BuildOptions, UnknownKeysAndBadValuesNameTheLineAndField) {
  sightline::test::TempDir dir;
  auto refused = [&](const std::string& text) {
    try {
      (void)read_build_config(dir.write("b.yaml", text));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(refused("voxel: 0.01\nplanes:\n  distanse: 0.02\n")
                .find("b.yaml:3: field 'planes.distanse': unknown key (expected enabled, "
                      "distance, min_inliers, min_area, max, min_share or angle_deg)"),
            std::string::npos);
  EXPECT_NE(refused("voxel: 0.01\n\nvoxl: 2\n").find("b.yaml:3: field 'voxl': unknown key"),
            std::string::npos);
  EXPECT_NE(refused("split: {enabled: true, min_fraction: 2}\n")
                .find("b.yaml:1: field 'split.min_fraction': must be in (0, 1]"),
            std::string::npos);
  EXPECT_NE(refused("methods:\n  - {index: 1, method: hul}\n")
                .find("b.yaml:2: field 'methods[0].method': unknown reconstruction method 'hul'"),
            std::string::npos);
  EXPECT_NE(refused("self_filter:\n  boxes:\n    - {min: [0, 0, 0], max: [1, 1, 0]}\n")
                .find("b.yaml:3: field 'self_filter.boxes[0]': needs min < max"),
            std::string::npos);
  // Stored text has no lines of the file: the message names the field holding it.
  EXPECT_THROWS_MESSAGE((void)read_text("{voxel: -1}"), InputError,
                        "scene.yaml: field 'build_options.voxel': must be positive");
}

TEST(BuildOptions, EveryFieldIsACommandLineOption) {
  // The fields the file writes with every option set (flattened to dotted keys) are the fields
  // the command line offers, in the same order.
  const auto fields = build_option_fields();
  std::vector<std::string> keys;
  const std::function<void(const YAML::Node&, const std::string&)> walk =
      [&](const YAML::Node& node, const std::string& prefix) {
        for (const auto& entry : node) {
          const std::string key = prefix + entry.first.as<std::string>();
          if (entry.second.IsMap() && key != "crop") {
            walk(entry.second, key + ".");
          } else {
            keys.push_back(key);
          }
        }
      };
  walk(YAML::Load(build_options_yaml(test::every_build_option_set())), "");
  std::vector<std::string> offered;
  for (const auto& f : fields) offered.push_back(f.key);
  EXPECT_EQ(keys, offered);
  for (const auto& f : fields) {
    EXPECT_EQ(f.flag.rfind("--", 0), 0u) << f.flag;
    EXPECT_EQ(f.flag.find_first_of("._"), std::string::npos) << f.flag;
    EXPECT_NE(f.description.find("(default: "), std::string::npos) << f.key;
    EXPECT_GT(f.description.size(), 20u) << f.key;
  }
}

TEST(BuildOptions, CommandLineValuesOverTheFileWithTheFilesChecks) {
  SceneBuildOptions o = read_text("voxel: 0.015\nmethod: slab\noutliers: {mean_k: 5}\n").options;
  apply_build_options(o,
                      {{"voxel", {"0.02"}},
                       {"outliers.stddev", {"1.5"}},
                       {"crop", {"{min: [-1, -1, 0], max: [1, 1, 2]}"}},
                       {"self_filter.spheres",
                        {"{centre: [0, 0, 0], radius: 0.2}", "{centre: [1, 0, 0], radius: 0.1}"}},
                       {"methods", {"{index: 1, method: hull}"}}});
  EXPECT_EQ(o.voxel, 0.02);
  EXPECT_EQ(o.method, perception::ReconstructionMethod::slab);  // from the file
  EXPECT_EQ(o.outlier_mean_k, 5);                               // from the file
  EXPECT_EQ(o.outlier_stddev, 1.5);
  ASSERT_TRUE(o.crop.has_value());
  EXPECT_EQ(o.crop->max_W, Eigen::Vector3d(1, 1, 2));
  ASSERT_EQ(o.drop_spheres.size(), 2u);
  EXPECT_EQ(o.drop_spheres[1].radius, 0.1);
  ASSERT_EQ(o.method_by_index.size(), 1u);
  EXPECT_EQ(o.method_by_index[0].second, perception::ReconstructionMethod::hull);
  EXPECT_THROWS_MESSAGE(apply_build_options(o, {{"voxel", {"-1"}}}), InputError,
                        "--voxel '-1': must be positive");
  EXPECT_THROWS_MESSAGE(apply_build_options(o, {{"octree.resolution", {"0.0001"}}}), InputError,
                        "--octree-resolution '0.0001': must be between 0.001 and 10 m");
  EXPECT_THROWS_MESSAGE(apply_build_options(o, {{"clusters.min_size", {"abc"}}}), InputError,
                        "--clusters-min-size 'abc': ");
  EXPECT_THROWS_MESSAGE(apply_build_options(o, {{"crop", {"{min: [0, 0]"}}}), InputError,
                        "--crop '{min: [0, 0]': not a YAML value");
  EXPECT_THROWS_MESSAGE(apply_build_options(o, {{"nonsense", {"1"}}}), InputError,
                        "unknown build option 'nonsense'");
  EXPECT_EQ(o.voxel, 0.02);  // unchanged by the refused values
}

TEST(BuildOptions, UnitsInTheFile) {
  EXPECT_FALSE(read_text("voxel: 0.02\n").units.has_value());
  sightline::test::TempDir dir;
  EXPECT_EQ(read_build_config(dir.write("b.yaml", "units: mm\n")).units, perception::Units::mm);
  EXPECT_THROWS_MESSAGE((void)read_build_config(dir.write("c.yaml", "units: inch\n")), InputError,
                        "c.yaml:1: field 'units': 'inch': expected m or mm");
}

}  // namespace
}  // namespace sightline::apps
