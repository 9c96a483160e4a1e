// Rows for the flow from the training dataset (kinematics/dataset.h): a window of T frames
// gives T - tau modelled frames, each with its condition (the tau poses before it, the
// displacements d_{t-tau..t}, the style and content one-hots), all normalised by the
// dataset's statistics. Windows shorter than T are padded with rows of weight 0 after
// their end; the flow is causal, so padding never changes the real rows.
#pragma once

#include <random>
#include <vector>

#include "kinematics/dataset.h"
#include "model/flow.h"

namespace svr {

struct Normalisation {
  Eigen::VectorXf mean;  // kNumChannels: 63 pose channels, then dx, dz, dyaw
  Eigen::VectorXf std;
};

Normalisation normalisation_of(const Dataset& dataset);

// The dataset as a model of `config` sees it: for a gait clock model (FlowConfig::gait_clock),
// each frame's displacement followed by its gait clock (kinematics/gait_clock.h,
// dataset_gait_clock) and the statistics followed by 0 and 1 for the clock, which is left as
// it is; otherwise the dataset as it is.
Dataset control_dataset(const Dataset& dataset, const FlowConfig& config);

// Rows of raw values of the channels from `offset` on (0: the pose; the pose size: the
// displacements) in normalised units, and back.
ad::Matrix normalised(const Eigen::MatrixXf& raw, const Normalisation& normalisation, int offset);
Eigen::MatrixXf denormalised(const ad::Matrix& values, const Normalisation& normalisation, int offset);

struct Batch {
  ad::Matrix x;                  // rows x pose_size, normalised
  FlowInput input;
  Eigen::VectorXf weight;        // rows: 1 for a real frame, 0 for padding
  Eigen::VectorXf pair_weight;   // rows - 1: 1 where rows i and i + 1 are consecutive real frames
  // rows x 4: 1 where the frame's foot joint skeleton21::kFootJoints[k] is in contact in the
  // data (Dataset::contacts); 0 for padding, and for a dataset without contacts.
  Eigen::MatrixXf contacts;
};

// Corruption of the context poses in training, against exposure bias: generation feeds the
// model its own poses, which stray from the data's. Both are off by default.
struct ContextCorruption {
  float dropout = 0.0f;  // probability that a row's context poses become the mean pose (0)
  // Gaussian noise on the context pose values, its standard deviation drawn for each row
  // uniformly from 0 to this: the model learns to follow a clean context closely and to
  // pull a strayed one back.
  float noise = 0.0f;
};

// Replaces the context poses of each of the batch's rows, with probability `probability`,
// by the mean pose (0 in normalised units), as ContextCorruption::dropout does; the draws
// come from a generator seeded by `seed`. The rest of the condition is kept.
void drop_contexts(Batch& batch, const FlowConfig& config, float probability, std::uint64_t seed);

// Style label dropout, as classifier-free guidance trains: each window of the batch has its
// style one-hot emptied, on all its rows, with probability `probability`; the draws come
// from a generator seeded by `seed`. The content one-hot and Batch::input.styles are kept:
// the latent component and the per-style actnorm still know the style, so a model trained
// so learns its condition with the style label and without it, and generation's style
// strength (model/generation.h) extrapolates from a trained point.
void drop_styles(Batch& batch, const FlowConfig& config, float probability, std::uint64_t seed);

// Builds the rows of the given windows, all cut or padded to `window_length` frames; the
// corruption draws from `generator` (none without one).
Batch make_batch(const Dataset& dataset, const Normalisation& normalisation, const std::vector<int>& windows,
                 int window_length, const FlowConfig& config, const ContextCorruption& corruption = {},
                 std::mt19937_64* generator = nullptr);

}  // namespace svr
