// The evaluation's pictures: PNG I/O, the camera view (against the ray-cast line-of-sight
// oracle), the top-down plot's geometry and colours, contact sheet layout.

#include "sightline/pictures/pictures.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "../support/expect_throws.hpp"
#include "../support/temp_dir.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/line_of_sight.hpp"
#include "sightline/geometry/mesh_builders.hpp"

namespace sightline::apps {
namespace {

using Eigen::Vector3d;

bool near(Rgb a, Rgb b, int tolerance) {
  return std::abs(a.r - b.r) <= tolerance && std::abs(a.g - b.g) <= tolerance &&
         std::abs(a.b - b.b) <= tolerance;
}

std::string str(Rgb c) {
  return "(" + std::to_string(c.r) + ", " + std::to_string(c.g) + ", " + std::to_string(c.b) + ")";
}

bool reddish(Rgb c) { return c.r > c.g + 40 && c.r > c.b + 40; }

constexpr Rgb kWhite{255, 255, 255};

// ---------------------------------------------------------------------------------------------
// Image and PNG

TEST(Image, SetIgnoresOutsideAndAtChecks) {
  Image image(3, 2, Rgb{1, 2, 3});
  EXPECT_EQ(image.pixels.size(), 18u);
  image.set(2, 1, Rgb{9, 8, 7});
  image.set(3, 1, Rgb{9, 8, 7});
  image.set(-1, 0, Rgb{9, 8, 7});
  EXPECT_EQ(image.at(2, 1), (Rgb{9, 8, 7}));
  EXPECT_EQ(image.at(0, 0), (Rgb{1, 2, 3}));
  EXPECT_THROW(static_cast<void>(image.at(3, 0)), std::out_of_range);
  EXPECT_THROW(Image(-1, 2, Rgb{}), InputError);
}

TEST(Png, RoundTripIsPixelExact) {
  test::TempDir dir;
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> byte(0, 255);
  Image image(37, 23, Rgb{});
  for (auto& p : image.pixels) p = static_cast<std::uint8_t>(byte(rng));
  write_png(dir.file("a.png"), image);
  const Image back = read_png(dir.file("a.png"));
  EXPECT_EQ(back.width, 37);
  EXPECT_EQ(back.height, 23);
  EXPECT_EQ(back.pixels, image.pixels);
  EXPECT_EQ(dir.file_count(), 1u);  // no temporary file left
}

TEST(Png, UnwritablePathThrowsFileErrorAndLeavesNoFile) {
  test::TempDir dir;
  const auto path = dir.path() / "missing-folder" / "a.png";
  EXPECT_THROWS_MESSAGE(write_png(path, Image(4, 4, kWhite)), FileError, path.string());
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_EQ(dir.file_count(), 0u);
  EXPECT_THROWS_MESSAGE(write_png(dir.file("empty.png"), Image()), InputError, "empty.png");
  EXPECT_EQ(dir.file_count(), 0u);
}

TEST(Png, ReadingANonPngThrowsInputErrorNamingTheFile) {
  test::TempDir dir;
  const auto path = dir.write("fake.png", "this is not a PNG file\n");
  EXPECT_THROWS_MESSAGE(static_cast<void>(read_png(path)), InputError, path.string());
  const auto missing = dir.file("missing.png");
  EXPECT_THROWS_MESSAGE(static_cast<void>(read_png(missing)), FileError, missing.string());
}

// ---------------------------------------------------------------------------------------------
// Text

TEST(Text, GlyphsCoverTheirBitsScaled) {
  EXPECT_EQ(text_width("abc"), 17);
  EXPECT_EQ(text_width("abc", 2), 34);
  EXPECT_EQ(text_width("ab\nabcd"), 23);
  Image image(20, 20, kWhite);
  draw_text(image, 3, 4, "I", Rgb{0, 0, 0}, 2);  // columns 0x00 0x41 0x7F 0x41 0x00: 11 dots
  int black = 0;
  for (int y = 0; y < 20; ++y) {
    for (int x = 0; x < 20; ++x) {
      if (image.at(x, y) == Rgb{0, 0, 0}) {
        ++black;
        EXPECT_TRUE(x >= 3 && x < 13 && y >= 4 && y < 18) << x << ", " << y;
      }
    }
  }
  EXPECT_EQ(black, 11 * 4);
  EXPECT_THROW(draw_text(image, 0, 0, "x", Rgb{}, 0), InputError);
}

// ---------------------------------------------------------------------------------------------
// Camera view

ViewCamera identity_camera() { return ViewCamera{}; }  // at the origin looking along world +z

Rgb centre_pixel(const View& view) {
  return view.image.at(view.image.width / 2, view.image.height / 2);
}

TEST(RenderView, TargetInFrontWithNothingBetweenIsSeen) {
  ViewScene scene;
  scene.target_W = {0, 0, 2};
  const View view = render_view(scene, identity_camera());
  EXPECT_TRUE(view.target_seen);
  EXPECT_EQ(view.image.width, 160);
  EXPECT_EQ(view.image.height, 120);
  EXPECT_EQ(centre_pixel(view), kTargetColour);
  EXPECT_EQ(view.image.at(0, 0), kSeenBorderColour);
  EXPECT_EQ(view.image.at(159, 119), kSeenBorderColour);
  // Far from the target: sky.
  EXPECT_NE(view.image.at(20, 20), kTargetColour);
}

TEST(RenderView, BoxBetweenHidesTheTarget) {
  ViewScene scene;
  scene.target_W = {0, 0, 2};
  scene.occluders.push_back(geometry::make_box({-0.3, -0.3, 0.9}, {0.3, 0.3, 1.1}));
  const View view = render_view(scene, identity_camera());
  EXPECT_FALSE(view.target_seen);
  EXPECT_TRUE(near(centre_pixel(view), kOccluderColour, 1)) << str(centre_pixel(view));
  EXPECT_EQ(view.image.at(0, 0), kHiddenBorderColour);
}

TEST(RenderView, ObstaclesAreDrawnButDoNotCountAsOcclusion) {
  ViewScene scene;
  scene.target_W = {0, 0, 2};
  scene.obstacles.push_back(geometry::make_box({-0.3, -0.3, 0.9}, {0.3, 0.3, 1.1}));
  const View view = render_view(scene, identity_camera());
  EXPECT_TRUE(view.target_seen);
  EXPECT_TRUE(near(centre_pixel(view), kObstacleColour, 1)) << str(centre_pixel(view));
}

TEST(RenderView, TargetBehindOrOutsideTheFieldOfViewIsNotSeen) {
  ViewScene scene;
  for (const Vector3d& target : {Vector3d(0, 0, -2), Vector3d(2, 0, 1), Vector3d(0, -1.5, 1)}) {
    scene.target_W = target;
    const View view = render_view(scene, identity_camera());
    EXPECT_FALSE(view.target_seen) << target.transpose();
    EXPECT_EQ(view.image.at(0, 0), kHiddenBorderColour);
  }
}

TEST(RenderView, OpenOccluderHidesOnlyFromItsFrontSide) {
  // A single square in the plane z = 1 between camera (origin) and target (0, 0, 2).
  geometry::TriangleMesh square;
  square.vertices = {{-0.3, -0.3, 1}, {0.3, -0.3, 1}, {0.3, 0.3, 1}, {-0.3, 0.3, 1}};
  square.triangles = {{0, 1, 2}, {0, 2, 3}};  // normal +z: its front faces the target
  ViewScene scene;
  scene.target_W = {0, 0, 2};
  scene.occluders = {square};
  EXPECT_FALSE(render_view(scene, identity_camera()).target_seen);
  scene.occluders[0].triangles = {{0, 2, 1}, {0, 3, 2}};  // normal -z: its back faces the target
  const View view = render_view(scene, identity_camera());
  EXPECT_TRUE(view.target_seen);
  EXPECT_TRUE(near(centre_pixel(view), kOccluderColour, 1));  // still drawn
}

TEST(RenderView, RejectsBadCameras) {
  ViewCamera camera;
  camera.width = 0;
  EXPECT_THROW(static_cast<void>(render_view(ViewScene{}, camera)), InputError);
  camera = ViewCamera{};
  camera.horizontal_fov = 4.0;
  EXPECT_THROW(static_cast<void>(render_view(ViewScene{}, camera)), InputError);
}

// A rotation taking the camera's +z onto `forward`.
Eigen::Matrix3d looking_along(const Vector3d& forward) {
  const Vector3d z = forward.normalized();
  const Vector3d helper = std::abs(z.z()) < 0.9 ? Vector3d::UnitZ() : Vector3d::UnitX();
  const Vector3d x = helper.cross(z).normalized();
  Eigen::Matrix3d R;
  R << x, z.cross(x), z;
  return R;
}

TEST(RenderView, TargetSeenAgreesWithTheLineOfSightOracle) {
  std::mt19937 rng(20240613);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), fraction(0.0, 1.0);
  auto random_vector = [&] { return Vector3d(unit(rng), unit(rng), unit(rng)); };
  ViewCamera camera;
  camera.width = 40;
  camera.height = 30;
  int seen = 0, hidden = 0;
  for (int trial = 0; trial < 200; ++trial) {
    ViewScene scene;
    scene.target_W = random_vector();
    const Vector3d eye =
        scene.target_W + (1.5 + 2.5 * fraction(rng)) * random_vector().normalized();
    // Boxes (closed) and one open triangle pair (a tilted square) around the line of sight.
    std::vector<geometry::Occluder> occluders;
    const int boxes = 1 + trial % 3;
    for (int b = 0; b < boxes; ++b) {
      const Vector3d at =
          eye + (0.2 + 0.6 * fraction(rng)) * (scene.target_W - eye) + 0.3 * random_vector();
      const Vector3d half = Vector3d::Constant(0.05) + 0.15 * (random_vector().cwiseAbs());
      occluders.push_back({"box", geometry::make_box(at - half, at + half)});
    }
    {
      const Vector3d at =
          eye + (0.2 + 0.6 * fraction(rng)) * (scene.target_W - eye) + 0.2 * random_vector();
      const Vector3d u = 0.3 * random_vector(), v = 0.3 * random_vector();
      geometry::TriangleMesh square;
      square.vertices = {at - u - v, at + u - v, at + u + v, at - u + v};
      square.triangles = {{0, 1, 2}, {0, 2, 3}};
      occluders.push_back({"square", square});
    }
    for (const auto& o : occluders) scene.occluders.push_back(o.mesh);

    // Looking roughly at the target, with the target's centre inside the field of view.
    const Eigen::Matrix3d look = looking_along(scene.target_W - eye);
    Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
    X_WC.translation() = eye;
    for (;;) {
      const Eigen::AngleAxisd tilt(0.35 * fraction(rng), random_vector().normalized());
      X_WC.linear() = look * tilt.toRotationMatrix();
      const Vector3d p_C = X_WC.inverse() * scene.target_W;
      if (std::abs(p_C.x()) < 0.9 * p_C.z() * std::tan(camera.horizontal_fov / 2) &&
          std::abs(p_C.y()) < 0.9 * p_C.z() * std::tan(camera.vertical_fov / 2)) {
        break;
      }
    }
    camera.X_WC = X_WC;

    const geometry::LineOfSightOracle oracle(occluders);
    const bool expected = !oracle.occluded(eye, scene.target_W);
    const View view = render_view(scene, camera);
    ASSERT_EQ(view.target_seen, expected) << "trial " << trial;
    (expected ? seen : hidden) += 1;
  }
  // Both outcomes are exercised.
  EXPECT_GT(seen, 30);
  EXPECT_GT(hidden, 30);
}

// ---------------------------------------------------------------------------------------------
// Top-down plot

// Region [0, 3] x [0, 3]; an occluder over the square [1, 2] x [1, 2]:
//
//   3 +-----------+
//     |    ###    |
//     |    ###    |   path along y = 0.5, seen for x < 1.5, not seen after
//   0 +--=====~~~~+
//     0           3
TopDownPlot square_plot() {
  TopDownPlot plot;
  plot.size = 300;
  plot.region = Eigen::AlignedBox2d(Eigen::Vector2d(0, 0), Eigen::Vector2d(3, 3));
  plot.occluders.push_back({"square", geometry::make_box({1, 1, 0}, {2, 2, 1})});
  plot.target_W = {1.5, 2.7, 0};
  plot.title = "square";
  PlotPath path;
  path.label = "visibility-aware";
  path.colour = Rgb{0, 90, 200};
  for (int i = 0; i <= 240; ++i) {
    const double x = 0.3 + 0.01 * i;
    path.sensor_W.emplace_back(x, 0.5, 0.3);
    path.seen.push_back(x < 1.5);
  }
  plot.paths.push_back(path);
  return plot;
}

Rgb pixel_at(const Image& image, const TopDownPlot& plot, const Vector3d& p_W) {
  const Eigen::Vector2d px = top_down_pixel(plot, p_W);
  return image.at(static_cast<int>(std::floor(px.x())), static_cast<int>(std::floor(px.y())));
}

TEST(PlotTopDown, OccluderSquareFillsItsPixels) {
  const TopDownPlot plot = square_plot();
  const Image image = plot_top_down(plot);
  EXPECT_EQ(image.width, 300);
  EXPECT_EQ(image.height, 300);
  const Rgb inside = pixel_at(image, plot, {1.5, 1.5, 0});
  EXPECT_TRUE(reddish(inside)) << str(inside);
  for (const Vector3d& outside :
       {Vector3d(0.3, 2.7, 0), Vector3d(2.7, 1.4, 0), Vector3d(1.3, 0.8, 0)}) {
    EXPECT_EQ(pixel_at(image, plot, outside), kWhite) << outside.transpose();
  }
  // Equal scale, x right, y up.
  const Eigen::Vector2d a = top_down_pixel(plot, {1, 1, 0}), b = top_down_pixel(plot, {2, 2, 0});
  EXPECT_GT(b.x(), a.x());
  EXPECT_LT(b.y(), a.y());
  EXPECT_NEAR(b.x() - a.x(), a.y() - b.y(), 1e-9);
}

TEST(PlotTopDown, PathIsInItsColourWhereSeenAndInTheWarningColourWhereNot) {
  const TopDownPlot plot = square_plot();
  const Image image = plot_top_down(plot);
  for (const double x : {0.6, 0.9, 1.2}) {
    EXPECT_EQ(pixel_at(image, plot, {x, 0.5, 0}), plot.paths[0].colour) << x;
  }
  for (const double x : {1.8, 2.1, 2.4}) {
    EXPECT_EQ(pixel_at(image, plot, {x, 0.5, 0}), kNotSeenColour) << x;
  }
  EXPECT_EQ(pixel_at(image, plot, {0.9, 0.6, 0}), kWhite);  // beside the path
}

TEST(PlotTopDown, SizeAsAskedAndFittedRegionShowsEverything) {
  TopDownPlot plot = square_plot();
  plot.region = Eigen::AlignedBox2d();  // fit
  plot.size = 640;
  const Image image = plot_top_down(plot);
  EXPECT_EQ(image.width, 640);
  EXPECT_EQ(image.height, 640);
  for (const Vector3d& p : plot.paths[0].sensor_W) {
    const Eigen::Vector2d px = top_down_pixel(plot, p);
    EXPECT_TRUE(px.x() > 0 && px.x() < 640 && px.y() > 0 && px.y() < 640) << p.transpose();
  }
  EXPECT_TRUE(reddish(pixel_at(image, plot, {1.5, 1.5, 0})));
}

TEST(PlotTopDown, RejectsMismatchedSeenFlags) {
  TopDownPlot plot = square_plot();
  plot.paths[0].seen.pop_back();
  EXPECT_THROWS_MESSAGE(static_cast<void>(plot_top_down(plot)), InputError, "visibility-aware");
  plot = square_plot();
  plot.size = 50;
  EXPECT_THROW(static_cast<void>(plot_top_down(plot)), InputError);
}

// ---------------------------------------------------------------------------------------------
// Contact sheet

TEST(ContactSheet, SizesAddUpWithTheGaps) {
  const Rgb red{255, 0, 0}, green{0, 255, 0}, blue{0, 0, 255};
  const std::vector<std::vector<Image>> rows = {{Image(20, 10, red), Image(30, 15, green)},
                                                {Image(40, 5, blue)}};
  const Image sheet = contact_sheet(rows, {"row one", ""}, 6);
  // Widest row 20 + 6 + 30 = 56 (wider than "row one", 41 px); one caption line of 8 + 6.
  EXPECT_EQ(sheet.width, 6 + 56 + 6);
  EXPECT_EQ(sheet.height, 6 + (8 + 6) + 15 + 6 + 5 + 6);
  EXPECT_EQ(sheet.at(6, 20), red);
  EXPECT_EQ(sheet.at(6 + 19, 20 + 9), red);
  EXPECT_EQ(sheet.at(6 + 20 + 6, 20), green);
  EXPECT_EQ(sheet.at(6 + 20 + 6 + 29, 20 + 14), green);
  EXPECT_EQ(sheet.at(6, 20 + 15 + 6), blue);
  EXPECT_EQ(sheet.at(6 + 20, 20), kWhite);  // the gap
  const Image no_captions = contact_sheet(rows, {}, 0);
  EXPECT_EQ(no_captions.width, 50);
  EXPECT_EQ(no_captions.height, 20);
  EXPECT_THROW(static_cast<void>(contact_sheet(rows, {"one"}, 6)), InputError);
  EXPECT_THROW(static_cast<void>(contact_sheet(rows, {}, -1)), InputError);
}

}  // namespace
}  // namespace sightline::apps
