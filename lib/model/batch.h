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

struct Batch {
  ad::Matrix x;                  // rows x pose_size, normalised
  FlowInput input;
  Eigen::VectorXf weight;        // rows: 1 for a real frame, 0 for padding
  Eigen::VectorXf pair_weight;   // rows - 1: 1 where rows i and i + 1 are consecutive real frames
};

// Builds the rows of the given windows, all cut or padded to `window_length` frames.
// context_dropout: the probability that the context poses of a row are replaced by the
// mean pose (0 in the normalised units), against exposure bias at generation time.
Batch make_batch(const Dataset& dataset, const Normalisation& normalisation, const std::vector<int>& windows,
                 int window_length, const FlowConfig& config, float context_dropout, std::mt19937_64* generator);

}  // namespace svr
