#include "formats/path_input.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/conventions.h"
#include "core/error.h"

namespace svr {
namespace {

using Eigen::Vector2d;

DrawnStroke read(const std::string& text, PathInputOptions options = {}, const std::string& where = "test") {
  return read_drawn_path(text, where, options);
}

// The error message, "what (where)", of reading `text`.
std::string error_of(const std::string& text, PathInputOptions options = {}, const std::string& where = "test") {
  try {
    read_drawn_path(text, where, options);
  } catch (const InputError& e) {
    return e.message();
  }
  return "no error";
}

void expect_points(const FloorPoints& actual, const FloorPoints& expected, double tolerance = 1e-12) {
  ASSERT_EQ(actual.size(), expected.size());
  for (size_t i = 0; i < actual.size(); ++i)
    EXPECT_LT((actual[i] - expected[i]).norm(), tolerance) << "point " << i << ": (" << actual[i].x() << ", "
                                                           << actual[i].y() << ")";
}

// ---- SVG helpers: at scale 1 a user unit is a metre and page (x, y) is floor (-x, -y) ----

PathInputOptions scaled(double scale) {
  PathInputOptions options;
  options.scale = scale;
  return options;
}
PathInputOptions forced(PathFormat format) {
  PathInputOptions options;
  options.format = format;
  return options;
}

const PathInputOptions kUnitScale = scaled(1.0);

Vector2d page(double x, double y) { return {-x, -y}; }

std::string svg(const std::string& body) {
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"600\" height=\"400\">" + body + "</svg>";
}
std::string svg_path(const std::string& d) { return svg("<path d=\"" + d + "\"/>"); }

FloorPoints svg_points(const std::string& d) { return read(svg_path(d), kUnitScale).points; }

double distance_to(const FloorPoints& points, const Vector2d& target) {
  double best = INFINITY;
  for (const Vector2d& p : points) best = std::min(best, (p - target).norm());
  return best;
}

// Length of a parametric page curve by fine sampling, the reference for flattened curves.
template <typename Curve>
double reference_length(Curve curve) {
  constexpr int kSamples = 200000;
  double length = 0;
  for (int i = 1; i <= kSamples; ++i)
    length += (curve(static_cast<double>(i) / kSamples) - curve(static_cast<double>(i - 1) / kSamples)).norm();
  return length;
}

// ---- detection ----------------------------------------------------------------------------

TEST(PathInput, DetectsTheFormatByContent) {
  EXPECT_EQ(detect_path_format("\xEF\xBB\xBF  <?xml version=\"1.0\"?><svg/>", "f"), PathFormat::svg);
  EXPECT_EQ(detect_path_format("\n[[0, 0], [1, 1]]", "f"), PathFormat::json);
  EXPECT_EQ(detect_path_format("{\"t\": 0, \"origin\": [0, 1, 0], \"direction\": [0, -1, 1]}", "f"), PathFormat::vr);
  EXPECT_EQ(detect_path_format("x,z\n0,0\n", "f"), PathFormat::csv);
  EXPECT_EQ(detect_path_format("# a comment\n0 0\n1 1\n", "f"), PathFormat::csv);
  EXPECT_EQ(detect_path_format("t,ox,oy,oz,dx,dy,dz\n", "f"), PathFormat::vr);
  EXPECT_EQ(detect_path_format("0 0 1.2 0 0 -1 1\n", "f"), PathFormat::vr);
  EXPECT_EQ(error_of(" \n"), "input is empty (test)");
  EXPECT_EQ(error_of("{\"format\": \"stylevr-motion\", \"version\": 1}"),
            "input is a motion stream, not a drawn path (CSV, JSON, SVG or VR controller log) (test)");
  EXPECT_EQ(path_format_from_name("svg"), PathFormat::svg);
  EXPECT_EQ(path_format_from_name("xml"), std::nullopt);
}

// ---- CSV points ---------------------------------------------------------------------------

TEST(PathInput, CsvPointsWithAndWithoutHeaderAndTimes) {
  const FloorPoints expected = {{0, 0}, {1, 2}, {3, 4}};
  for (const char* text : {"x,z\n0,0\n1,2\n3,4\n", "0,0\n1,2\n3,4", "# drawn\n\n0 0\n1\t2\n  3   4  \n",
                           "z, x\r\n0, 0\r\n2, 1\r\n4, 3\r\n", "X,Z\n0,0\n1,2\n3,4\n"}) {
    const DrawnStroke stroke = read(text);
    EXPECT_EQ(stroke.format, PathFormat::csv);
    expect_points(stroke.points, expected);
    EXPECT_TRUE(stroke.times.empty());
  }
  for (const char* text : {"t,x,z\n0,0,0\n0.5,1,2\n1,3,4\n", "0 0 0\n0.5 1 2\n1 3 4\n", "x,t,z\n0,0,0\n1,0.5,2\n3,1,4\n"}) {
    const DrawnStroke stroke = read(text);
    expect_points(stroke.points, expected);
    EXPECT_EQ(stroke.times, (std::vector<double>{0, 0.5, 1}));
  }
  // --scale: centimetres.
  expect_points(read("0,0\n100,200\n", scaled(0.01)).points, {{0, 0}, {1, 2}});
}

TEST(PathInput, CsvErrorsNameTheLine) {
  EXPECT_EQ(error_of("x,z\n0,0\n1,abc\n", {}, "walk.csv"), "value 'abc' is not a number (walk.csv:3)");
  EXPECT_EQ(error_of("0,0\nnan,1\n", {}, "walk.csv"),
            "value 'nan' is NaN or Inf (expected a finite number) (walk.csv:2)");
  EXPECT_EQ(error_of("0,0\n1,1e999\n", {}, "walk.csv"),
            "value '1e999' is NaN or Inf (expected a finite number) (walk.csv:2)");
  EXPECT_EQ(error_of("0,0\n1,1,1\n", {}, "walk.csv"), "line has 3 values, expected 2 (walk.csv:2)");
  EXPECT_EQ(error_of("0,0\n1,\n", {}, "walk.csv"), "value 2 is empty (walk.csv:2)");
  EXPECT_EQ(error_of("1 2 3 4\n5 6 7 8\n", {}, "walk.csv"),
            "line has 4 values, expected 2 (x,z) or 3 (t,x,z) (walk.csv:1)");
  EXPECT_EQ(error_of("x,y\n0,0\n1,1\n", {}, "walk.csv"),
            "unknown column 'y' in the header; the columns are x, z and optionally t (walk.csv:1)");
  EXPECT_EQ(error_of("t,x\n0,0\n1,1\n", {}, "walk.csv"),
            "the header has no column 'z'; the columns are x, z and optionally t (walk.csv:1)");
  EXPECT_EQ(error_of("t,x,z\n1,0,0\n0.5,1,1\n", {}, "walk.csv"),
            "time goes back: 0.5 s after 1 s (times must not decrease) (walk.csv:3)");
  EXPECT_EQ(error_of("x,z\n", {}, "walk.csv"), "no points: the input holds no point (walk.csv)");
  EXPECT_EQ(error_of("1,2\n", {}, "walk.csv"), "one point only: a path needs two or more (walk.csv)");
}

// ---- JSON points --------------------------------------------------------------------------

TEST(PathInput, JsonPointsAsArraysOrObjects) {
  const FloorPoints expected = {{0, 0}, {1, 2}};
  expect_points(read("[[0, 0], [1, 2]]").points, expected);
  expect_points(read("[{\"x\": 0, \"z\": 0}, {\"z\": 2, \"x\": 1}]").points, expected);
  DrawnStroke timed = read("[[0, 0, 0], [0.5, 1, 2]]");
  expect_points(timed.points, expected);
  EXPECT_EQ(timed.times, (std::vector<double>{0, 0.5}));
  timed = read("[{\"x\": 0, \"z\": 0, \"t\": 1}, {\"x\": 1, \"z\": 2, \"t\": 1.5}]");
  EXPECT_EQ(timed.format, PathFormat::json);
  EXPECT_EQ(timed.times, (std::vector<double>{1, 1.5}));
  expect_points(read("[[0, 0], [100, 200]]", scaled(0.01)).points, expected);
}

TEST(PathInput, JsonErrorsNameThePointAndLine) {
  EXPECT_EQ(error_of("[[0, 0],\n [1, \"a\"]]", {}, "p.json"),
            "point 2 is '[1,\"a\"]'; a point is [x, z], [t, x, z] or {\"x\": X, \"z\": Z, \"t\": T} (p.json:2)");
  EXPECT_EQ(error_of("[[0, 0],\n\n {\"x\": 1, \"y\": 2}]", {}, "p.json"),
            "point 2 has the unknown key 'y'; a point is [x, z], [t, x, z] or {\"x\": X, \"z\": Z, \"t\": T} "
            "(p.json:3)");
  EXPECT_EQ(error_of("[[0, 0],\n {\"x\": 1, \"z\": 2, \"t\": 0}]", {}, "p.json"),
            "point 2 has a time but point 1 has none; give times on every point or on none (p.json:2)");
  EXPECT_EQ(error_of("[{\"x\": 0, \"z\": \"1\"}, [1, 1]]", {}, "p.json"),
            "point 1: \"z\" is '\"1\"', not a number (p.json:1)");
  EXPECT_EQ(error_of("[[1, 0, 0], [0, 1, 1]]", {}, "p.json"),
            "time goes back: 0 s after 1 s (times must not decrease) (p.json:1)");
  const std::string malformed = error_of("[[0, 0],\n [1, 2", {}, "p.json");
  EXPECT_EQ(malformed.rfind("malformed JSON: ", 0), 0u) << malformed;
  EXPECT_TRUE(malformed.ends_with(" (p.json:2)")) << malformed;
  EXPECT_EQ(error_of("{}", forced(PathFormat::json), "p.json"), "JSON points must be an array of points (p.json)");
  EXPECT_EQ(error_of("[]", {}, "p.json"), "no points: the input holds no point (p.json)");
}

// ---- SVG: path commands -------------------------------------------------------------------

TEST(PathInputSvg, LinesAbsoluteAndRelative) {
  const FloorPoints expected = {page(10, 20), page(30, 40), page(50, 40), page(50, 60), page(10, 20)};
  expect_points(svg_points("M 10 20 L 30 40 H 50 V 60 Z"), expected);
  expect_points(svg_points("m 10 20 l 20 20 h 20 v 20 z"), expected);
  expect_points(svg_points("M10,20L30,40H50V60Z"), expected);
  // Repeated arguments repeat the command; those after a move are lines.
  expect_points(svg_points("M 10 20 30 40"), {page(10, 20), page(30, 40)});
  expect_points(svg_points("m 10 20 20 20 h 5 5"), {page(10, 20), page(30, 40), page(35, 40), page(40, 40)});
  // Numbers without separators, exponents.
  expect_points(svg_points("M0,0L10-5.5.5 1"), {page(0, 0), page(10, -5.5), page(0.5, 1)});
  expect_points(svg_points("M1e1 0 L 2E+1,0 3e-1-1"), {page(10, 0), page(20, 0), page(0.3, -1)});
  // After Z the current point is the subpath's start; a new subpath is joined by a line.
  expect_points(svg_points("M 0 0 L 10 0 Z l 0 10"), {page(0, 0), page(10, 0), page(0, 0), page(0, 10)});
  const DrawnStroke two = read(svg_path("M 0 0 L 10 0 M 20 0 L 30 0"), kUnitScale);
  EXPECT_EQ(two.pieces, 2);
  expect_points(two.points, {page(0, 0), page(10, 0), page(20, 0), page(30, 0)});
}

TEST(PathInputSvg, CubicCurvesAndTheirSmoothForms) {
  const FloorPoints cubic = svg_points("M 0 0 C 0 100 100 100 100 0");
  EXPECT_LT((cubic.back() - page(100, 0)).norm(), 1e-12);
  EXPECT_LT(distance_to(cubic, page(50, 75)), 1e-9);  // B(1/2) = (P0 + 3 P1 + 3 P2 + P3) / 8
  const double expected = reference_length([](double t) {
    const double u = 1 - t;
    return Vector2d(3 * u * t * t * 100 + t * t * t * 100, 3 * u * u * t * 100 + 3 * u * t * t * 100);
  });
  EXPECT_NEAR(path_length(cubic), expected, 1e-4 * expected);
  // S reflects the previous control point; s is relative; after a non-curve S's first
  // control point is the current point.
  const FloorPoints full = svg_points("M 0 0 C 0 100 100 100 100 0 C 100 -100 200 -100 200 0");
  expect_points(svg_points("M 0 0 C 0 100 100 100 100 0 S 200 -100 200 0"), full, 1e-9);
  expect_points(svg_points("m 0 0 c 0 100 100 100 100 0 s 100 -100 100 0"), full, 1e-9);
  expect_points(svg_points("M 0 0 C 0 100 100 100 100 0 100 -100 200 -100 200 0"), full, 1e-9);
  expect_points(svg_points("M 0 0 S 50 100 100 0"), svg_points("M 0 0 C 0 0 50 100 100 0"), 1e-9);
  expect_points(svg_points("M 0 0 L 10 0 S 50 100 100 0"), svg_points("M 0 0 L 10 0 C 10 0 50 100 100 0"), 1e-9);
}

TEST(PathInputSvg, QuadraticCurvesAndTheirSmoothForms) {
  const FloorPoints quadratic = svg_points("M 0 0 Q 50 100 100 0");
  EXPECT_LT(distance_to(quadratic, page(50, 50)), 1e-9);  // B(1/2) = (P0 + 2 P1 + P2) / 4
  const double expected = reference_length([](double t) { return Vector2d(100 * t, 200 * t * (1 - t)); });
  EXPECT_NEAR(path_length(quadratic), expected, 1e-4 * expected);
  const FloorPoints full = svg_points("M 0 0 Q 50 100 100 0 Q 150 -100 200 0");
  expect_points(svg_points("M 0 0 Q 50 100 100 0 T 200 0"), full, 1e-9);
  expect_points(svg_points("m 0 0 q 50 100 100 0 t 100 0"), full, 1e-9);
  // Without a previous Q or T the control point is the current point: a straight line.
  const FloorPoints line = svg_points("M 0 0 T 100 0");
  for (const Vector2d& p : line) EXPECT_NEAR(p.y(), 0.0, 1e-12);
  EXPECT_LT((line.back() - page(100, 0)).norm(), 1e-12);
}

TEST(PathInputSvg, ArcsMatchTheirCircles) {
  // Two half circles of radius 100: a full circle, 2 pi r within 0.5% (in fact far better).
  for (const char* d : {"M 100 0 A 100 100 0 0 1 -100 0 A 100 100 0 0 1 100 0 Z",
                        "m 100 0 a 100 100 0 0 1 -200 0 a 100 100 0 0 1 200 0 z",
                        "M 100 0 A 100 100 0 1 0 -100 0 A 100 100 0 1 0 100 0"}) {
    const FloorPoints circle = svg_points(d);
    EXPECT_NEAR(path_length(circle), 2 * kPi * 100, 0.005 * 2 * kPi * 100) << d;
    EXPECT_NEAR(path_length(circle), 2 * kPi * 100, 2e-5 * 2 * kPi * 100) << d;
    for (const Vector2d& p : circle) EXPECT_NEAR(p.norm(), 100, 1e-3) << d;
  }
  // The sweep flag: 1 runs the positive-angle way (on the page, y down: through +y).
  EXPECT_LT(distance_to(svg_points("M 100 0 A 100 100 0 0 1 -100 0"), page(0, 100)), 1e-3);
  EXPECT_LT(distance_to(svg_points("M 100 0 A 100 100 0 0 0 -100 0"), page(0, -100)), 1e-3);
  // The large-arc flag: a quarter or three quarters of the circle of radius 50.
  EXPECT_NEAR(path_length(svg_points("M 0 0 A 50 50 0 0 1 50 50")), kPi / 2 * 50, 1e-3);
  EXPECT_NEAR(path_length(svg_points("M 0 0 A 50 50 0 1 1 50 50")), 3 * kPi / 2 * 50, 1e-3);
  // Flags written without separators.
  expect_points(svg_points("M0 0a50 50 0 1110 0"), svg_points("M 0 0 a 50 50 0 1 1 10 0"));
  // Radii too small are scaled up: a half circle of radius 50.
  EXPECT_NEAR(path_length(svg_points("M 0 0 A 1 1 0 0 1 100 0")), kPi * 50, 1e-3);
  // A zero radius is a line; an arc to the current point draws nothing.
  expect_points(svg_points("M 0 0 A 0 10 0 0 1 100 0"), {page(0, 0), page(100, 0)});
  expect_points(svg_points("M 0 0 A 10 10 0 0 1 0 0 L 5 0"), {page(0, 0), page(5, 0)});
}

TEST(PathInputSvg, RotatedEllipticalArc) {
  // An ellipse of radii 100 and 50 turned by 90 degrees: its long axis along page y, from
  // (0, 0) to (0, 200): half the ellipse.
  const FloorPoints arc = svg_points("M 0 0 A 100 50 90 0 1 0 200");
  for (const Vector2d& p : arc) {
    const Vector2d q(-p.x(), -p.y());  // back on the page
    EXPECT_NEAR(std::pow((q.y() - 100) / 100, 2) + std::pow(q.x() / 50, 2), 1.0, 1e-4);
  }
  // Sweep 1: the ellipse's angle grows, from pi at (0, 0) to 2 pi; turned by 90 degrees
  // that runs through +x on the page.
  EXPECT_LT(distance_to(arc, page(50, 100)), 1e-3);
  const double half = reference_length([](double t) { return Vector2d(50 * std::sin(kPi * t), 100 * std::cos(kPi * t)); });
  EXPECT_NEAR(path_length(arc), half, 1e-3);
}

// ---- SVG: transforms, elements, the page-to-floor mapping ---------------------------------

TEST(PathInputSvg, TransformsOfTheElementAndItsAncestors) {
  auto points_of = [](const std::string& body) { return read(svg(body), kUnitScale).points; };
  expect_points(points_of("<g transform=\"translate(10,20)\"><path transform=\"scale(2)\" d=\"M 0 0 L 10 0\"/></g>"),
                {page(10, 20), page(30, 20)});
  expect_points(points_of("<path transform=\"rotate(90)\" d=\"M 10 0 L 0 10\"/>"), {page(0, 10), page(-10, 0)}, 1e-12);
  expect_points(points_of("<path transform=\"rotate(90 10 10)\" d=\"M 20 10\"/><path d=\"M 0 0\"/>"),
                {page(10, 20), page(0, 0)}, 1e-12);
  expect_points(points_of("<path transform=\"matrix(1 2 3 4 5 6)\" d=\"M 1 1 L 0 0\"/>"), {page(9, 12), page(5, 6)});
  expect_points(points_of("<path transform=\"skewX(45)\" d=\"M 0 10 L 10 0\"/>"), {page(10, 10), page(10, 0)}, 1e-12);
  expect_points(points_of("<path transform=\"skewY(45)\" d=\"M 10 0 L 0 10\"/>"), {page(10, 10), page(0, 10)}, 1e-12);
  // A list applies right to left to the points: scale first, then translate.
  expect_points(points_of("<path transform=\"translate(10) scale(2)\" d=\"M 1 1 L 0 0\"/>"), {page(12, 2), page(10, 0)});
  expect_points(points_of("<path transform=\"translate(10,0),scale(2,3)\" d=\"M 1 1 L 0 0\"/>"), {page(12, 3), page(10, 0)});
  // Nested groups compose; a sibling does not inherit.
  expect_points(points_of("<g transform=\"translate(100 0)\"><g transform=\"scale(10)\"><path d=\"M 1 1\"/></g>"
                          "<path d=\"M 1 1\"/></g><path d=\"M 1 1\"/>"),
                {page(110, 10), page(101, 1), page(1, 1)});
  // A transformed curve: an arc under a non-uniform scale is an ellipse, flattened as well.
  const FloorPoints ellipse =
      points_of("<path transform=\"scale(2 1)\" d=\"M 50 0 A 50 50 0 0 1 -50 0 A 50 50 0 0 1 50 0\"/>");
  for (const Vector2d& p : ellipse) EXPECT_NEAR(std::pow(p.x() / 100, 2) + std::pow(p.y() / 50, 2), 1.0, 1e-5);
}

TEST(PathInputSvg, PageMapsToTheFloorSeenFromAbove) {
  // Default scale 0.01 m per user unit; floor (x, z) = -0.01 (page x, page y).
  const DrawnStroke stroke = read(svg_path("M 0 0 L 100 0 L 100 200"));
  EXPECT_EQ(stroke.scale, kSvgMetresPerUnit);
  expect_points(stroke.points, {{0, 0}, {-1, 0}, {-1, -2}});
  // An L drawn down the page, then to the page's right, is a left turn there (a walker
  // going down the page has the page's right on their left): on the floor the yaw grows
  // by pi/2, counter-clockwise seen from above, a left turn (core/conventions.h).
  const CleanedPath path =
      clean_path(read(svg_path("M 0 0 V 100 H 100")).points, {.smooth_sigma = 0, .spacing = 0.1});
  EXPECT_NEAR(wrap_angle(path.yaw.back() - path.yaw.front()), kPi / 2, 1e-9);
  EXPECT_NEAR(path.yaw.front(), kPi, 1e-9);  // down the page is -z: the page's top is +z
  // Up the page is heading 0 (+z), to the page's left is +x.
  const CleanedPath up = clean_path(read(svg_path("M 0 0 V -100 H -100")).points, {.smooth_sigma = 0, .spacing = 0.1});
  EXPECT_NEAR(up.yaw.front(), 0.0, 1e-9);
  EXPECT_NEAR(up.yaw.back(), kPi / 2, 1e-9);
  EXPECT_GT(up.points.back().x(), 0.0);
}

TEST(PathInputSvg, BasicShapesAndSkippedContainers) {
  auto points_of = [](const std::string& body) { return read(svg(body), kUnitScale).points; };
  expect_points(points_of("<polyline points=\"0,0 10,0 10,10\"/>"), {page(0, 0), page(10, 0), page(10, 10)});
  expect_points(points_of("<polygon points=\"0 0, 10 0, 10 10\"/>"),
                {page(0, 0), page(10, 0), page(10, 10), page(0, 0)});
  expect_points(points_of("<line x1=\"1\" y1=\"2\" x2=\"3px\" y2=\"4\"/>"), {page(1, 2), page(3, 4)});
  expect_points(points_of("<rect x=\"1\" y=\"2\" width=\"10\" height=\"20\"/>"),
                {page(1, 2), page(11, 2), page(11, 22), page(1, 22), page(1, 2)});
  EXPECT_NEAR(path_length(points_of("<rect width=\"100\" height=\"50\" rx=\"10\"/>")), 2 * 150 - 80 + 2 * kPi * 10, 1e-3);
  EXPECT_NEAR(path_length(points_of("<circle cx=\"5\" cy=\"5\" r=\"30\"/>")), 2 * kPi * 30, 1e-3);
  const double ellipse =
      reference_length([](double t) { return Vector2d(40 * std::cos(2 * kPi * t), 20 * std::sin(2 * kPi * t)); });
  EXPECT_NEAR(path_length(points_of("<ellipse rx=\"40\" ry=\"20\"/>")), ellipse, 1e-3);
  // Shapes in <defs>, <symbol>, <clipPath>, ... are not drawn.
  expect_points(points_of("<defs><path d=\"M 0 0 L 1000 0\"/></defs><clipPath><rect width=\"5\" height=\"5\"/>"
                          "</clipPath><path d=\"M 0 0 L 1 0\"/>"),
                {page(0, 0), page(1, 0)});
}

TEST(PathInputSvg, XmlAsEditorsWriteIt) {
  const std::string text =
      "\xEF\xBB\xBF<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<!DOCTYPE svg PUBLIC \"-//W3C//DTD SVG 1.1//EN\" \"http://www.w3.org/Graphics/SVG/1.1/DTD/svg11.dtd\" [\n"
      "  <!ENTITY ns \"http://example.com\">\n]>\n"
      "<!-- drawn <path d=\"M 9 9\"/> -->\n"
      "<svg:svg xmlns:svg=\"http://www.w3.org/2000/svg\"><svg:title>a &amp; b</svg:title>\n"
      "<style><![CDATA[ path { stroke: black } ]]></style>\n"
      "<svg:path d='M 0 0 L 1&#32;0' id=\"a&amp;b\"/>\n"
      "</svg:svg>\n";
  expect_points(read(text, kUnitScale).points, {page(0, 0), page(1, 0)});
}

TEST(PathInputSvg, ErrorsNameTheLine) {
  EXPECT_EQ(error_of(svg("<text>a path</text><use href=\"#p\"/>"), {}, "a.svg"),
            "the SVG has no path: no <path>, <polyline>, <polygon>, <line>, <rect>, <circle> or <ellipse> outside "
            "<defs> (a.svg)");
  EXPECT_EQ(error_of("<svg>\n<path\n  d=\"M 0 0 L 1 1 B 2 2\"/>\n</svg>", {}, "a.svg"),
            "unsupported path command 'B' (SVG path data has M L H V C S Q T A Z, in upper or lower case) (a.svg:3)");
  EXPECT_EQ(error_of("<svg><path d=\"M 0 0\n  L 1 1\n  R 2 2\"/></svg>", {}, "a.svg"),
            "unsupported path command 'R' (SVG path data has M L H V C S Q T A Z, in upper or lower case) (a.svg:3)");
  EXPECT_EQ(error_of(svg_path("L 1 1"), {}, "a.svg"), "path data must start with a move, M or m, not 'L' (a.svg:1)");
  EXPECT_EQ(error_of(svg_path("M 0 0 C 1 1 2"), {}, "a.svg"), "path command 'C': the value ends too early (a.svg:1)");
  EXPECT_EQ(error_of(svg_path("M 0 0 L 1 #"), {}, "a.svg"), "path command 'L': expected a number, found '#' (a.svg:1)");
  EXPECT_EQ(error_of(svg_path("M 0 0 Z 5 5"), {}, "a.svg"), "expected a path command, found '5' (a.svg:1)");
  EXPECT_EQ(error_of(svg_path("M 0 0 A 1 1 0 2 0 5 5"), {}, "a.svg"),
            "path command 'A': expected a flag, 0 or 1, found '2' (a.svg:1)");
  EXPECT_EQ(error_of(svg_path("M 0 0 L 1e999 0"), {}, "a.svg"),
            "path command 'L': value '1e999' is not a finite number (a.svg:1)");
  EXPECT_EQ(error_of(svg("<path transform=\"rotate(1 2)\" d=\"M 0 0 L 1 1\"/>"), {}, "a.svg"),
            "bad transform: rotate takes 1 or 3 numbers, not 2 (a.svg:1)");
  EXPECT_EQ(error_of(svg("<path transform=\"spin(3)\" d=\"M 0 0 L 1 1\"/>"), {}, "a.svg"),
            "unsupported transform 'spin' (SVG has matrix, translate, scale, rotate, skewX, skewY) (a.svg:1)");
  EXPECT_EQ(error_of(svg("<polyline points=\"0 0 1\"/>"), {}, "a.svg"),
            "points of <polyline> has an odd count of numbers; it takes x,y pairs (a.svg:1)");
  EXPECT_EQ(error_of(svg("<circle r=\"5mm\"/>"), {}, "a.svg"),
            "r=\"5mm\" of <circle> is not a length in user units (a plain number) (a.svg:1)");
  EXPECT_EQ(error_of("<html><path d=\"M 0 0 L 1 1\"/></html>", {}, "a.svg"),
            "not an SVG document: the root element is <html>, not <svg> (a.svg:1)");
  EXPECT_EQ(error_of("<svg>\n<g><path d=\"M 0 0 L 1 1\"/>\n</svg>", {}, "a.svg"),
            "malformed XML: end tag </svg> does not match <g> of line 2 (a.svg:3)");
  EXPECT_EQ(error_of("<svg><g>\n<path d=\"M 0 0 L 1 1\"/>", {}, "a.svg"), "malformed XML: <g> is never closed (a.svg:1)");
  EXPECT_EQ(error_of(svg_path(""), {}, "a.svg"), "no points: the input holds no point (a.svg)");
  EXPECT_EQ(error_of(svg_path("M 5 5"), {}, "a.svg"), "one point only: a path needs two or more (a.svg)");
  EXPECT_EQ(error_of("<!-- never closed <svg>", {}, "a.svg"), "unterminated XML comment (a.svg:1)");
}

// ---- VR controller logs -------------------------------------------------------------------

TEST(PathInputVr, RaysMeetTheFloor) {
  const std::string log =
      "{\"t\": 0, \"origin\": [0, 1, 0], \"direction\": [0, -1, 1]}\n"
      "{\"t\": 0.0167, \"origin\": [0, 2, 0], \"direction\": [2, -2, 0]}\n"
      "{\"t\": 0.0333, \"origin\": [0, 1, 0], \"direction\": [0, 0.5, 1]}\n"      // up
      "{\"t\": 0.05, \"origin\": [0, 1, 0], \"direction\": [0, 0, 1]}\n"          // parallel
      "{\"t\": 0.0667, \"origin\": [0, 1, 0], \"direction\": [0, -0.01, 1]}\n"   // 100 m away
      "\n{\"t\": 0.0833, \"origin\": [1, 1.5, 1], \"direction\": [0, -1, 0]}\n";
  const DrawnStroke stroke = read(log);
  EXPECT_EQ(stroke.format, PathFormat::vr);
  expect_points(stroke.points, {{0, 1}, {2, 0}, {1, 1}});
  EXPECT_EQ(stroke.times, (std::vector<double>{0, 0.0167, 0.0833}));
  EXPECT_EQ(stroke.samples, 6);
  EXPECT_EQ(stroke.rays_missing_floor, 2);
  EXPECT_EQ(stroke.rays_beyond_reach, 1);
  EXPECT_EQ(stroke.skipped_rays(), 3);
  PathInputOptions far;
  far.max_reach = 200;
  EXPECT_EQ(read(log, far).rays_beyond_reach, 0);
  // In centimetres.
  expect_points(read("{\"t\": 0, \"origin\": [0, 100, 0], \"direction\": [0, -1, 1]}\n"
                     "{\"t\": 1, \"origin\": [0, 100, 0], \"direction\": [1, -1, 0]}\n",
                     scaled(0.01))
                    .points,
                {{0, 1}, {1, 0}});
}

TEST(PathInputVr, CsvLogs) {
  const FloorPoints expected = {{0, 1}, {2, 0}};
  for (const char* text : {"t,ox,oy,oz,dx,dy,dz\n0,0,1,0,0,-1,1\n0.1,0,2,0,1,-1,0\n",
                           "0 0 1 0 0 -1 1\n0.1 0 2 0 1 -1 0\n",
                           "oy,ox,oz,t,dx,dy,dz\n1,0,0,0,0,-1,1\n2,0,0,0.1,1,-1,0\n"}) {
    const DrawnStroke stroke = read(text);
    EXPECT_EQ(stroke.format, PathFormat::vr) << text;
    expect_points(stroke.points, expected);
    EXPECT_EQ(stroke.times, (std::vector<double>{0, 0.1}));
  }
  EXPECT_EQ(error_of("t,ox,oy,oz,dx,dy\n0,0,1,0,0,-1\n", forced(PathFormat::vr), "c.csv"),
            "the header has no column 'dz'; the columns are t, ox, oy, oz, dx, dy, dz (c.csv:1)");
}

TEST(PathInputVr, ErrorsNameTheLine) {
  const std::string good = "{\"t\": 0, \"origin\": [0, 1, 0], \"direction\": [0, -1, 1]}\n";
  EXPECT_EQ(error_of(good + "{\"t\": 1, \"origin\": [0, -0.5, 0], \"direction\": [0, -1, 1]}\n", {}, "c.vrlog"),
            "the controller is below the floor (origin y = -0.5); the log must be y up, the floor at y = 0 (c.vrlog:2)");
  EXPECT_EQ(error_of(good + "{\"t\": 1, \"origin\": [0, 1, 0], \"direction\": [0, 0, 0]}\n", {}, "c.vrlog"),
            "the ray direction is [0, 0, 0] (c.vrlog:2)");
  EXPECT_EQ(error_of(good + "{\"t\": 1, \"origin\": [0, 1, 0], \"direction\": [0, -1]}\n", {}, "c.vrlog"),
            "\"direction\" must be [x, y, z], three numbers, not '[0,-1]' (c.vrlog:2)");
  EXPECT_EQ(error_of(good + "{\"t\": 1, \"origin\": [0, 1, 0]}\n", {}, "c.vrlog"),
            "\"direction\" must be [x, y, z], three numbers, not 'nothing' (c.vrlog:2)");
  EXPECT_EQ(error_of(good + "{\"t\": 1, \"origin\": [0, 1, 0], \"direction\": [0, -1, 1], \"trigger\": 1}\n", {},
                     "c.vrlog"),
            "unknown key 'trigger' in a VR log sample; a sample is {\"t\": T, \"origin\": [x, y, z], \"direction\": "
            "[x, y, z]} (c.vrlog:2)");
  EXPECT_EQ(error_of(good + "{\"t\": -1, \"origin\": [0, 1, 0], \"direction\": [0, -1, 1]}\n", {}, "c.vrlog"),
            "time goes back: -1 s after 0 s (times must not decrease) (c.vrlog:2)");
  // Also past a skipped sample.
  EXPECT_EQ(error_of(good + "{\"t\": 1, \"origin\": [0, 1, 0], \"direction\": [0, 1, 1]}\n" +
                         "{\"t\": 0.5, \"origin\": [0, 1, 0], \"direction\": [0, -1, 1]}\n",
                     {}, "c.vrlog"),
            "time goes back: 0.5 s after 1 s (times must not decrease) (c.vrlog:3)");
  const std::string malformed = error_of(good + "{\"t\": 1, \"origin\": [0, 1, 0\n", {}, "c.vrlog");
  EXPECT_EQ(malformed.rfind("malformed JSON: ", 0), 0u) << malformed;
  EXPECT_TRUE(malformed.ends_with(" (c.vrlog:2)")) << malformed;
  EXPECT_EQ(error_of("{\"t\": 0, \"origin\": [0, 1, 0], \"direction\": [0, 1, 1]}\n"
                     "{\"t\": 1, \"origin\": [0, 1, 0], \"direction\": [0, -1, 1]}\n",
                     {}, "c.vrlog"),
            "1 of the 2 rays meet the floor (1 point up or along it, 0 meet it beyond the reach of 20 m); a path "
            "needs two or more (c.vrlog)");
  EXPECT_EQ(error_of("0,0,1,0,0,-1,1\n1,0,1,0,0,-1,x\n", {}, "c.csv"), "value 'x' is not a number (c.csv:2)");
}

// ---- the path stream ----------------------------------------------------------------------

TEST(PathInput, PathStreamHoldsRootRowsOnly) {
  const CleanedPath path = clean_path({{0, 0}, {0, 1}, {1, 1}}, {.smooth_sigma = 0, .spacing = 0.5});
  const Motion motion = to_path_stream(path);
  EXPECT_EQ(motion.fps, 0.0);
  ASSERT_EQ(motion.root.rows(), 5);
  EXPECT_EQ(motion.positions.rows(), 0);
  EXPECT_EQ(motion.displacements.rows(), 0);
  EXPECT_FLOAT_EQ(motion.root(2, 0), 0.0f);
  EXPECT_FLOAT_EQ(motion.root(2, 1), 1.0f);
  EXPECT_FLOAT_EQ(motion.root(4, 0), 1.0f);
  EXPECT_FLOAT_EQ(motion.root(4, 2), static_cast<float>(kPi / 2));
  motion.validate();
}

}  // namespace
}  // namespace svr
