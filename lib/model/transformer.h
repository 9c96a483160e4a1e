// The coupling network's transformer: pre-norm layers of multi-head causal self-attention
// over the frames of each sequence (frame t attends frames t - window .. t, with a learned
// bias per head and offset, relative to the frame so that cached generation matches) and
// a position-wise feed-forward block.
#pragma once

#include <deque>

#include "model/config.h"
#include "model/parameters.h"

namespace svr {

// Rows of a batch: num_sequences blocks of frames_per_sequence consecutive frames.
struct SequenceLayout {
  int num_sequences = 1;
  int frames_per_sequence = 1;
  Eigen::Index rows() const { return static_cast<Eigen::Index>(num_sequences) * frames_per_sequence; }
};

// Xavier-uniform weights, seeded by the parameter's name and the model seed.
ad::Matrix xavier_uniform(int inputs, int outputs, const std::string& name, std::uint64_t seed);

// For generation frame by frame: each layer's keys and values of the frames that the next
// frame attends to (the last `window` ones), for a batch of sequences; cost and memory per
// frame stay constant in the length of the motion.
struct AttentionCache {
  std::vector<std::deque<ad::Matrix>> keys, values;  // per layer, oldest first: sequences x width
};

class Transformer {
 public:
  Transformer(ParameterSet& parameters, const std::string& prefix, const FlowConfig& config);
  // tokens: rows x model_width.
  ad::Var forward(const ad::Var& tokens, const SequenceLayout& layout) const;
  // The outputs for one new frame of each sequence (tokens: sequences x model_width), as
  // forward() gives them for the last frame of the sequences so far; updates the cache.
  ad::Matrix next(const ad::Matrix& tokens, AttentionCache& cache) const;

 private:
  struct Layer {
    ad::Var norm1_gain, norm1_bias, qkv_weight, qkv_bias, out_weight, out_bias, position_bias;
    ad::Var norm2_gain, norm2_bias, hidden_weight, hidden_bias, output_weight, output_bias;
  };
  std::vector<Layer> layers_;
  int heads_;
  int window_;  // -1: global (the whole sequence)
};

}  // namespace svr
