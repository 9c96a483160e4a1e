#include "model/attention.h"

#include <cmath>
#include <limits>

#include "core/error.h"

namespace svr {

ad::Var local_attention(const ad::Var& q, const ad::Var& k, const ad::Var& v, const ad::Var& position_bias,
                        int frames_per_sequence, int heads, int window) {
  const Eigen::Index rows = q.rows(), width = q.cols(), head_width = width / heads;
  if (width % heads || k.rows() != rows || v.rows() != rows || rows % frames_per_sequence)
    throw UsageError("local_attention: shapes do not fit the heads and sequences");
  const int offsets = std::min(window, frames_per_sequence - 1) + 1;
  // Per offset o: the keys and values of frame t - o (a valid stand-in where t - o is
  // before the sequence; masked out below), and each head's scores.
  ad::Matrix head_sum = ad::Matrix::Zero(width, heads);
  for (Eigen::Index c = 0; c < width; ++c) head_sum(c, c / head_width) = 1.0f / std::sqrt(static_cast<float>(head_width));
  const ad::Var head_sum_var = ad::constant(head_sum);
  ad::Matrix mask = ad::Matrix::Zero(rows, offsets);
  std::vector<ad::Var> scores, shifted_values;
  for (int o = 0; o < offsets; ++o) {
    std::vector<Eigen::Index> source(static_cast<size_t>(rows));
    for (Eigen::Index r = 0; r < rows; ++r) {
      const bool valid = r % frames_per_sequence >= o;
      source[static_cast<size_t>(r)] = valid ? r - o : r;
      if (!valid) mask(r, o) = -std::numeric_limits<float>::infinity();
    }
    const ad::Var keys = o ? ad::gather_rows(k, source) : k;
    shifted_values.push_back(o ? ad::gather_rows(v, source) : v);
    scores.push_back(ad::matmul(ad::mul(q, keys), head_sum_var));  // rows x heads
  }
  // Offsets past the bias's last column share it (global attention over long windows).
  std::vector<ad::Var> bias_columns;
  for (int o = 0; o < offsets; ++o)
    bias_columns.push_back(ad::slice_cols(position_bias, std::min<Eigen::Index>(o, position_bias.cols() - 1), 1));
  const ad::Var bias_per_offset = offsets == position_bias.cols() ? position_bias : ad::concat_cols(bias_columns);
  std::vector<ad::Var> outputs;
  for (int h = 0; h < heads; ++h) {
    std::vector<ad::Var> columns;
    for (int o = 0; o < offsets; ++o) columns.push_back(ad::slice_cols(scores[o], h, 1));
    const ad::Var bias = ad::slice_rows(bias_per_offset, h, 1);  // 1 x offsets
    const ad::Var weights = ad::softmax_rows(ad::add_row(ad::concat_cols(columns), bias), mask);
    ad::Var head_out;
    for (int o = 0; o < offsets; ++o) {
      const ad::Var term = ad::mul_col(ad::slice_cols(shifted_values[o], h * head_width, head_width),
                                       ad::slice_cols(weights, o, 1));
      head_out = o ? ad::add(head_out, term) : term;
    }
    outputs.push_back(head_out);
  }
  return heads == 1 ? outputs[0] : ad::concat_cols(outputs);
}

}  // namespace svr
