#include "model/transformer.h"


#include <cmath>
#include <random>

namespace svr {

// Xavier-uniform initialisation, seeded by the parameter's name so that a model does not
// depend on the order its parts are built in.
ad::Matrix xavier_uniform(int inputs, int outputs, const std::string& name, std::uint64_t seed) {
  std::mt19937_64 generator(seed ^ std::hash<std::string>{}(name));
  const float limit = std::sqrt(6.0f / static_cast<float>(inputs + outputs));
  std::uniform_real_distribution<float> uniform(-limit, limit);
  ad::Matrix m(inputs, outputs);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = uniform(generator);
  return m;
}

Transformer::Transformer(ParameterSet& p, const std::string& prefix, const FlowConfig& config)
    : heads_(config.num_heads), window_(config.local_attention ? config.context_frames : -1) {
  const int d = config.model_width, f = config.feedforward_width;
  for (int l = 0; l < config.num_layers; ++l) {
    const std::string at = prefix + ".layers." + std::to_string(l);
    Layer layer;
    layer.norm1_gain = p.add(at + ".norm1.gain", ad::Matrix::Ones(1, d));
    layer.norm1_bias = p.add(at + ".norm1.bias", ad::Matrix::Zero(1, d));
    layer.qkv_weight = p.add(at + ".attention.qkv.weight", xavier_uniform(d, 3 * d, at + ".qkv", config.seed));
    layer.qkv_bias = p.add(at + ".attention.qkv.bias", ad::Matrix::Zero(1, 3 * d));
    layer.out_weight = p.add(at + ".attention.out.weight", xavier_uniform(d, d, at + ".out", config.seed));
    layer.out_bias = p.add(at + ".attention.out.bias", ad::Matrix::Zero(1, d));
    layer.position_bias = p.add(at + ".attention.position_bias",
                                ad::Matrix::Zero(config.num_heads, config.context_frames + 1));
    layer.norm2_gain = p.add(at + ".norm2.gain", ad::Matrix::Ones(1, d));
    layer.norm2_bias = p.add(at + ".norm2.bias", ad::Matrix::Zero(1, d));
    layer.hidden_weight = p.add(at + ".feedforward.hidden.weight", xavier_uniform(d, f, at + ".hidden", config.seed));
    layer.hidden_bias = p.add(at + ".feedforward.hidden.bias", ad::Matrix::Zero(1, f));
    layer.output_weight = p.add(at + ".feedforward.output.weight", xavier_uniform(f, d, at + ".output", config.seed));
    layer.output_bias = p.add(at + ".feedforward.output.bias", ad::Matrix::Zero(1, d));
    layers_.push_back(layer);
  }
}

ad::Matrix Transformer::next(const ad::Matrix& tokens, AttentionCache& cache) const {
  ad::NoGradGuard no_grad;
  cache.keys.resize(layers_.size());
  cache.values.resize(layers_.size());
  const Eigen::Index d = tokens.cols(), sequences = tokens.rows(), head_width = d / heads_;
  const float norm = 1.0f / std::sqrt(static_cast<float>(head_width));
  ad::Var x = ad::constant(tokens);
  for (size_t l = 0; l < layers_.size(); ++l) {
    const Layer& layer = layers_[l];
    const ad::Var normed = ad::layer_norm_rows(x, layer.norm1_gain, layer.norm1_bias);
    const ad::Matrix qkv = ad::add_row(ad::matmul(normed, layer.qkv_weight), layer.qkv_bias).value();
    std::deque<ad::Matrix>& keys = cache.keys[l];
    std::deque<ad::Matrix>& values = cache.values[l];
    keys.push_back(qkv.middleCols(d, d));
    values.push_back(qkv.middleCols(2 * d, d));
    if (window_ >= 0 && static_cast<int>(keys.size()) > window_ + 1) {
      keys.pop_front();
      values.pop_front();
    }
    const ad::Matrix& bias = layer.position_bias.value();
    const int offsets = static_cast<int>(keys.size());
    ad::Matrix attended = ad::Matrix::Zero(sequences, d);
    Eigen::VectorXf scores(offsets);
    for (Eigen::Index s = 0; s < sequences; ++s)
      for (int h = 0; h < heads_; ++h) {
        const auto q = qkv.row(s).segment(h * head_width, head_width);
        for (int o = 0; o < offsets; ++o)
          scores(o) = q.dot(keys[offsets - 1 - o].row(s).segment(h * head_width, head_width)) * norm +
                      bias(h, std::min<Eigen::Index>(o, bias.cols() - 1));
        scores = (scores.array() - scores.maxCoeff()).exp();
        scores /= scores.sum();
        for (int o = 0; o < offsets; ++o)
          attended.row(s).segment(h * head_width, head_width) +=
              scores(o) * values[offsets - 1 - o].row(s).segment(h * head_width, head_width);
      }
    x = ad::add(x, ad::add_row(ad::matmul(ad::constant(attended), layer.out_weight), layer.out_bias));
    const ad::Var normed2 = ad::layer_norm_rows(x, layer.norm2_gain, layer.norm2_bias);
    const ad::Var hidden = ad::gelu(ad::add_row(ad::matmul(normed2, layer.hidden_weight), layer.hidden_bias));
    x = ad::add(x, ad::add_row(ad::matmul(hidden, layer.output_weight), layer.output_bias));
  }
  return x.value();
}

ad::Var Transformer::forward(const ad::Var& tokens, const SequenceLayout& layout) const {
  ad::Var x = tokens;
  const int window = window_ < 0 ? layout.frames_per_sequence - 1 : window_;
  for (const Layer& layer : layers_) {
    const ad::Var normed = ad::layer_norm_rows(x, layer.norm1_gain, layer.norm1_bias);
    const ad::Var qkv = ad::add_row(ad::matmul(normed, layer.qkv_weight), layer.qkv_bias);
    const ad::Var attended = ad::local_attention(qkv, layer.position_bias, layout.frames_per_sequence, heads_, window);
    x = ad::add(x, ad::add_row(ad::matmul(attended, layer.out_weight), layer.out_bias));
    const ad::Var normed2 = ad::layer_norm_rows(x, layer.norm2_gain, layer.norm2_bias);
    const ad::Var hidden = ad::gelu(ad::add_row(ad::matmul(normed2, layer.hidden_weight), layer.hidden_bias));
    x = ad::add(x, ad::add_row(ad::matmul(hidden, layer.output_weight), layer.output_bias));
  }
  return x;
}

}  // namespace svr
