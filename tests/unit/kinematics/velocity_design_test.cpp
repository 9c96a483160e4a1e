#include "kinematics/velocity_design.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "core/error.h"

namespace svr {
namespace {

constexpr double kFps = kModelFps;
constexpr double kNodeSpacing = 0.02;  // m, velocity_design.cpp's largest profile step

GaitStatistics entry(const std::string& style, const std::string& content, double speed, double acceleration) {
  GaitStatistics e;
  e.style = style;
  e.content = content;
  e.num_clips = 10;
  e.speed = speed;
  e.speed_spread = 0.1 * speed;
  e.speed_min = 0.7 * speed;
  e.speed_max = 1.3 * speed;
  e.acceleration = acceleration;
  e.lateral_acceleration = 1.5;
  e.turning_rate = 1.5;
  return e;
}

SpeedDictionary dictionary() {
  SpeedDictionary d;
  d.fps = kFps;
  d.entries = {entry("neutral", "run", 2.0, 1.0), entry("neutral", "walk", 1.0, 0.5),
               entry("old", "walk", 0.8, 0.5),    entry("proud", "run", 2.2, 1.0),
               entry("proud", "walk", 1.2, 0.5)};
  return d;
}

// Points every `spacing` m along +z, heading 0 (+z).
Poses straight(double length, double spacing = 0.1) {
  const int n = static_cast<int>(std::round(length / spacing)) + 1;
  Poses path(n, 3);
  for (int i = 0; i < n; ++i) path.row(i) << 0.0, length * i / (n - 1), 0.0;
  return path;
}

// `first` m along +z, then a left turn of 90 degrees at one point, then `second` m along +x.
Poses corner(double first, double second, double spacing = 0.05) {
  const Poses a = straight(first, spacing), b = straight(second, spacing);
  Poses path(a.rows() + b.rows() - 1, 3);
  path.topRows(a.rows()) = a;
  for (Eigen::Index i = 1; i < b.rows(); ++i) path.row(a.rows() - 1 + i) << b(i, 1), first, kPi / 2;
  path(a.rows() - 1, 2) = kPi / 2;  // the corner point takes the outgoing tangent
  return path;
}

// A circle of radius r, counter-clockwise seen from above, `turns` times round.
Poses circle(double r, double turns, int points_per_turn = 400) {
  const int n = static_cast<int>(turns * points_per_turn) + 1;
  Poses path(n, 3);
  for (int i = 0; i < n; ++i) {
    const double a = 2 * kPi * i / points_per_turn;
    // Heading a: facing (sin a, cos a); the circle's centre is on the left (+x of the facing).
    path.row(i) << r - r * std::cos(a), r * std::sin(a), wrap_angle(a);
  }
  return path;
}

PlanSegment segment(Gait gait, PlanSegment::Extent extent = PlanSegment::Extent::rest, double amount = 0.0,
                    const std::string& style = {}) {
  return {gait, style, extent, amount};
}
constexpr auto kDistance = PlanSegment::Extent::distance;
constexpr auto kDuration = PlanSegment::Extent::duration;

double time_of(const VelocityDesign& d, int f) { return std::min(f / kFps, d.duration); }

// Speed over each frame step, m/s (the last step may be shorter than a frame).
std::vector<double> speeds(const VelocityDesign& d) {
  std::vector<double> v;
  for (int f = 1; f < d.num_frames(); ++f)
    v.push_back((d.distance[f] - d.distance[f - 1]) / (time_of(d, f) - time_of(d, f - 1)));
  return v;
}

const std::string& label_at(const LabelTrack& track, int f) { return track.names[size_t(track.index[size_t(f)])]; }
const std::string& content_at(const VelocityDesign& d, int f) { return label_at(d.content, f); }
const std::string& style_at(const VelocityDesign& d, int f) { return label_at(d.style, f); }

// Whatever the plan: the path is covered from rest to rest, the displacements integrate to
// the root, the speed never changes faster than the fastest acceleration allows.
void expect_well_formed(const VelocityDesign& d, double length, double highest_acceleration) {
  ASSERT_GE(d.num_frames(), 2);
  EXPECT_EQ(d.displacements.rows(), d.num_frames());
  EXPECT_EQ(d.style.index.size(), size_t(d.num_frames()));
  EXPECT_EQ(d.content.index.size(), size_t(d.num_frames()));
  EXPECT_DOUBLE_EQ(d.distance[0], 0.0);
  EXPECT_NEAR(d.distance[d.num_frames() - 1], length, 1e-9);
  EXPECT_NEAR(d.length, length, 1e-9);
  EXPECT_LE(d.duration, (d.num_frames() - 1) / kFps + 1e-12);
  EXPECT_GT(d.duration, (d.num_frames() - 2) / kFps);
  EXPECT_TRUE(d.displacements.row(0).isZero());
  const Poses integrated = root_from_displacements(d.displacements, d.root.row(0).transpose());
  EXPECT_LT((integrated.leftCols(2) - d.root.leftCols(2)).cwiseAbs().maxCoeff(), 1e-9);
  for (Eigen::Index t = 0; t < d.root.rows(); ++t) EXPECT_NEAR(wrap_angle(integrated(t, 2) - d.root(t, 2)), 0.0, 1e-9);
  const std::vector<double> v = speeds(d);
  EXPECT_LT(v.front(), highest_acceleration / kFps + 1e-9) << "does not start from rest";
  EXPECT_LT(v.back(), highest_acceleration / kFps + 1e-9) << "does not end at rest";
  for (size_t f = 1; f < v.size(); ++f)
    ASSERT_LE(std::abs(v[f] - v[f - 1]), highest_acceleration / kFps + 1e-9) << "speed jumps at frame " << f;
}

TEST(VelocityDesign, WholePathWalkAtTheTypicalSpeedFromRestToRest) {
  const VelocityPlan plan = {segment(Gait::walk)};
  const VelocityDesign d = design_velocity(straight(10.0), plan, dictionary());
  expect_well_formed(d, 10.0, 0.5);
  const std::vector<double> v = speeds(d);
  EXPECT_NEAR(*std::max_element(v.begin(), v.end()), 1.0, 1e-9);
  // Speeding up at 0.5 m/s^2 to 1 m/s and slowing down again: 10 m / 1 m/s + 1 m/s / 0.5 m/s^2.
  EXPECT_NEAR(d.duration, 12.0, 2 * kNodeSpacing / 1.0);
  EXPECT_EQ(d.style.names, std::vector<std::string>{"neutral"});
  EXPECT_EQ(d.content.names, std::vector<std::string>{"walk"});
  EXPECT_FALSE(d.extended);
  // Straight ahead: all displacement is forward.
  EXPECT_LT(d.displacements.col(0).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(d.displacements.col(2).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(d.displacements.col(1).sum(), 10.0, 1e-9);
}

TEST(VelocityDesign, DistancePlanSwitchesStatesAtItsDistances) {
  const VelocityPlan plan = {segment(Gait::walk, kDistance, 4.0), segment(Gait::run, kDistance, 4.0),
                             segment(Gait::walk)};
  const VelocityDesign d = design_velocity(straight(12.0), plan, dictionary());
  expect_well_formed(d, 12.0, 1.0);
  ASSERT_EQ(d.segments.size(), 3u);
  EXPECT_NEAR(d.segments[1].start, 4.0, 1e-12);
  EXPECT_NEAR(d.segments[1].end, 8.0, 1e-12);
  const std::vector<double> v = speeds(d);
  double fastest_run = 0.0;
  for (int f = 1; f < d.num_frames(); ++f) {
    const double s = d.distance[f];
    const std::string expected = s > 4.0 + 1e-9 && s < 8.0 - 1e-9 ? "run" : "walk";
    if (std::abs(s - 4.0) > 0.1 && std::abs(s - 8.0) > 0.1) {
      ASSERT_EQ(content_at(d, f), expected) << "at " << s << " m";
    }
    if (expected == "run") fastest_run = std::max(fastest_run, v[size_t(f - 1)]);
    // The walk is at walking speed where it meets the run: the run speeds up and slows down.
    const bool walking_step = s <= 4.0 || d.distance[f - 1] >= 8.0;
    if (walking_step) {
      ASSERT_LE(v[size_t(f - 1)], 1.0 + 1e-9) << "at " << s << " m";
    }
  }
  EXPECT_NEAR(fastest_run, 2.0, 1e-9);
}

TEST(VelocityDesign, DurationPlanLastsItsDuration) {
  const VelocityPlan plan = {segment(Gait::walk, kDuration, 3.0), segment(Gait::run)};
  const VelocityDesign d = design_velocity(straight(20.0), plan, dictionary());
  expect_well_formed(d, 20.0, 1.0);
  EXPECT_NEAR(d.segments[0].end_time - d.segments[0].start_time, 3.0, 1e-6);
  EXPECT_NEAR(d.segments[1].start_time, 3.0, 1e-6);
  EXPECT_EQ(content_at(d, 89), "walk");
  EXPECT_EQ(content_at(d, 91), "run");
  // 3 s of walking from rest at 0.5 m/s^2 up to 1 m/s: 2 s speeding up (1 m), then 1 m.
  EXPECT_NEAR(d.segments[0].end, 2.0, 2 * kNodeSpacing);
}

TEST(VelocityDesign, IdleStandsStillWithTheWalkLabel) {
  const VelocityPlan plan = {segment(Gait::idle, kDuration, 1.0), segment(Gait::walk, kDistance, 2.0),
                             segment(Gait::idle, kDuration, 2.0), segment(Gait::walk),
                             segment(Gait::idle, kDuration, 0.5)};
  const VelocityDesign d = design_velocity(straight(5.0), plan, dictionary());
  expect_well_formed(d, 5.0, 0.5);
  EXPECT_EQ(d.content.names, std::vector<std::string>{"walk"});
  auto idle = [&](double t) {
    return t <= 1.0 || (t >= d.segments[2].start_time && t <= d.segments[2].end_time) || t >= d.duration - 0.5;
  };
  int standing = 0;
  for (int f = 1; f < d.num_frames(); ++f) {
    if (idle(time_of(d, f)) && idle(time_of(d, f - 1))) {
      ASSERT_TRUE(d.displacements.row(f).isZero()) << "frame " << f;
      ++standing;
    }
  }
  EXPECT_GE(standing, static_cast<int>((1.0 + 2.0 + 0.5) * kFps) - 3);
  EXPECT_NEAR(d.segments[2].start, 2.0, 1e-12);
  EXPECT_NEAR(d.segments[2].end_time - d.segments[2].start_time, 2.0, 1e-12);
  EXPECT_NEAR(d.segments[4].end_time, d.duration, 1e-12);
}

TEST(VelocityDesign, LastMovingSegmentGoesOnToThePathsEnd) {
  const VelocityDesign d =
      design_velocity(straight(10.0), {segment(Gait::walk, kDistance, 2.0), segment(Gait::idle, kDuration, 1.0)},
                      dictionary());
  expect_well_formed(d, 10.0, 0.5);
  EXPECT_TRUE(d.extended);
  EXPECT_NEAR(d.segments[0].end, 10.0, 1e-12);
}

TEST(VelocityDesign, PlanLongerThanThePathIsAnErrorNamingTheLengths) {
  const VelocityPlan plan = {segment(Gait::walk, kDistance, 4.0), segment(Gait::run, kDistance, 6.0),
                             segment(Gait::walk, kDistance, 2.0)};
  try {
    design_velocity(straight(10.5), plan, dictionary());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "the plan covers 12.00 m (walk 4.00 m, run 6.00 m, walk 2.00 m) but the path is 10.50 m long");
  }
  // A long plan names its first six distances and counts the others.
  const VelocityPlan long_plan(100, segment(Gait::walk, kDistance, 1.0));
  try {
    design_velocity(straight(10.5), long_plan, dictionary());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "the plan covers 100.00 m (walk 1.00 m, walk 1.00 m, walk 1.00 m, walk 1.00 m, walk 1.00 m, walk "
                 "1.00 m and 94 more) but the path is 10.50 m long");
  }
  // Within the tolerance (1 cm) the last segment is shortened instead.
  EXPECT_NO_THROW(design_velocity(straight(11.995), plan, dictionary()));
  try {
    design_velocity(straight(10.0), {segment(Gait::run, kDuration, 60.0), segment(Gait::walk)}, dictionary());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("plan segment 1 (run for 60.00 s) does not fit the path"), std::string::npos)
        << e.what();
  }
  const VelocityPlan too_long = {segment(Gait::walk, kDistance, 3.0), segment(Gait::run, kDuration, 60.0)};
  EXPECT_THROW(design_velocity(straight(10.0), too_long, dictionary()), InputError);
}

TEST(VelocityDesign, SharpCornerSlowsDownAndTurnsNoFasterThanTheData) {
  const VelocityDesign d = design_velocity(corner(5.0, 5.0), {segment(Gait::walk)}, dictionary());
  expect_well_formed(d, 10.0, 0.5);
  const std::vector<double> v = speeds(d);
  double at_corner = 1e9, turning = 0.0;
  for (int f = 1; f < d.num_frames(); ++f) {
    if (std::abs(d.distance[f] - 5.0) < 0.05) at_corner = std::min(at_corner, v[size_t(f - 1)]);
    turning = std::max(turning, std::abs(d.displacements(f, 2)) * kFps);
  }
  // A turn of pi/2 within one 5 cm step: at most 1.5 rad/s means at most 1.5 / (pi/2 / 0.05) m/s.
  EXPECT_LE(at_corner, 1.5 / (kPi / 2 / 0.05) + 1e-9);
  EXPECT_LE(turning, 1.5 + 1e-9);
  EXPECT_NEAR(wrap_angle(d.root(d.num_frames() - 1, 2)), kPi / 2, 1e-9);
  // The straight parts are walked at the typical speed.
  EXPECT_NEAR(*std::max_element(v.begin(), v.end()), 1.0, 1e-9);
  // Going round takes at least the quarter turn at the highest turning rate.
  int turning_frames = 0;
  for (int f = 1; f < d.num_frames(); ++f) turning_frames += std::abs(d.displacements(f, 2)) > 1e-12;
  EXPECT_GE(turning_frames / kFps, kPi / 2 / 1.5 - 1 / kFps);
}

TEST(VelocityDesign, BendsLimitTheSpeedByTheLateralAcceleration) {
  // Radius 2 m: a run at 2 m/s would need 2 m/s^2 of lateral acceleration; the data allows 1.5.
  const VelocityDesign d = design_velocity(circle(2.0, 2.0), {segment(Gait::run)}, dictionary());
  expect_well_formed(d, 800 * 2 * 2.0 * std::sin(kPi / 400), 1.0);  // 800 chords
  const std::vector<double> v = speeds(d);
  EXPECT_NEAR(*std::max_element(v.begin(), v.end()), std::sqrt(1.5 * 2.0), 0.01);
  // The heading goes round twice, continuously through +-pi.
  double turned = 0.0;
  for (int f = 1; f < d.num_frames(); ++f) {
    ASSERT_LT(std::abs(d.displacements(f, 2)), 0.1);
    turned += d.displacements(f, 2);
  }
  EXPECT_NEAR(turned, 4 * kPi, 1e-6);
  // A walk at 1 m/s is under both bounds there: not slowed.
  const std::vector<double> walk = speeds(design_velocity(circle(2.0, 1.0), {segment(Gait::walk)}, dictionary()));
  EXPECT_NEAR(*std::max_element(walk.begin(), walk.end()), 1.0, 1e-9);
}

TEST(VelocityDesign, RunPaceShareCountsTheRunsFramesHalfwayFromItsWalkToItsRunOrFaster) {
  // The neutral walk goes at 1 m/s, the run at 2: a run's pace is 1.5 m/s. Along 30 m from
  // rest to rest at 1 m/s^2 the run takes 2 s to speed up, 13 s at 2 m/s and 2 s to stop,
  // 1.5 s of each end under its pace: 14 s of 17 at it. On a circle of 1 m radius never
  // (the lateral acceleration holds it at 1.22 m/s).
  const SpeedDictionary speeds = dictionary();
  const VelocityDesign straight_run = design_velocity(straight(30.0), {segment(Gait::run)}, speeds);
  EXPECT_NEAR(run_pace_share(straight_run, straight_run.segments[0], speeds), 14.0 / 17.0, 0.01);
  const VelocityDesign round = design_velocity(circle(1.0, 2.0), {segment(Gait::run)}, speeds);
  EXPECT_EQ(run_pace_share(round, round.segments[0], speeds), 0.0);
  const VelocityDesign walk = design_velocity(straight(10.0), {segment(Gait::walk)}, speeds);
  EXPECT_TRUE(std::isnan(run_pace_share(walk, walk.segments[0], speeds)));
}

TEST(VelocityDesign, StyleChangesAlongThePath) {
  const VelocityPlan plan = {segment(Gait::walk, kDistance, 5.0, "old"),
                             segment(Gait::walk, PlanSegment::Extent::rest, 0.0, "proud")};
  const VelocityDesign d = design_velocity(straight(12.0), plan, dictionary());
  expect_well_formed(d, 12.0, 0.5);
  EXPECT_EQ(d.style.names, (std::vector<std::string>{"old", "proud"}));
  const std::vector<double> v = speeds(d);
  double old_fastest = 0.0, proud_fastest = 0.0;
  for (int f = 1; f < d.num_frames(); ++f) {
    const bool old = d.distance[f] < 5.0 - 1e-9;
    if (std::abs(d.distance[f] - 5.0) > 0.05) {
      ASSERT_EQ(style_at(d, f), old ? "old" : "proud") << f;
    }
    (old ? old_fastest : proud_fastest) = std::max(old ? old_fastest : proud_fastest, v[size_t(f - 1)]);
  }
  EXPECT_NEAR(old_fastest, 0.8, 1e-9);
  EXPECT_NEAR(proud_fastest, 1.2, 1e-9);
  // --style names the style of the segments that name none.
  VelocityOptions options;
  options.style = "proud";
  const VelocityDesign p = design_velocity(straight(3.0), {segment(Gait::walk)}, dictionary(), options);
  EXPECT_EQ(p.style.names, std::vector<std::string>{"proud"});
}

TEST(VelocityDesign, SpeedScaleAndSeededVariation) {
  VelocityOptions options;
  options.speed_scale = 1.5;
  std::vector<double> v = speeds(design_velocity(straight(10.0), {segment(Gait::walk)}, dictionary(), options));
  EXPECT_NEAR(*std::max_element(v.begin(), v.end()), 1.5, 1e-9);
  options.speed_scale = 1.0;
  options.speed_variation = 1.0;
  const VelocityPlan plan = {segment(Gait::walk, kDistance, 10.0), segment(Gait::walk)};
  std::vector<double> drawn;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    options.seed = seed;
    const VelocityDesign d = design_velocity(straight(30.0), plan, dictionary(), options);
    for (const TimedSegment& s : d.segments) {
      EXPECT_GE(s.speed, 0.7 - 1e-12);
      EXPECT_LE(s.speed, 1.3 + 1e-12);
    }
    EXPECT_NE(d.segments[0].speed, d.segments[1].speed);
    EXPECT_EQ(design_velocity(straight(30.0), plan, dictionary(), options).segments[0].speed, d.segments[0].speed);
    drawn.push_back(d.segments[0].speed);
  }
  std::sort(drawn.begin(), drawn.end());
  EXPECT_LT(drawn.front(), 0.97);
  EXPECT_GT(drawn.back(), 1.03);
}

TEST(VelocityDesign, BadPathsAndNamesAreErrors) {
  auto message = [](const std::function<void()>& run) {
    try {
      run();
    } catch (const InputError& e) {
      return e.message();
    }
    return std::string("no error");
  };
  const VelocityPlan walk = {segment(Gait::walk)};
  EXPECT_EQ(message([&] { design_velocity(straight(1.0).topRows(1), walk, dictionary()); }),
            "the path has 1 point; it needs at least 2 (root)");
  Poses nan_path = straight(1.0);
  nan_path(3, 1) = std::nan("");
  EXPECT_EQ(message([&] { design_velocity(nan_path, walk, dictionary()); }), "path point 3 is not finite (root[3])");
  Poses still = Poses::Zero(5, 3);
  EXPECT_EQ(message([&] { design_velocity(still, walk, dictionary()); }),
            "the path has no length: its 5 points are all at (0.000, 0.000) (root)");
  VelocityOptions options;
  options.style = "happy";
  EXPECT_EQ(message([&] { design_velocity(straight(1.0), walk, dictionary(), options); }),
            "unknown style 'happy'; the speed dictionary's styles are neutral, old, proud");
  const VelocityPlan old_run = {segment(Gait::run, PlanSegment::Extent::rest, 0, "old")};
  EXPECT_EQ(message([&] { design_velocity(straight(1.0), old_run, dictionary()); }),
            "the speed dictionary has no entry for (old, run) of plan segment 1 (run old for the rest of the path); "
            "its styles with run are neutral, proud");
  EXPECT_EQ(message([&] { design_velocity(straight(1.0), {segment(Gait::idle, kDuration, 1.0)}, dictionary()); }),
            "the plan has no walk or run segment to cover the path");
  EXPECT_THROW(design_velocity(straight(1.0), walk, SpeedDictionary{}), InputError);
}

TEST(VelocityDesign, DuplicatePointsAreMerged) {
  Poses path(4, 3);
  path << 0, 0, 0, 0, 1, 0, 0, 1, 0, 0, 2, 0;
  const VelocityDesign d = design_velocity(path, {segment(Gait::walk)}, dictionary());
  expect_well_formed(d, 2.0, 0.5);
}

TEST(VelocityDesign, PlanProblems) {
  EXPECT_EQ(plan_problem({}), "the plan has no segments");
  EXPECT_EQ(plan_problem({segment(Gait::walk)}), "");
  EXPECT_NE(plan_problem({segment(Gait::idle, kDistance, 2.0), segment(Gait::walk)}), "");
  EXPECT_NE(plan_problem({segment(Gait::idle), segment(Gait::walk)}), "");
  EXPECT_NE(plan_problem({segment(Gait::walk), segment(Gait::run, kDistance, 2.0)}), "");
  EXPECT_EQ(plan_problem({segment(Gait::walk), segment(Gait::idle, kDuration, 2.0)}), "");
  EXPECT_NE(plan_problem({segment(Gait::walk, kDistance, 0.0)}), "");
  EXPECT_NE(plan_problem({segment(Gait::walk, kDuration, -1.0)}), "");
  EXPECT_NE(plan_problem({segment(Gait::walk, kDuration, std::nan(""))}), "");
}

TEST(VelocityDesign, StreamsInAndOut) {
  Motion path;
  path.root = straight(3.0).cast<float>();
  path.metadata["source"] = "drawn.svg";
  const Poses root = path_from_stream(path);
  EXPECT_EQ(root.rows(), path.root.rows());
  const VelocityDesign d = design_velocity(root, {segment(Gait::walk)}, dictionary());
  const Motion control = to_control_stream(d, path.metadata);
  EXPECT_NO_THROW(control.validate());
  EXPECT_EQ(control.fps, kFps);
  EXPECT_EQ(control.num_frames(), d.num_frames());
  EXPECT_EQ(control.metadata["source"], "drawn.svg");
  const nlohmann::ordered_json report = describe(d);
  EXPECT_EQ(report["frames"], d.num_frames());
  EXPECT_EQ(report["segments"][0]["state"], "walk");

  Motion timed = path;
  timed.fps = 30;
  EXPECT_THROW(path_from_stream(timed), InputError);
  Motion labelled = path;
  labelled.content = LabelTrack::constant("walk", int(path.root.rows()));
  EXPECT_THROW(path_from_stream(labelled), InputError);
  EXPECT_THROW(path_from_stream(Motion{}), InputError);
}

}  // namespace
}  // namespace svr
