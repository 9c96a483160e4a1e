#include "model/batch.h"

#include <algorithm>

#include "core/error.h"
#include "kinematics/gait_clock.h"

namespace svr {

Normalisation normalisation_of(const Dataset& dataset) {
  return {dataset.mean.cast<float>(), dataset.std.cast<float>()};
}

Dataset control_dataset(const Dataset& dataset, const FlowConfig& config) {
  Dataset out = dataset;
  if (!config.gait_clock) return out;
  out.displacements.resize(dataset.displacements.rows(), 3 + kClockFeatures);
  out.displacements << dataset.displacements, clock_features(dataset_gait_clock(dataset));
  out.mean.resize(dataset.mean.size() + kClockFeatures);
  out.mean << dataset.mean, Eigen::VectorXd::Zero(kClockFeatures);
  out.std.resize(dataset.std.size() + kClockFeatures);
  out.std << dataset.std, Eigen::VectorXd::Ones(kClockFeatures);
  return out;
}

ad::Matrix normalised(const Eigen::MatrixXf& raw, const Normalisation& n, int offset) {
  const Eigen::Index width = raw.cols();
  return (raw.rowwise() - n.mean.segment(offset, width).transpose())
      .array()
      .rowwise() / n.std.segment(offset, width).transpose().array();
}

Eigen::MatrixXf denormalised(const ad::Matrix& values, const Normalisation& n, int offset) {
  const Eigen::Index width = values.cols();
  return (values.array().rowwise() * n.std.segment(offset, width).transpose().array()).rowwise() +
         n.mean.segment(offset, width).transpose().array();
}

Batch make_batch(const Dataset& dataset, const Normalisation& n, const std::vector<int>& windows,
                 int window_length, const FlowConfig& config, const ContextCorruption& corruption,
                 std::mt19937_64* generator) {
  const int tau = config.context_frames, pose = config.pose_size, disp = config.displacement_size;
  const int modelled = window_length - tau;
  if (dataset.displacements.cols() != disp)
    throw InputError("the dataset has " + std::to_string(dataset.displacements.cols()) +
                     " control values per frame, the model " + std::to_string(disp) + " (control_dataset)");
  if (modelled < 1)
    throw UsageError("window length " + std::to_string(window_length) + " leaves no frame after the " +
                     std::to_string(tau) + " context frames");
  Batch batch;
  batch.input.layout = {static_cast<int>(windows.size()), modelled};
  const Eigen::Index rows = batch.input.layout.rows();
  batch.x.resize(rows, pose);
  ad::Matrix condition = ad::Matrix::Zero(rows, config.condition_size());
  batch.weight = Eigen::VectorXf::Zero(rows);
  batch.pair_weight = Eigen::VectorXf::Zero(std::max<Eigen::Index>(rows - 1, 0));
  batch.contacts = Eigen::MatrixXf::Zero(rows, 4);
  const bool contacts = dataset.contacts.rows() == dataset.poses.rows() && dataset.contacts.cols() == 4;
  batch.input.styles.resize(static_cast<size_t>(rows));
  std::bernoulli_distribution dropout(corruption.dropout);
  std::normal_distribution<float> noise(0.0f, 1.0f);
  const Eigen::VectorXf pose_mean = n.mean.head(pose), pose_std = n.std.head(pose);
  const Eigen::VectorXf disp_mean = n.mean.segment(pose, disp), disp_std = n.std.segment(pose, disp);
  auto pose_row = [&](long frame) -> Eigen::RowVectorXf {
    return ((dataset.poses.row(frame).transpose().cast<float>() - pose_mean).cwiseQuotient(pose_std)).transpose();
  };
  auto disp_row = [&](long frame) -> Eigen::RowVectorXf {
    return ((dataset.displacements.row(frame).transpose().cast<float>() - disp_mean).cwiseQuotient(disp_std)).transpose();
  };
  for (size_t w = 0; w < windows.size(); ++w) {
    const DatasetWindow& window = dataset.windows.at(static_cast<size_t>(windows[w]));
    const DatasetClip& clip = dataset.clips[static_cast<size_t>(window.clip)];
    if (window.length <= tau)
      throw InputError("window " + std::to_string(windows[w]) + " has " + std::to_string(window.length) +
                       " frames, not more than the " + std::to_string(tau) + " context frames");
    const long first = clip.first_frame + window.start;
    for (int m = 0; m < modelled; ++m) {
      const Eigen::Index row = static_cast<Eigen::Index>(w) * modelled + m;
      const int t = std::min(tau + m, window.length - 1);  // padding repeats the last frame
      const bool real = tau + m < window.length;
      batch.weight(row) = real ? 1.0f : 0.0f;
      if (m + 1 < modelled) batch.pair_weight(row) = tau + m + 1 < window.length ? 1.0f : 0.0f;
      batch.x.row(row) = pose_row(first + t);
      if (real && contacts) batch.contacts.row(row) = dataset.contacts.row(first + t).cast<float>();
      const bool drop = generator && corruption.dropout > 0.0f && dropout(*generator);
      for (int k = 0; k < tau; ++k)
        if (!drop) condition.row(row).segment(config.pose_column(k), pose) = pose_row(first + t - tau + k);
      if (generator && corruption.noise > 0.0f) {
        const float level = corruption.noise * std::uniform_real_distribution<float>()(*generator);
        for (int i = 0; i < tau * pose; ++i) condition(row, config.pose_column(0) + i) += level * noise(*generator);
      }
      for (int k = 0; k <= tau; ++k)
        condition.row(row).segment(config.displacement_column(k), disp) = disp_row(first + t - tau + k);
      condition(row, config.style_column(clip.style)) = 1.0f;
      condition(row, config.content_column(clip.content)) = 1.0f;
      batch.input.styles[static_cast<size_t>(row)] = clip.style;
    }
  }
  batch.input.condition = ad::constant(std::move(condition));
  return batch;
}

namespace {

// Empties, with probability `probability` for each block of `block_rows` consecutive rows,
// the block's condition columns from `column` on (`columns` of them); draws seeded by `seed`.
void empty_drawn_blocks(Batch& batch, Eigen::Index block_rows, int column, int columns, float probability,
                        std::uint64_t seed) {
  if (!(probability > 0)) return;
  ad::Matrix condition = batch.input.condition.value();
  std::mt19937_64 generator(seed);
  std::bernoulli_distribution drop(probability);
  for (Eigen::Index row = 0; row + block_rows <= condition.rows(); row += block_rows)
    if (drop(generator)) condition.block(row, column, block_rows, columns).setZero();
  batch.input.condition = ad::constant(std::move(condition));
}

}  // namespace

void drop_contexts(Batch& batch, const FlowConfig& config, float probability, std::uint64_t seed) {
  empty_drawn_blocks(batch, 1, config.pose_column(0), config.context_frames * config.pose_size, probability, seed);
}

void drop_styles(Batch& batch, const FlowConfig& config, float probability, std::uint64_t seed) {
  empty_drawn_blocks(batch, batch.input.layout.frames_per_sequence, config.style_column(0), config.num_styles,
                     probability, seed);
}

}  // namespace svr
