#include "evaluation/benchmark.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "evaluation_test_util.h"
#include "evaluation/report.h"
#include "kinematics/speed_dictionary.h"
#include "model/training.h"

namespace svr {
namespace {

BenchmarkOptions quick() {
  BenchmarkOptions options;
  options.takes = 2;
  options.long_frames = 60;
  return options;
}

// The synthetic data's own speeds. Its clips never change speed or turn, so the bounds on
// both are set to a walk's.
const SpeedDictionary& speeds() {
  static const SpeedDictionary d = [] {
    SpeedDictionary measured = measure_speed_dictionary(test::synthetic_dataset());
    for (GaitStatistics& entry : measured.entries) {
      entry.acceleration = 1.0;
      entry.lateral_acceleration = 1.0;
      entry.turning_rate = 1.0;
    }
    measured.validate();
    return measured;
  }();
  return d;
}

std::vector<Classifier> classifiers() {
  ClassifierOptions options;
  options.steps = 200;
  return {train_classifier(test::synthetic_dataset(), "style", options),
          train_classifier(test::synthetic_dataset(), "content", options)};
}

TEST(DatasetMotion, RebuildsTheClipAlongItsDisplacements) {
  const Dataset& dataset = test::synthetic_dataset();
  const Motion motion = dataset_motion(dataset, 0);
  const DatasetClip& clip = dataset.clips[0];
  ASSERT_EQ(motion.num_frames(), clip.num_frames);
  const LocalMotion local = local_motion(motion);
  EXPECT_LT((local.local - dataset.poses.middleRows(clip.first_frame, clip.num_frames)).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LT((local.displacements - dataset.displacements.middleRows(clip.first_frame, clip.num_frames))
                .cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_EQ(motion.style->names[0], dataset.style_names[size_t(clip.style)]);
}

TEST(Benchmark, MeasuresTheTinyModelOnTheSyntheticTestClips) {
  const LoadedModel model = test::tiny_model();
  const Dataset& dataset = test::synthetic_dataset();
  const BenchmarkResult r = run_benchmark(model, dataset, classifiers(), speeds(), quick());
  long test_clips = 0;
  for (const DatasetClip& clip : dataset.clips) test_clips += clip.test;
  EXPECT_EQ(r.test_clips, test_clips);
  EXPECT_TRUE(std::isfinite(r.scoeff) && r.scoeff >= -1 && r.scoeff <= 1);
  EXPECT_TRUE(std::isfinite(r.scoeff_reference));
  // The NLL is training's measure on the test windows.
  EXPECT_NEAR(r.nll,
              mean_negative_log_likelihood(*model.flow, control_dataset(dataset, model.flow->config()),
                                           model.info.normalisation,
                                           windows_of(dataset, true, model.flow->config().context_frames),
                                           dataset.options.window),
              1e-9);
  EXPECT_GT(r.continuity_test, 0);
  EXPECT_GT(r.continuity_long, 0);
  ASSERT_EQ(r.lines.size(), 5u);
  EXPECT_EQ(r.lines[0].name, "real");
  EXPECT_EQ(r.lines[0].motions, test_clips);
  EXPECT_LT(r.lines[0].quality.bone_deviation, 0.01);  // real bones are rigid
  EXPECT_EQ(r.lines[1].motions, 2 * test_clips);
  EXPECT_GT(r.lines[1].diversity, 0);
  EXPECT_EQ(r.lines[2].motions, r.sc.count);
  EXPECT_EQ(r.sc_self.count, test_clips);
  long locomotion = 0;  // the long trajectories: one per walk or run test clip
  for (const DatasetClip& clip : dataset.clips)
    locomotion += clip.test && speeds().find(dataset.style_names[size_t(clip.style)],
                                             dataset.content_names[size_t(clip.content)]);
  ASSERT_GT(locomotion, 0);
  EXPECT_EQ(r.lines[3].motions, locomotion);
  EXPECT_EQ(r.lines[3].quality.frames, locomotion * quick().long_frames);
  // The same trajectories after footfix (the tiny model plants no foot for it to pin).
  EXPECT_EQ(r.lines[4].name, "long-footfixed");
  EXPECT_EQ(r.lines[4].motions, locomotion);
  EXPECT_EQ(r.lines[4].quality.frames, r.lines[3].quality.frames);
  EXPECT_LE(r.lines[4].quality.foot_sliding, r.lines[3].quality.foot_sliding);
  EXPECT_NEAR(r.lines[4].quality.bone_deviation, r.lines[3].quality.bone_deviation, 0.01);
  EXPECT_GE(r.sc_self.mean, 0);
  for (const Line& line : r.lines) {
    ASSERT_TRUE(line.style && line.content) << line.name;
    EXPECT_EQ(line.style->total(), line.motions);
  }
  // The classifiers recognise the real test clips of the synthetic data (all but one of six
  // by style: a small lean of the spine is the only cue, learned from a dozen clips).
  EXPECT_GE(r.lines[0].style->rate(), 0.8);
  EXPECT_DOUBLE_EQ(r.lines[0].content->rate(), 1.0);
  EXPECT_EQ(r.codes.projection.rows(), test_clips);
  // The same run gives the same numbers.
  const BenchmarkResult again = run_benchmark(model, dataset, classifiers(), speeds(), quick());
  EXPECT_EQ(report_json(again, {}).dump(), report_json(r, {}).dump());
}

TEST(Benchmark, RefusesADatasetWithOtherLabels) {
  Dataset other = test::synthetic_dataset();
  other.style_names[0] = "angry";
  EXPECT_THROW(run_benchmark(test::tiny_model(), other, {}, speeds(), quick()), InputError);
}

TEST(Benchmark, RefusesASpeedDictionaryWithoutTheTestClipsGaits) {
  SpeedDictionary other = speeds();
  for (GaitStatistics& entry : other.entries) entry.style = "angry";
  EXPECT_THROW(run_benchmark(test::tiny_model(), test::synthetic_dataset(), {}, other, quick()), InputError);
}

TEST(Recognise, CountsIntendedAgainstRecognisedAndRefusesAnUnknownLabel) {
  const Dataset& dataset = test::synthetic_dataset();
  const std::vector<Classifier> c = classifiers();
  std::vector<Motion> motions;
  std::vector<std::string> intended;
  for (int i = 0; i < static_cast<int>(dataset.clips.size()); ++i)
    if (dataset.clips[size_t(i)].test) {
      motions.push_back(dataset_motion(dataset, i));
      intended.push_back(dataset.style_names[size_t(dataset.clips[size_t(i)].style)]);
    }
  const Recognition r = recognise(c[0], motions, intended);
  EXPECT_EQ(r.total(), long(motions.size()));
  EXPECT_EQ(r.confusion.rows(), 3);
  intended[0] = "angry";
  EXPECT_THROW(recognise(c[0], motions, intended), InputError);
}

}  // namespace
}  // namespace svr
