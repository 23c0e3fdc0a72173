// The top-down plot as SVG: well-formed (a small XML reader here, and xmllint when installed),
// its elements where the layout puts them, deterministic bytes.

#include "sightline/pictures/top_down.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "../support/expect_throws.hpp"
#include "../support/temp_dir.hpp"
#include "sightline/geometry/cancellation.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_builders.hpp"

namespace sightline::apps {
namespace {

using Eigen::Vector3d;

// ---------------------------------------------------------------------------------------------
// A small XML reader: enough to check that tags nest and to find elements by name and parent.

struct Element {
  std::string name;
  std::map<std::string, std::string> attributes;
  std::vector<std::string> ancestors;  // ids (or names) of the enclosing elements, outermost first
  std::string text;                    // character data directly inside
  [[nodiscard]] double number(const std::string& attribute) const {
    return std::stod(attributes.at(attribute));
  }
};

// Parses `xml` into its elements in document order; fails the test (and returns what it has)
// when tags do not nest or an attribute is malformed.
std::vector<Element> parse_xml(const std::string& xml) {
  std::vector<Element> elements;
  std::vector<std::size_t> open;  // indices into elements
  std::size_t i = 0;
  auto label = [&](const Element& e) {
    return e.attributes.contains("id") ? e.attributes.at("id") : e.name;
  };
  while (i < xml.size()) {
    if (xml[i] != '<') {
      const std::size_t next = xml.find('<', i);
      const std::string text = xml.substr(i, next - i);
      if (!open.empty()) {
        elements[open.back()].text += text;
      } else if (text.find_first_not_of(" \n") != std::string::npos) {
        ADD_FAILURE() << "text outside the root element: " << text;
      }
      i = next == std::string::npos ? xml.size() : next;
      continue;
    }
    if (xml.compare(i, 2, "<?") == 0) {
      i = xml.find("?>", i) + 2;
      continue;
    }
    if (xml.compare(i, 4, "<!--") == 0) {
      i = xml.find("-->", i) + 3;
      continue;
    }
    const std::size_t end = xml.find('>', i);
    if (end == std::string::npos) {
      ADD_FAILURE() << "unterminated tag at " << i;
      break;
    }
    std::string tag = xml.substr(i + 1, end - i - 1);
    i = end + 1;
    if (tag.starts_with('/')) {
      if (open.empty() || elements[open.back()].name != tag.substr(1)) {
        ADD_FAILURE() << "closing tag " << tag << " does not match";
        return elements;
      }
      open.pop_back();
      continue;
    }
    const bool empty = tag.ends_with('/');
    if (empty) tag.pop_back();
    Element e;
    std::istringstream in(tag);
    in >> e.name;
    for (const std::size_t k : open) e.ancestors.push_back(label(elements[k]));
    std::size_t at = e.name.size();
    while ((at = tag.find_first_not_of(' ', at)) != std::string::npos) {
      const std::size_t eq = tag.find("=\"", at);
      const std::size_t close = eq == std::string::npos ? eq : tag.find('"', eq + 2);
      if (close == std::string::npos) {
        ADD_FAILURE() << "malformed attribute in <" << tag << ">";
        break;
      }
      const std::string key = tag.substr(at, eq - at);
      if (e.attributes.contains(key)) ADD_FAILURE() << "attribute " << key << " twice";
      e.attributes[key] = tag.substr(eq + 2, close - eq - 2);
      at = close + 1;
    }
    elements.push_back(std::move(e));
    if (!empty) open.push_back(elements.size() - 1);
  }
  EXPECT_TRUE(open.empty()) << "unclosed elements";
  return elements;
}

bool inside(const Element& e, const std::string& ancestor) {
  return std::find(e.ancestors.begin(), e.ancestors.end(), ancestor) != e.ancestors.end();
}

std::vector<Element> find(const std::vector<Element>& elements, const std::string& name,
                          const std::string& ancestor) {
  std::vector<Element> out;
  for (const auto& e : elements) {
    if (e.name == name && inside(e, ancestor)) out.push_back(e);
  }
  return out;
}

std::string hex(Rgb c) {
  char text[8];
  std::snprintf(text, sizeof text, "#%02x%02x%02x", c.r, c.g, c.b);
  return text;
}

// ---------------------------------------------------------------------------------------------

// Region [0, 3] x [0, 3]; an occluder over the square [1, 2] x [1, 2], an obstacle (a wall,
// its faces projecting to lines) on x = 2.5; four roadmap nodes:
//
//   3 +-----------+
//     |  . ###  | |
//     |  . ###  | |   path along y = 0.5, seen for x < 1.5, not seen after
//   0 +--=====~~~~+
//     0           3
TopDownPlot square_plot() {
  TopDownPlot plot;
  plot.size = 300;
  plot.region = Eigen::AlignedBox2d(Eigen::Vector2d(0, 0), Eigen::Vector2d(3, 3));
  plot.occluders.push_back({"square", geometry::make_box({1, 1, 0}, {2, 2, 1})});
  geometry::TriangleMesh wall;
  wall.vertices = {{2.5, 1, 0}, {2.5, 2, 0}, {2.5, 2, 1}, {2.5, 1, 1}};
  wall.triangles = {{0, 1, 2}, {0, 2, 3}};
  plot.obstacles.push_back({"wall", wall});
  plot.roadmap_W = {{0.5, 1, 0.2}, {0.5, 1.5, 0.2}, {0.5, 2, 0.2}, {0.5, 2.5, 0.2}};
  plot.target_W = {1.5, 2.7, 0};
  plot.title = "square";
  PlotPath path;
  path.label = "visibility-aware";
  path.colour = Rgb{0, 90, 200};
  for (int i = 0; i <= 240; ++i) {
    const double x = 0.3 + 0.01 * i;
    path.sensor_W.emplace_back(x, 0.5, 0.3);
    path.seen.push_back(i < 120);  // x < 1.5
  }
  plot.paths.push_back(path);
  return plot;
}

std::vector<Eigen::Vector2d> points_of(const Element& polyline) {
  std::vector<Eigen::Vector2d> out;
  std::istringstream in(polyline.attributes.at("points"));
  double x = 0, y = 0;
  char comma = 0;
  while (in >> x >> comma >> y) out.emplace_back(x, y);
  return out;
}

TEST(TopDownSvg, IsWellFormedWithOneElementPerThing) {
  const TopDownPlot plot = square_plot();
  const std::string svg = top_down_svg(plot);
  ASSERT_TRUE(svg.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg "));
  const auto elements = parse_xml(svg);
  ASSERT_FALSE(elements.empty());
  const Element& root = elements.front();
  EXPECT_EQ(root.name, "svg");
  EXPECT_EQ(root.attributes.at("xmlns"), "http://www.w3.org/2000/svg");
  EXPECT_EQ(root.attributes.at("width"), "300");
  EXPECT_EQ(root.attributes.at("viewBox"), "0 0 300 300");
  EXPECT_EQ(find(elements, "circle", "roadmap").size(), plot.roadmap_W.size());
  // One footprint per mesh, each used twice (filled; outlined outside itself).
  EXPECT_EQ(find(elements, "path", "defs").size(), 2u);
  EXPECT_EQ(find(elements, "use", "occluders").size(), 2u);
  EXPECT_EQ(find(elements, "use", "obstacles").size(), 2u);
  for (const auto& use : find(elements, "use", "svg")) {
    EXPECT_TRUE(svg.find("id=\"" + use.attributes.at("xlink:href").substr(1) + "\"") !=
                std::string::npos);
  }
  // The occluder's faces: 12 triangles of the box, the wall's 2.
  const auto defs = find(elements, "path", "defs");
  EXPECT_EQ(std::count(defs[1].attributes.at("d").begin(), defs[1].attributes.at("d").end(), 'Z'),
            12);
  EXPECT_EQ(defs[0].attributes.at("id"), "obstacle-1");
  // Start and destination, the title, the legend (scale bar, path, not seen, occluder, obstacle,
  // roadmap node, target, S/D).
  std::vector<std::string> texts;
  for (const auto& t : find(elements, "text", "svg")) texts.push_back(t.text);
  EXPECT_EQ(texts,
            (std::vector<std::string>{"S", "D", "square", "0.5 m", "visibility-aware",
                                      "target not seen", "occluder", "obstacle", "roadmap node",
                                      "target", "S, D: start, destination"}));
  EXPECT_EQ(find(elements, "title", "occluders").front().text, "square");
}

TEST(TopDownSvg, MarkersAreWhereTopDownPixelPutsThem) {
  const TopDownPlot plot = square_plot();
  const auto elements = parse_xml(top_down_svg(plot));
  const auto target = find(elements, "circle", "target");
  ASSERT_EQ(target.size(), 1u);
  const Eigen::Vector2d px = top_down_pixel(plot, plot.target_W);
  EXPECT_NEAR(target[0].number("cx"), px.x(), 0.005);
  EXPECT_NEAR(target[0].number("cy"), px.y(), 0.005);
  const auto roadmap = find(elements, "circle", "roadmap");
  for (std::size_t i = 0; i < roadmap.size(); ++i) {
    const Eigen::Vector2d p = top_down_pixel(plot, plot.roadmap_W[i]);
    EXPECT_NEAR(roadmap[i].number("cx"), p.x(), 0.005);
    EXPECT_NEAR(roadmap[i].number("cy"), p.y(), 0.005);
  }
  // S and D: the first and last samples of the path.
  const auto ends = find(elements, "circle", "ends");
  ASSERT_EQ(ends.size(), 4u);  // a white disc and a ring each
  const Eigen::Vector2d s = top_down_pixel(plot, plot.paths[0].sensor_W.front());
  const Eigen::Vector2d d = top_down_pixel(plot, plot.paths[0].sensor_W.back());
  EXPECT_NEAR(ends[0].number("cx"), s.x(), 0.005);
  EXPECT_NEAR(ends[2].number("cx"), d.x(), 0.005);
  EXPECT_NEAR(ends[2].number("cy"), d.y(), 0.005);
  // Equal scale, x right, y up.
  const Eigen::Vector2d a = top_down_pixel(plot, {1, 1, 0}), b = top_down_pixel(plot, {2, 2, 0});
  EXPECT_GT(b.x(), a.x());
  EXPECT_LT(b.y(), a.y());
  EXPECT_NEAR(b.x() - a.x(), a.y() - b.y(), 1e-9);
}

TEST(TopDownSvg, PathIsInItsColourWhereSeenAndInTheWarningColourWhereNot) {
  const TopDownPlot plot = square_plot();
  const auto elements = parse_xml(top_down_svg(plot));
  const auto runs = find(elements, "polyline", "path-1");
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].attributes.at("stroke"), hex(plot.paths[0].colour));
  EXPECT_EQ(runs[1].attributes.at("stroke"), hex(kNotSeenColour));
  // The seen run: samples 0..119 and the midpoint to sample 120; the other from that midpoint.
  const auto seen = points_of(runs[0]), lost = points_of(runs[1]);
  EXPECT_EQ(seen.size(), 121u);
  EXPECT_EQ(lost.size(), 122u);
  const Eigen::Vector2d change = top_down_pixel(plot, {1.495, 0.5, 0.3});
  EXPECT_NEAR(seen.back().x(), change.x(), 0.005);
  EXPECT_NEAR(lost.front().x(), change.x(), 0.005);
  EXPECT_NEAR(seen.front().x(), top_down_pixel(plot, plot.paths[0].sensor_W[0]).x(), 0.005);
  // A single sample is a dot in its colour.
  TopDownPlot one = plot;
  one.paths[0].sensor_W.resize(1);
  one.paths[0].seen.resize(1);
  const auto dot = find(parse_xml(top_down_svg(one)), "circle", "path-1");
  ASSERT_EQ(dot.size(), 1u);
  EXPECT_EQ(dot[0].attributes.at("fill"), hex(plot.paths[0].colour));
}

// Whether `text` holds a run of characters, one per predicate, in order (no <regex>: GCC 12
// warns falsely inside it under ASan, and the sanitizer build uses -Werror).
bool contains_run(const std::string& text, const std::vector<std::function<bool(char)>>& run) {
  for (std::size_t i = 0; i + run.size() <= text.size(); ++i) {
    std::size_t k = 0;
    while (k < run.size() && run[k](text[i + k])) ++k;
    if (k == run.size()) return true;
  }
  return false;
}

bool digit(char c) { return c >= '0' && c <= '9'; }

TEST(TopDownSvg, SameInputSameBytes) {
  const TopDownPlot plot = square_plot();
  const std::string first = top_down_svg(plot);
  EXPECT_EQ(first, top_down_svg(square_plot()));
  TopDownPlot moved = square_plot();
  moved.target_W.x() += 0.1;
  EXPECT_NE(first, top_down_svg(moved));
  // Fixed formatting: no exponents, at most two decimals, no negative zero.
  auto is = [](char wanted) { return [wanted](char c) { return c == wanted; }; };
  auto number_part = [](char c) { return digit(c) || c == '.'; };
  auto not_number_part = [&](char c) { return !number_part(c); };
  EXPECT_FALSE(contains_run(first, {digit, [](char c) { return c == 'e' || c == 'E'; },
                                    [](char c) { return c == '-' || c == '+'; }, digit}));
  EXPECT_FALSE(contains_run(first, {is('.'), digit, digit, digit}));
  EXPECT_FALSE(contains_run(first, {not_number_part, is('-'), is('0'), not_number_part}));
  // The checks can fail: each finds its pattern in text made to hold it.
  EXPECT_TRUE(contains_run("x=1e-5", {digit, is('e'), is('-'), digit}));
  EXPECT_TRUE(contains_run("x=1.234", {is('.'), digit, digit, digit}));
  EXPECT_TRUE(contains_run("x=-0 ", {not_number_part, is('-'), is('0'), not_number_part}));
}

TEST(TopDownSvg, FittedRegionShowsEverything) {
  TopDownPlot plot = square_plot();
  plot.region = Eigen::AlignedBox2d();  // fit
  plot.size = 640;
  const auto elements = parse_xml(top_down_svg(plot));
  EXPECT_EQ(elements.front().attributes.at("width"), "640");
  const Element area = find(elements, "rect", "plot-area").at(0);
  for (const Vector3d& p : plot.paths[0].sensor_W) {
    const Eigen::Vector2d px = top_down_pixel(plot, p);
    EXPECT_TRUE(px.x() > area.number("x") && px.x() < area.number("x") + area.number("width") &&
                px.y() > area.number("y") && px.y() < area.number("y") + area.number("height"))
        << p.transpose();
  }
}

TEST(TopDownSvg, TextIsEscaped) {
  TopDownPlot plot = square_plot();
  plot.title = "a < b & \"c\" \x01 \xff \xc2\xb5m";
  plot.paths[0].label = "<path>";
  const std::string svg = top_down_svg(plot);
  EXPECT_NE(svg.find(">a &lt; b &amp; &quot;c&quot; ? ? \xc2\xb5m</text>"), std::string::npos);
  EXPECT_NE(svg.find("<title>&lt;path&gt;</title>"), std::string::npos);
  EXPECT_FALSE(parse_xml(svg).empty());
}

// A validating parser, when there is one: xmllint checks well-formedness (and UTF-8).
TEST(TopDownSvg, XmllintAcceptsIt) {
  if (std::system("command -v xmllint > /dev/null 2>&1") != 0) GTEST_SKIP() << "no xmllint";
  test::TempDir dir;
  TopDownPlot plot = square_plot();
  plot.title = "a < b & \"c\" \xc2\xb5m \xff";
  write_svg(dir.file("plot.svg"), top_down_svg(plot));
  const std::string command = "xmllint --noout '" + dir.file("plot.svg").string() + "' 2>&1";
  EXPECT_EQ(std::system(command.c_str()), 0);
}

TEST(TopDownSvg, WriteSvgWritesTheBytesAtomically) {
  test::TempDir dir;
  const std::string svg = top_down_svg(square_plot());
  write_svg(dir.file("a.svg"), svg);
  std::ifstream in(dir.file("a.svg"), std::ios::binary);
  const std::string back{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  EXPECT_EQ(back, svg);
  EXPECT_EQ(dir.file_count(), 1u);
  const auto path = dir.path() / "missing-folder" / "a.svg";
  EXPECT_THROWS_MESSAGE(write_svg(path, svg), FileError, path.string());
  EXPECT_EQ(dir.file_count(), 1u);
}

TEST(TopDownSvg, RejectsBadInputAndStopsWhenCancelled) {
  TopDownPlot plot = square_plot();
  plot.paths[0].seen.pop_back();
  EXPECT_THROWS_MESSAGE(static_cast<void>(top_down_svg(plot)), InputError, "visibility-aware");
  plot = square_plot();
  plot.size = 50;
  EXPECT_THROW(static_cast<void>(top_down_svg(plot)), InputError);
  EXPECT_THROW(static_cast<void>(top_down_pixel(plot, {0, 0, 0})), InputError);
  plot = square_plot();
  plot.roadmap_W.push_back({std::nan(""), 0, 0});
  EXPECT_THROWS_MESSAGE(static_cast<void>(top_down_svg(plot)), InputError, "non-finite");
  plot = square_plot();
  plot.cancelled = [] { return true; };
  EXPECT_THROW(static_cast<void>(top_down_svg(plot)), Cancelled);
}

}  // namespace
}  // namespace sightline::apps
