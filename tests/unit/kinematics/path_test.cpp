#include "kinematics/path.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "core/conventions.h"
#include "core/error.h"

namespace svr {
namespace {

using Eigen::Vector2d;

// Points of a circle of `radius` about the origin, counter-clockwise seen from above
// (from +z towards +x, the left), the first repeated at the end.
FloorPoints circle(double radius, int count) {
  FloorPoints points;
  for (int i = 0; i <= count; ++i) {
    const double angle = 2 * kPi * (i % count) / count;
    points.emplace_back(radius * std::sin(angle), radius * std::cos(angle));
  }
  return points;
}

// Arc-length distances between consecutive points.
std::vector<double> steps(const FloorPoints& points) {
  std::vector<double> out;
  for (size_t i = 1; i < points.size(); ++i) out.push_back((points[i] - points[i - 1]).norm());
  return out;
}

TEST(Path, LengthOfAPolyline) {
  EXPECT_DOUBLE_EQ(path_length({{0, 0}, {3, 4}, {3, 0}}), 9.0);
  EXPECT_DOUBLE_EQ(path_length({{1, 1}}), 0.0);
  EXPECT_DOUBLE_EQ(path_length({}), 0.0);
}

TEST(Path, RemovesCoincidentPointsOnly) {
  const FloorPoints cleaned = remove_coincident_points({{0, 0}, {0, 0}, {1, 0}, {1, 1e-9}, {1, 1}, {0, 0}});
  ASSERT_EQ(cleaned.size(), 4u);
  EXPECT_EQ(cleaned[1], Vector2d(1, 0));
  EXPECT_EQ(cleaned[3], Vector2d(0, 0));  // a return to an earlier point is a path, kept
}

TEST(Path, ThinningKeepsBothEnds) {
  const FloorPoints thinned = thin_points({{0, 0}, {0.01, 0}, {0.02, 0}, {0.5, 0}, {0.99, 0}, {1, 0}}, 0.1);
  ASSERT_EQ(thinned.size(), 3u);
  EXPECT_EQ(thinned[1], Vector2d(0.5, 0));
  EXPECT_EQ(thinned.back(), Vector2d(1, 0));
}

TEST(Path, ResamplesAtEqualArcLengthSteps) {
  // An L, 2 m: the spacing is rounded to a whole number of steps, 2 / round(2 / 0.3) = 2/7.
  const FloorPoints corner = {{0, 0}, {0, 1}, {1, 1}};
  double spacing = 0;
  const FloorPoints out = resample_by_arc_length(corner, 0.3, &spacing);
  ASSERT_EQ(out.size(), 8u);
  EXPECT_DOUBLE_EQ(spacing, 2.0 / 7.0);
  EXPECT_EQ(out.front(), corner.front());
  EXPECT_EQ(out.back(), corner.back());
  for (size_t i = 0; i < out.size(); ++i) {
    // On the path: arc length i * spacing.
    const double s = static_cast<double>(i) * spacing;
    const Vector2d expected = s <= 1 ? Vector2d(0, s) : Vector2d(s - 1, 1);
    EXPECT_NEAR((out[i] - expected).norm(), 0.0, 1e-12) << "point " << i;
  }
  // On a straight line the chords are the steps.
  for (double step : steps(resample_by_arc_length({{0, 0}, {0.2, 0}, {5, 0}}, 0.05))) EXPECT_NEAR(step, 0.05, 1e-12);
  // Shorter than half a step: one step, both ends.
  EXPECT_EQ(resample_by_arc_length({{0, 0}, {0.01, 0}}, 0.05).size(), 2u);
}

TEST(Path, HeadingsFollowTheYawConvention) {
  // yaw = atan2(dx, dz): heading 0 faces +z, pi/2 faces +x (the left), pi faces -z.
  auto heading = [](Vector2d direction) { return tangent_headings({{0, 0}, direction})[0]; };
  EXPECT_DOUBLE_EQ(heading({0, 1}), 0.0);
  EXPECT_DOUBLE_EQ(heading({1, 0}), kPi / 2);
  EXPECT_DOUBLE_EQ(heading({-1, 0}), -kPi / 2);
  EXPECT_DOUBLE_EQ(heading({0, -1}), kPi);  // (-pi, pi]: pi, not -pi
  EXPECT_DOUBLE_EQ(heading({1, 1}), kPi / 4);
  // Walking +z then turning to +x is a left turn: the yaw grows (counter-clockwise).
  const std::vector<double> yaw = tangent_headings({{0, 0}, {0, 1}, {1, 1}});
  EXPECT_DOUBLE_EQ(yaw.front(), 0.0);
  EXPECT_DOUBLE_EQ(yaw[1], kPi / 4);  // central difference at the corner
  EXPECT_DOUBLE_EQ(yaw.back(), kPi / 2);
}

TEST(Path, HeadingsOfALoopRunAcrossItsStart) {
  // A counter-clockwise circle starting at (0, r), heading +x there: yaw pi/2 at both ends.
  const FloorPoints loop = resample_by_arc_length(circle(1.0, 360), 0.05);
  ASSERT_TRUE(is_closed(loop));
  const std::vector<double> yaw = tangent_headings(loop);
  EXPECT_NEAR(yaw.front(), kPi / 2, 1e-3);
  EXPECT_NEAR(yaw.back(), kPi / 2, 1e-3);
  // Counter-clockwise seen from above: every step turns left, by 0.05 rad.
  for (size_t i = 1; i < yaw.size(); ++i) EXPECT_NEAR(wrap_angle(yaw[i] - yaw[i - 1]), 2 * kPi / (yaw.size() - 1), 1e-3);
}

TEST(Path, HeadingAtACuspTakesTheStepAhead) {
  const std::vector<double> yaw = tangent_headings({{0, 0}, {0, 1}, {0, 0}});
  EXPECT_DOUBLE_EQ(yaw[1], kPi);
}

TEST(Path, SmoothingReducesTremorOfANoisyLine) {
  // A 4 m line along +z, a point every 1 cm, with 1 cm of seeded noise across it.
  std::mt19937 random(7);
  std::normal_distribution<double> noise(0.0, 0.01);
  FloorPoints clean, noisy;
  for (int i = 0; i <= 400; ++i) {
    clean.emplace_back(0.0, 0.01 * i);
    noisy.emplace_back(i == 0 || i == 400 ? 0.0 : noise(random), 0.01 * i);
  }
  auto rms_across = [](const FloorPoints& points) {
    double sum = 0;
    for (const Vector2d& p : points) sum += p.x() * p.x();
    return std::sqrt(sum / static_cast<double>(points.size()));
  };
  const FloorPoints smoothed = smooth_along_arc_length(noisy, 0.05);
  EXPECT_LT(rms_across(smoothed), rms_across(noisy) / 4);
  EXPECT_EQ(smoothed.front(), noisy.front());
  EXPECT_EQ(smoothed.back(), noisy.back());
  // The path keeps its length within 1%; a straight line stays straight, its ends in place.
  EXPECT_NEAR(path_length(smoothed), 4.0, 0.04);
  const FloorPoints line = smooth_along_arc_length(clean, 0.05);
  for (const Vector2d& p : line) EXPECT_NEAR(p.x(), 0.0, 1e-12);
  EXPECT_NEAR(path_length(line), 4.0, 1e-9);
  // sigma 0 is off.
  EXPECT_EQ(smooth_along_arc_length(noisy, 0.0), noisy);
}

TEST(Path, SmoothingALoopWrapsAround) {
  const FloorPoints smoothed = smooth_along_arc_length(circle(1.0, 90), 0.1);
  ASSERT_TRUE(is_closed(smoothed));
  // A Gaussian of sigma s along a circle of radius r shrinks it by exp(-s^2 / 2r^2): 0.5%.
  for (const Vector2d& p : smoothed) EXPECT_NEAR(p.norm(), std::exp(-0.005), 1e-3);
}

TEST(Path, CleaningGivesEvenlySpacedPointsAndHeadings) {
  FloorPoints stroke = {{0, 0}, {0, 0}, {0, 2}, {0, 2}, {0, 5}};
  const CleanedPath path = clean_path(stroke, {.smooth_sigma = 0.05, .spacing = 0.1});
  EXPECT_EQ(path.distinct_points, 3);
  ASSERT_EQ(path.points.size(), 51u);
  EXPECT_NEAR(path.length, 5.0, 1e-9);
  EXPECT_NEAR(path.spacing, 0.1, 1e-12);
  for (double step : steps(path.points)) EXPECT_NEAR(step, 0.1, 1e-9);
  for (double yaw : path.yaw) EXPECT_NEAR(yaw, 0.0, 1e-9);
  EXPECT_FALSE(path.closed);
}

TEST(Path, CleaningAClosedSquare) {
  const CleanedPath path = clean_path({{0, 0}, {2, 0}, {2, 2}, {0, 2}, {0, 0}}, {.smooth_sigma = 0.05, .spacing = 0.05});
  EXPECT_TRUE(path.closed);
  EXPECT_EQ(path.points.front(), path.points.back());
  EXPECT_NEAR(wrap_angle(path.yaw.front() - path.yaw.back()), 0.0, 1e-9);
  // The corners are rounded over a few sigma: the path is a little shorter than 8 m.
  EXPECT_LT(path.length, 8.0);
  EXPECT_GT(path.length, 7.8);
}

TEST(Path, CleaningRefusesDegenerateStrokes) {
  auto message = [](const FloorPoints& stroke, PathCleaning options = {}) -> std::string {
    try {
      clean_path(stroke, options);
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_EQ(message({}), "the path has no points");
  EXPECT_EQ(message({{1, 2}}), "the path has one point only; it needs two or more");
  EXPECT_EQ(message({{1, 2}, {1, 2}, {1, 2 + 1e-8}}), "the path has zero length: all 3 points are at (1, 2)");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(message({{0, 0}, {nan, 1}}), "point 2 of the path is (nan, 1), not finite");
  EXPECT_NE(message({{0, 0}, {1e6, 0}}).find("more than 1000000 points"), std::string::npos);
  EXPECT_NE(message({{0, 0}, {1, 0}}, {.smooth_sigma = 0.05, .spacing = 0}).find("spacing must be a positive"),
            std::string::npos);
  EXPECT_NE(message({{0, 0}, {1, 0}}, {.smooth_sigma = -1, .spacing = 0.05}).find("smoothing must be 0 or"),
            std::string::npos);
  // A self-intersecting path is fine.
  EXPECT_EQ(message({{0, 0}, {1, 1}, {1, 0}, {0, 1}}), "no error");
}

}  // namespace
}  // namespace svr
