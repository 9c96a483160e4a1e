#include "model/classifier.h"

#include <gtest/gtest.h>

#include <cmath>

#include "../evaluation/evaluation_test_util.h"
#include "core/error.h"

namespace svr {
namespace {

TEST(WindowFeatures, PoolPosesVelocitiesAndRootRates) {
  const double fps = 30;
  Poses local(10, 63), displacements = Poses::Zero(10, 3);
  for (int t = 0; t < 10; ++t) {
    for (int c = 0; c < 63; ++c) local(t, c) = 0.01 * c + 0.002 * t;  // every value moves 0.06 m/s
    displacements.row(t) << 0.04, 0.0, t % 2 ? 0.01 : -0.01;
  }
  const ad::Matrix f = window_features(local, displacements, fps, 4, 3);
  // Windows start at 0, 3 and 6: the last ends at the last frame.
  ASSERT_EQ(f.rows(), 3);
  ASSERT_EQ(f.cols(), kClassifierFeatures);
  for (int c = 0; c < 63; ++c) {
    EXPECT_NEAR(f(1, c), 0.01 * c + 0.002 * 4.5, 1e-6);                      // mean pose of frames 3..6
    EXPECT_NEAR(f(1, 63 + c), 0.002 * std::sqrt(1.25), 1e-6);                // its standard deviation
    EXPECT_NEAR(f(1, 126 + c), 0.06, 1e-5);                                   // mean velocity, m/s
    EXPECT_NEAR(f(1, 189 + c), 0.0, 1e-5);                                    // constant
  }
  EXPECT_NEAR(f(0, 252), 1.2, 1e-5);  // dx rate, m/s
  EXPECT_NEAR(f(0, 255), 0.0, 1e-6);
  EXPECT_NEAR(f(0, 254), 0.3 / 3, 1e-5);  // dyaw of frames 1..3: +, -, +: mean 0.01 * 30 / 3
  // A clip shorter than the window gives one window of its own length.
  EXPECT_EQ(window_features(local.topRows(3), displacements.topRows(3), fps, 16, 4).rows(), 1);
  EXPECT_THROW(window_features(local.topRows(2), displacements.topRows(2), fps, 16, 4), InputError);
}

TEST(WindowFeatures, WithoutRootRatesTheirSixFeaturesAreZeroAndTheRestTheSame) {
  Poses local(12, 63), displacements(12, 3);
  for (int t = 0; t < 12; ++t) {
    for (int c = 0; c < 63; ++c) local(t, c) = std::sin(0.3 * t + c);
    displacements.row(t) << 0.05, 0.01 * t, 0.02;
  }
  const ad::Matrix all = window_features(local, displacements, 30, 5, 2);
  const ad::Matrix pose = window_features(local, displacements, 30, 5, 2, false);
  ASSERT_EQ(pose.rows(), all.rows());
  EXPECT_EQ(pose.leftCols(252), all.leftCols(252));
  EXPECT_TRUE(pose.rightCols(6).isZero(0));
  EXPECT_FALSE(all.rightCols(6).isZero(1e-3));
}

ClassifierOptions quick() {
  ClassifierOptions options;
  options.steps = 300;
  options.validation_fraction = 0.2;
  return options;
}

TEST(TrainClassifier, RecognisesTheSyntheticStylesAndIsDeterministic) {
  const Dataset& dataset = test::synthetic_dataset();
  const Classifier style = train_classifier(dataset, "style", quick());
  EXPECT_EQ(style.label_names, dataset.style_names);
  EXPECT_NO_THROW(style.validate("test"));
  // The synthetic styles differ in their spine's lean alone: all test clips but one of six
  // are told apart after training on a dozen (chance: one in three).
  EXPECT_GE(clip_accuracy(style, dataset, true), 0.8);
  EXPECT_DOUBLE_EQ(style.training["test_accuracy"].get<double>(), clip_accuracy(style, dataset, true));
  EXPECT_GT(style.training["validation_clips"].get<int>(), 0);
  const Classifier again = train_classifier(dataset, "style", quick());
  EXPECT_EQ(again.output_weight, style.output_weight);
  const Classifier content = train_classifier(dataset, "content", quick());
  EXPECT_DOUBLE_EQ(clip_accuracy(content, dataset, true), 1.0);
  EXPECT_THROW(train_classifier(dataset, "tempo", quick()), UsageError);
}

// Without the root's rates a classifier judges the body alone: another path under the same
// poses (a run's speed, a turn) does not change what it recognises, where it changes what a
// classifier of all the features reads.
TEST(TrainClassifier, WithoutRootRatesTheSpeedOfThePathDoesNotCount) {
  const Dataset& dataset = test::synthetic_dataset();
  ClassifierOptions options = quick();
  options.root_rates = false;
  const Classifier pose = train_classifier(dataset, "content", options);
  const Classifier all = train_classifier(dataset, "content", quick());
  EXPECT_FALSE(pose.root_rates);
  EXPECT_TRUE(all.root_rates);
  EXPECT_FALSE(pose.training["options"]["root_rates"].get<bool>());
  EXPECT_DOUBLE_EQ(clip_accuracy(pose, dataset, true), 1.0);
  const DatasetClip& clip = dataset.clips.front();
  const Poses local = dataset.poses.middleRows(clip.first_frame, clip.num_frames);
  const Poses displacements = dataset.displacements.middleRows(clip.first_frame, clip.num_frames);
  Poses faster = displacements;
  faster.col(0) *= 3.0;
  faster.col(2).array() += 0.05;
  EXPECT_EQ(pose.clip_log_probabilities(local, faster, dataset.fps),
            pose.clip_log_probabilities(local, displacements, dataset.fps));
  EXPECT_NE(all.clip_log_probabilities(local, faster, dataset.fps),
            all.clip_log_probabilities(local, displacements, dataset.fps));
}

TEST(Classifier, ValidateNamesTheArrayOfTheWrongShape) {
  Classifier c = train_classifier(test::synthetic_dataset(), "style", quick());
  c.output_bias = ad::Matrix::Zero(1, 5);
  try {
    c.validate("c.npz");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.message(), "classifier 'style': output_bias is [1,5], expected [1,3] (c.npz)");
  }
}

}  // namespace
}  // namespace svr
