#include "model/training.h"

#include <gtest/gtest.h>

#include <random>

#include "unit/model/model_test_util.h"

namespace svr {
namespace {

// A flow with random parameters (so that no step is the identity) over tau = 3.
struct Fixture {
  FlowConfig config;
  std::unique_ptr<Flow> flow;
  Dataset dataset = test::random_clip(20, 0.5);
  Fixture() {
    config = preset("tiny");
    config.context_frames = 3;
    flow = std::make_unique<Flow>(config);
    std::mt19937_64 generator(7);
    std::normal_distribution<float> normal(0.0f, 0.05f);
    for (const auto& [name, var] : flow->parameters().all())
      var.mutable_value() += ad::Matrix::NullaryExpr(var.rows(), var.cols(), [&] { return normal(generator); });
  }
  Batch batch() const { return make_batch(dataset, normalisation_of(dataset), {0, 0}, 14, config); }
};

TEST(RollOut, WithoutNoiseTheModelsOwnContextsAreTheData) {
  Fixture f;
  const Batch clean = f.batch();
  Batch rolled = f.batch();
  roll_out_contexts(*f.flow, normalisation_of(f.dataset), rolled, 0.0f, 1);
  // The real frames' own latents decode back to them (up to float rounding through the flow).
  EXPECT_LT((rolled.input.condition.value() - clean.input.condition.value()).cwiseAbs().maxCoeff(), 1e-3f);
}

TEST(RollOut, WithNoiseOnlyTheGeneratedFramesOfTheContextsChange) {
  Fixture f;
  const int tau = f.config.context_frames, pose = f.config.pose_size, modelled = 14 - tau;
  const Batch clean = f.batch();
  Batch rolled = f.batch();
  roll_out_contexts(*f.flow, normalisation_of(f.dataset), rolled, 0.5f, 1);
  const ad::Matrix& a = rolled.input.condition.value();
  const ad::Matrix& b = clean.input.condition.value();
  EXPECT_TRUE(rolled.x.isApprox(clean.x));
  for (int w = 0; w < 2; ++w)
    for (int m = 0; m < modelled; ++m)
      for (int k = 0; k < tau; ++k) {
        const Eigen::Index row = w * modelled + m;
        const float change = (a.row(row).segment(f.config.pose_column(k), pose) -
                              b.row(row).segment(f.config.pose_column(k), pose)).cwiseAbs().maxCoeff();
        if (m + k < tau) EXPECT_EQ(change, 0.0f) << "a real frame of the context changed";
        else EXPECT_GT(change, 1e-3f) << "a generated frame of the context is the data's";
      }
  // The two copies of the window drew their own noise: their generated contexts differ.
  EXPECT_GT((a.row(modelled - 1) - a.row(2 * modelled - 1)).cwiseAbs().maxCoeff(), 1e-3f);
  // Displacements and labels stay.
  const Eigen::Index from = f.config.displacement_column(0);
  EXPECT_TRUE(a.rightCols(a.cols() - from).isApprox(b.rightCols(b.cols() - from)));
  // The same seed, the same contexts.
  Batch again = f.batch();
  roll_out_contexts(*f.flow, normalisation_of(f.dataset), again, 0.5f, 1);
  EXPECT_EQ(again.input.condition.value(), a);
}

}  // namespace
}  // namespace svr
