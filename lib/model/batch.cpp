#include "model/batch.h"

#include <algorithm>

#include "core/error.h"

namespace svr {

Normalisation normalisation_of(const Dataset& dataset) {
  return {dataset.mean.cast<float>(), dataset.std.cast<float>()};
}

Batch make_batch(const Dataset& dataset, const Normalisation& n, const std::vector<int>& windows,
                 int window_length, const FlowConfig& config, float context_dropout, std::mt19937_64* generator) {
  const int tau = config.context_frames, pose = config.pose_size, disp = config.displacement_size;
  const int modelled = window_length - tau;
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
  batch.input.styles.resize(static_cast<size_t>(rows));
  std::bernoulli_distribution dropout(context_dropout);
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
      const bool drop = generator && context_dropout > 0.0f && dropout(*generator);
      for (int k = 0; k < tau; ++k)
        if (!drop) condition.row(row).segment(k * pose, pose) = pose_row(first + t - tau + k);
      for (int k = 0; k <= tau; ++k)
        condition.row(row).segment(tau * pose + k * disp, disp) = disp_row(first + t - tau + k);
      const int labels = tau * pose + (tau + 1) * disp;
      condition(row, labels + clip.style) = 1.0f;
      condition(row, labels + config.num_styles + clip.content) = 1.0f;
      batch.input.styles[static_cast<size_t>(row)] = clip.style;
    }
  }
  batch.input.condition = ad::constant(std::move(condition));
  return batch;
}

}  // namespace svr
