#include "kinematics/speed_dictionary.h"

#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <fstream>
#include <functional>
#include <iterator>
#include <tuple>

#include "core/error.h"
#include "formats/bvh_import.h"
#include "formats/dataset_file.h"
#include "formats/speed_dictionary_file.h"
#include "formats/synthetic_bvh.h"
#include "unit/test_data.h"

namespace svr {
namespace {

constexpr double kFps = 30.0;

// A dataset of hand-made clips: each clip's frame t moves speed(t) m/s straight ahead and
// turns turn(t) rad/s, so that every statistic has an exact expected value. The hips stand
// over the root.
struct ClipSpec {
  std::string style = "old";
  std::string content = "walk";
  int frames = 40;
  std::function<double(int)> speed = [](int) { return 1.0; };
  std::function<double(int)> turn = [](int) { return 0.0; };
  bool test = false;
  Augmentation augmentation = Augmentation::none;
};

Dataset dataset_of(const std::vector<ClipSpec>& specs) {
  Dataset d;
  d.fps = kFps;
  d.style_names = {"old", "proud"};
  d.content_names = {"kick", "run", "walk"};
  int rows = 0;
  for (const ClipSpec& s : specs) rows += s.frames;
  d.displacements = Poses::Zero(rows, 3);
  d.poses = Poses::Zero(rows, 63);
  d.poses.col(1).setConstant(0.9);  // the hips' height
  int first = 0;
  for (const ClipSpec& s : specs) {
    DatasetClip clip;
    auto index = [](const std::vector<std::string>& names, const std::string& name) {
      return static_cast<int>(std::find(names.begin(), names.end(), name) - names.begin());
    };
    clip.style = index(d.style_names, s.style);
    clip.content = index(d.content_names, s.content);
    clip.test = s.test;
    clip.augmentation = s.augmentation;
    clip.first_frame = first;
    clip.num_frames = s.frames;
    for (int t = 1; t < s.frames; ++t)
      d.displacements.row(first + t) << 0.0, s.speed(t) / kFps, s.turn(t) / kFps;
    d.clips.push_back(clip);
    first += s.frames;
  }
  return d;
}

TEST(SpeedDictionary, TypicalSpeedIsTheMedianOfClipMeansWithARobustSpread) {
  std::vector<ClipSpec> specs;
  for (double v : {1.0, 1.2, 1.4, 1.6}) {
    ClipSpec s;
    s.speed = [v](int) { return v; };
    specs.push_back(s);
  }
  const SpeedDictionary d = measure_speed_dictionary(dataset_of(specs));
  ASSERT_EQ(d.entries.size(), 1u);
  const GaitStatistics& e = d.entries[0];
  EXPECT_EQ(e.style, "old");
  EXPECT_EQ(e.content, "walk");
  EXPECT_EQ(e.num_clips, 4);
  EXPECT_EQ(e.num_frames, 4 * (40 - 2 * 6));  // frames 6 to 33 of each clip
  EXPECT_NEAR(e.speed, 1.3, 1e-12);
  EXPECT_NEAR(e.speed_spread, (1.45 - 1.15) / 1.349, 1e-12);  // quartiles of 1.0, 1.2, 1.4, 1.6
  EXPECT_NEAR(e.speed_min, 1.0, 1e-12);
  EXPECT_NEAR(e.speed_max, 1.6, 1e-12);
  EXPECT_NEAR(e.acceleration, 0.0, 1e-12);
  EXPECT_EQ(d.fps, kFps);
  // Clips that never change speed cannot time a start from rest: not a usable dictionary.
  EXPECT_THROW(d.validate(), InputError);
}

TEST(SpeedDictionary, LeavesOutTheSmoothedEdgesOfEachClip) {
  ClipSpec s;
  s.speed = [](int t) { return t < 6 || t > 33 ? 0.3 : 1.1; };  // 40 frames: interior 6..33
  const GaitStatistics e = measure_speed_dictionary(dataset_of({s})).entries.at(0);
  EXPECT_NEAR(e.speed, 1.1, 1e-12);
  SpeedDictionaryOptions keep_edges;
  keep_edges.edge_frames = 0;
  EXPECT_LT(measure_speed_dictionary(dataset_of({s}), keep_edges).entries.at(0).speed, 1.0);
}

TEST(SpeedDictionary, AccelerationAndTurningBoundsAreMeasuredPerFrame) {
  ClipSpec straight;
  straight.frames = 60;
  straight.speed = [](int t) { return 0.5 + 0.01 * t; };  // +0.3 m/s^2
  EXPECT_NEAR(measure_speed_dictionary(dataset_of({straight})).entries.at(0).acceleration, 0.3, 1e-9);
  ClipSpec s = straight;
  s.turn = [](int t) { return t % 2 ? 0.8 : -0.4; };
  const GaitStatistics e = measure_speed_dictionary(dataset_of({s})).entries.at(0);
  EXPECT_NEAR(e.turning_rate, 0.8, 1e-12);  // the 95th percentile of 0.4 and 0.8, half each
  // v |w| at the frames turning 0.8 rad/s; the top 5% of them are near frame 53.
  double highest = 0.0;
  for (int t = 6; t <= 53; ++t) highest = std::max(highest, (0.5 + 0.01 * t) * std::abs(s.turn(t)));
  EXPECT_GT(e.lateral_acceleration, 0.8 * 0.95);
  EXPECT_LE(e.lateral_acceleration, highest + 1e-12);
}

TEST(SpeedDictionary, BoundsTheClipsCannotMeasureComeFromTheContentsOtherStyles) {
  // Old walks and runs turn; the proud walk goes straight: its turning bounds are the old
  // walk's (the median of the one other walk), never the run's, and it says so.
  ClipSpec old_walk, old_run, proud_walk;
  old_walk.speed = proud_walk.speed = [](int t) { return 0.5 + 0.01 * t; };
  old_walk.turn = [](int t) { return t % 2 ? 0.8 : -0.4; };
  old_run = old_walk;
  old_run.content = "run";
  old_run.turn = [](int t) { return t % 2 ? 2.0 : -1.0; };
  proud_walk.style = "proud";
  const SpeedDictionary d = measure_speed_dictionary(dataset_of({old_walk, old_run, proud_walk}));
  const GaitStatistics &own = *d.find("old", "walk"), &straight = *d.find("proud", "walk");
  EXPECT_TRUE(own.borrowed.empty());
  EXPECT_TRUE(d.find("old", "run")->borrowed.empty());
  EXPECT_EQ(straight.borrowed, (std::vector<std::string>{"lateral_acceleration", "turning_rate"}));
  EXPECT_EQ(straight.lateral_acceleration, own.lateral_acceleration);
  EXPECT_EQ(straight.turning_rate, own.turning_rate);
  EXPECT_NEAR(straight.acceleration, 0.3, 1e-9);  // its own
  EXPECT_NO_THROW(d.validate());
  EXPECT_NE(summarize(d).find("(proud, walk) lateral_acceleration, turning_rate: the other styles' median"),
            std::string::npos)
      << summarize(d);
  // Where no style of the content measured it, nothing is borrowed and the dictionary is refused.
  ClipSpec proud_run = proud_walk;
  proud_run.content = "run";
  ClipSpec straight_old_run = old_run;
  straight_old_run.turn = [](int) { return 0.0; };
  const SpeedDictionary runs = measure_speed_dictionary(dataset_of({straight_old_run, proud_run}));
  EXPECT_TRUE(runs.entries.at(0).borrowed.empty());
  EXPECT_THROW(runs.validate(), InputError);
}

TEST(SpeedDictionary, SpeedChangesAreTheHipsNotTheSmoothRoots) {
  // A steady root whose hips surge back and forth 2 cm at a step rate of 2 Hz: the speed
  // changes are the hips' (their acceleration amplitude A (2 pi f)^2, damped by the
  // smoothing over sigma = 0.1 s by exp(-(2 pi f sigma)^2 / 2); |cos| has median 1/sqrt 2).
  const double amplitude = 0.02, rate = 2.0 * 3.14159265358979 * 2.0;
  ClipSpec walk;
  walk.frames = 156;  // 5 s: frames 6 to 149 are ten step cycles less a few frames
  Dataset d = dataset_of({walk});
  for (int t = 0; t < d.clips[0].num_frames; ++t) d.poses(t, 2) = amplitude * std::sin(rate * t / kFps);
  const double expected = amplitude * rate * rate * std::exp(-0.5 * std::pow(rate * 0.1, 2)) / std::sqrt(2.0);
  EXPECT_NEAR(measure_speed_dictionary(d).entries.at(0).acceleration, expected, 0.1 * expected);
  for (int t = 0; t < d.clips[0].num_frames; ++t) d.poses(t, 2) = 0.0;
  EXPECT_NEAR(measure_speed_dictionary(d).entries.at(0).acceleration, 0.0, 1e-9);
}

TEST(SpeedDictionary, MeasuresTrainingOriginalsOfLocomotionContentsOnly) {
  ClipSpec walk, test, mirrored, kick, run, proud, short_clip;
  test.test = true;
  test.speed = [](int) { return 5.0; };
  mirrored.augmentation = Augmentation::mirrored;
  mirrored.speed = [](int) { return 7.0; };
  kick.content = "kick";
  run.content = "run";
  run.speed = [](int) { return 2.5; };
  proud.style = "proud";
  short_clip.frames = 15;  // 3 interior frames: skipped
  short_clip.speed = [](int) { return 9.0; };
  const Dataset d = dataset_of({walk, test, mirrored, kick, run, proud, short_clip});
  const SpeedDictionary dictionary = measure_speed_dictionary(d);
  ASSERT_EQ(dictionary.entries.size(), 3u);
  EXPECT_EQ(dictionary.styles(), (std::vector<std::string>{"old", "proud"}));
  EXPECT_EQ(dictionary.contents(), (std::vector<std::string>{"run", "walk"}));
  ASSERT_NE(dictionary.find("old", "walk"), nullptr);
  EXPECT_NEAR(dictionary.find("old", "walk")->speed, 1.0, 1e-12);
  EXPECT_EQ(dictionary.find("old", "walk")->num_clips, 1);
  EXPECT_NEAR(dictionary.find("old", "run")->speed, 2.5, 1e-12);
  EXPECT_EQ(dictionary.find("proud", "run"), nullptr);
  SpeedDictionaryOptions everything;
  everything.include_test = everything.include_augmented = true;
  EXPECT_EQ(measure_speed_dictionary(d, everything).find("old", "walk")->num_clips, 3);
}

TEST(SpeedDictionary, DatasetWithoutLocomotionIsAnErrorNamingItsContents) {
  ClipSpec kick;
  kick.content = "kick";
  try {
    measure_speed_dictionary(dataset_of({kick}));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("walk, run"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("kick, run, walk"), std::string::npos) << e.what();
  }
  EXPECT_THROW(SpeedDictionary{}.validate(), InputError);
}

TEST(SpeedDictionary, SyntheticGaitsMoveAtTheirStride) {
  std::vector<LabelledClip> clips;
  for (auto [content, cycles, stride] : {std::tuple{"walk", 0.9, 1.3}, std::tuple{"run", 1.4, 2.0}}) {
    SyntheticGait gait;
    gait.cycles_per_second = cycles;
    gait.stride = stride;
    ImportOptions options;
    options.style = "neutral";
    options.content = content;
    clips.push_back({import_bvh(synthetic_gait(gait), std::string(content) + ".bvh", options), false});
  }
  const SpeedDictionary d = measure_speed_dictionary(build_dataset(clips, DatasetOptions{}));
  EXPECT_NEAR(d.find("neutral", "walk")->speed, 0.9 * 1.3, 0.02 * 0.9 * 1.3);
  EXPECT_NEAR(d.find("neutral", "run")->speed, 1.4 * 2.0, 0.02 * 1.4 * 2.0);
}

// The real Xia data: plausible speeds, and the committed default dictionary is what
// `make -C examples speeds` measures.
TEST(SpeedDictionary, XiaTrainingSplit) {
  const std::string data = test::shared_data_dir();
  if (data.empty()) GTEST_SKIP() << "../shared/data not found (set STYLEVR_DATA): skipping the Xia speed checks";
  std::string split;
  const std::vector<LabelledClip> clips =
      import_folder(data + "/mocap_xia", ImportOptions{}, "", DatasetOptions{}, split);
  // Through the dataset file, as `velocity-design --build-dictionary` reads it (float32).
  const Dataset dataset = dataset_file::decode(dataset_file::encode(build_dataset(clips, DatasetOptions{})), "xia");
  const SpeedDictionary measured = measure_speed_dictionary(dataset);
  ASSERT_EQ(measured.styles().size(), 8u);
  for (const std::string& style : measured.styles()) {
    const GaitStatistics* walk = measured.find(style, "walk");
    const GaitStatistics* run = measured.find(style, "run");
    ASSERT_TRUE(walk && run) << style;
    EXPECT_GT(walk->speed, 0.5) << style;
    EXPECT_LT(walk->speed, 2.0) << style;
    EXPECT_GT(run->speed, walk->speed) << style;
    EXPECT_LT(run->speed, 4.0) << style;
    for (const GaitStatistics* e : {walk, run}) {
      EXPECT_GT(e->acceleration, 0.05) << style;
      EXPECT_LT(e->acceleration, 5.0) << style;
      EXPECT_GT(e->turning_rate, 0.2) << style;
    }
  }
  EXPECT_LT(measured.find("depressed", "walk")->speed, measured.find("proud", "walk")->speed);

  const std::string committed_path = std::string(SVR_TEST_FIXTURES_DIR) + "/../../examples/models/default.speeds.json";
  std::ifstream file(committed_path);
  ASSERT_TRUE(file) << "cannot open " << committed_path;
  const std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  const SpeedDictionary committed = speed_dictionary_file::decode(text, committed_path);
  ASSERT_EQ(committed.entries.size(), measured.entries.size());
  for (size_t i = 0; i < measured.entries.size(); ++i) {
    const GaitStatistics &a = measured.entries[i], &b = committed.entries[i];
    EXPECT_EQ(a.style, b.style);
    EXPECT_EQ(a.content, b.content);
    EXPECT_EQ(a.num_clips, b.num_clips);
    // The same sums in the same order; only the compiler's choice of fused operations may differ.
    for (auto [x, y] : {std::pair{a.speed, b.speed}, std::pair{a.acceleration, b.acceleration},
                        std::pair{a.lateral_acceleration, b.lateral_acceleration},
                        std::pair{a.turning_rate, b.turning_rate}})
      EXPECT_NEAR(x, y, 1e-9 * std::abs(y))
          << a.style << " " << a.content << ": regenerate with make -C examples speeds";
  }
}

}  // namespace
}  // namespace svr
