#include "model/batch.h"

#include <gtest/gtest.h>

#include "unit/model/model_test_util.h"

namespace svr {
namespace {

FlowConfig small_config() {
  FlowConfig config;
  config.context_frames = 4;
  return config;
}

// The context poses of every row, minus the clean ones.
std::vector<Eigen::MatrixXf> context_offsets(const Batch& corrupted, const Batch& clean, const FlowConfig& config) {
  std::vector<Eigen::MatrixXf> offsets;
  const ad::Matrix& a = corrupted.input.condition.value();
  const ad::Matrix& b = clean.input.condition.value();
  for (Eigen::Index row = 0; row < a.rows(); ++row) {
    Eigen::MatrixXf offset(config.context_frames, config.pose_size);
    for (int k = 0; k < config.context_frames; ++k)
      offset.row(k) = a.row(row).segment(config.pose_column(k), config.pose_size) -
                      b.row(row).segment(config.pose_column(k), config.pose_size);
    offsets.push_back(offset);
  }
  return offsets;
}

TEST(Batch, RowsHoldTheContextBeforeTheirFrame) {
  const Dataset dataset = test::random_clip(12);
  const FlowConfig config = small_config();
  const Batch batch = make_batch(dataset, normalisation_of(dataset), {0}, 12, config);
  ASSERT_EQ(batch.x.rows(), 8);
  const ad::Matrix& condition = batch.input.condition.value();
  for (int m = 0; m < 8; ++m) {
    EXPECT_TRUE(batch.x.row(m).isApprox(dataset.poses.row(4 + m).cast<float>()));
    for (int k = 0; k < 4; ++k)
      EXPECT_TRUE(condition.row(m).segment(config.pose_column(k), 63).isApprox(dataset.poses.row(m + k).cast<float>()));
    for (int k = 0; k <= 4; ++k)
      EXPECT_TRUE(condition.row(m).segment(config.displacement_column(k), 3)
                      .isApprox(dataset.displacements.row(m + k).cast<float>()));
  }
}

TEST(Batch, NoiseMovesEachContextValueOnItsOwn) {
  const Dataset dataset = test::random_clip(40);
  const FlowConfig config = small_config();
  std::mt19937_64 generator(3);
  const Batch clean = make_batch(dataset, normalisation_of(dataset), {0}, 40, config);
  const Batch noisy = make_batch(dataset, normalisation_of(dataset), {0}, 40, config, {.noise = 0.5f}, &generator);
  EXPECT_TRUE(noisy.x.isApprox(clean.x));
  double difference_spread = 0;
  for (const Eigen::MatrixXf& offset : context_offsets(noisy, clean, config)) {
    EXPECT_LT(offset.cwiseAbs().maxCoeff(), 0.5f * 6);
    difference_spread += (offset.bottomRows(3) - offset.topRows(3)).squaredNorm();
  }
  EXPECT_GT(difference_spread, 1.0);  // the velocity in the context changes
}

TEST(Batch, WithoutAGeneratorNothingIsCorrupted) {
  const Dataset dataset = test::random_clip(20);
  const FlowConfig config = small_config();
  const Batch clean = make_batch(dataset, normalisation_of(dataset), {0}, 20, config);
  const Batch same = make_batch(dataset, normalisation_of(dataset), {0}, 20, config,
                                {.dropout = 1.0f, .noise = 1.0f});
  EXPECT_TRUE(same.input.condition.value().isApprox(clean.input.condition.value()));
}

TEST(Batch, DropContextsEmptiesTheContextPosesOfAShareOfRowsAndNothingElse) {
  const Dataset dataset = test::random_clip(60);
  const FlowConfig config = small_config();
  const Batch clean = make_batch(dataset, normalisation_of(dataset), {0}, 60, config);
  const int poses = config.context_frames * config.pose_size;
  const ad::Matrix& before = clean.input.condition.value();
  Batch dropped = clean;
  drop_contexts(dropped, config, 0.5f, 7);
  const ad::Matrix& after = dropped.input.condition.value();
  int empty = 0;
  for (Eigen::Index row = 0; row < after.rows(); ++row) {
    const bool is_empty = after.row(row).head(poses).isZero(0.0f);
    empty += is_empty;
    if (!is_empty) {
      EXPECT_TRUE(after.row(row).head(poses).isApprox(before.row(row).head(poses))) << "row " << row;
    }
    EXPECT_EQ(after.row(row).tail(after.cols() - poses), before.row(row).tail(before.cols() - poses)) << "row " << row;
  }
  EXPECT_GT(empty, 10);
  EXPECT_LT(empty, 46);  // of 56 rows
  EXPECT_EQ(dropped.x, clean.x);
  Batch none = clean, all = clean;
  drop_contexts(none, config, 0.0f, 7);
  drop_contexts(all, config, 1.0f, 7);
  EXPECT_EQ(none.input.condition.value(), before);
  EXPECT_TRUE(all.input.condition.value().leftCols(poses).isZero(0.0f));
}

TEST(Batch, DropStylesEmptiesTheStyleOneHotsOfWholeWindowsAndNothingElse) {
  Dataset dataset = test::random_clip(200);
  dataset.windows.clear();
  std::vector<int> windows;
  for (int w = 0; w < 10; ++w) {
    dataset.windows.push_back({.clip = 0, .start = 20 * w, .length = 20});
    windows.push_back(w);
  }
  const FlowConfig config = small_config();
  const Batch clean = make_batch(dataset, normalisation_of(dataset), windows, 20, config);
  const int rows = clean.input.layout.frames_per_sequence, sequences = clean.input.layout.num_sequences;
  ASSERT_EQ(sequences, 10);
  const int styles = config.style_column(0), after_styles = config.style_column(config.num_styles);
  const ad::Matrix& before = clean.input.condition.value();
  Batch dropped = clean;
  drop_styles(dropped, config, 0.5f, 7);
  const ad::Matrix& after = dropped.input.condition.value();
  int gone = 0;
  for (int w = 0; w < sequences; ++w) {
    const auto window = after.middleRows(Eigen::Index(w) * rows, rows);
    const auto original = before.middleRows(Eigen::Index(w) * rows, rows);
    const bool style_gone = window.middleCols(styles, config.num_styles).isZero(0.0f);
    gone += style_gone;
    if (!style_gone) {
      EXPECT_EQ(window.middleCols(styles, config.num_styles), original.middleCols(styles, config.num_styles));
    }
    EXPECT_EQ(window.leftCols(styles), original.leftCols(styles)) << "window " << w;
    EXPECT_EQ(window.rightCols(after.cols() - after_styles), original.rightCols(after.cols() - after_styles))
        << "window " << w;
  }
  EXPECT_GT(gone, 0);
  EXPECT_LT(gone, sequences);
  EXPECT_EQ(dropped.input.styles, clean.input.styles);
  EXPECT_EQ(dropped.x, clean.x);
  Batch none = clean, all = clean;
  drop_styles(none, config, 0.0f, 7);
  drop_styles(all, config, 1.0f, 7);
  EXPECT_EQ(none.input.condition.value(), before);
  EXPECT_TRUE(all.input.condition.value().middleCols(styles, config.num_styles).isZero(0.0f));
  EXPECT_EQ(all.input.condition.value().rightCols(after.cols() - after_styles),
            before.rightCols(before.cols() - after_styles));
}

}  // namespace
}  // namespace svr
