#include "model/generation.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace svr {

namespace {

void write_labels(ad::Matrix& condition, Eigen::Index row, const FlowConfig& config, Eigen::Index style,
                  Eigen::Index content, float style_value = 1.0f, float content_value = 1.0f) {
  if (style < 0 || style >= config.num_styles || content < 0 || content >= config.num_contents)
    throw InputError("label index out of the model's range");
  condition(row, config.style_column(static_cast<int>(style))) = style_value;
  condition(row, config.content_column(static_cast<int>(content))) = content_value;
}

bool usable_strength(float value) { return std::isfinite(value) && value > 0.0f; }

}  // namespace

Generator::Generator(const Flow& flow, const Normalisation& normalisation, int sequences, LabelStrength strength)
    : flow_(flow), normalisation_(normalisation), strength_(strength) {
  if (!usable_strength(strength.style) ||
      !std::all_of(strength.contents.begin(), strength.contents.end(), usable_strength))
    throw InputError("generation: label strengths must be finite and above 0");
  if (!strength.contents.empty() && strength.contents.size() != size_t(flow.config().num_contents))
    throw InputError("generation: " + std::to_string(strength.contents.size()) + " content strengths for a model of " +
                     std::to_string(flow.config().num_contents) + " contents");
  const FlowConfig& c = flow.config();
  poses_ = ad::Matrix::Zero(sequences, c.context_frames * c.pose_size);
  displacements_ = normalised(Eigen::MatrixXf::Zero(sequences, c.displacement_size), normalisation, c.pose_size)
                       .replicate(1, c.context_frames);
  condition_.resize(sequences, c.condition_size());
}

void Generator::start(int sequence, const Eigen::MatrixXf& poses, const Eigen::MatrixXf& displacements) {
  const FlowConfig& c = flow_.config();
  if (poses.rows() != c.context_frames || poses.cols() != c.pose_size || displacements.rows() != c.context_frames ||
      displacements.cols() != c.displacement_size)
    throw InputError("generation: a start context needs the model's tau poses and displacements");
  const ad::Matrix x = normalised(poses, normalisation_, 0), d = normalised(displacements, normalisation_, c.pose_size);
  poses_.row(sequence) = Eigen::Map<const Eigen::RowVectorXf>(x.data(), x.size());
  displacements_.row(sequence) = Eigen::Map<const Eigen::RowVectorXf>(d.data(), d.size());
}

void Generator::start_standing(int sequence, const Eigen::RowVectorXf& pose) {
  const FlowConfig& c = flow_.config();
  start(sequence, pose.replicate(c.context_frames, 1), Eigen::MatrixXf::Zero(c.context_frames, c.displacement_size));
}

Eigen::MatrixXf Generator::next(const ad::Matrix& z, const FrameControl& control) {
  const FlowConfig& c = flow_.config();
  const Eigen::Index rows = poses_.rows();
  if (z.rows() != rows || control.displacement.rows() != rows || control.styles.size() != size_t(rows) ||
      control.contents.size() != size_t(rows) ||
      (!control.content_strengths.empty() && control.content_strengths.size() != size_t(rows)))
    throw InputError("generation: the latents and controls do not have one row per sequence");
  if (!std::all_of(control.content_strengths.begin(), control.content_strengths.end(), usable_strength))
    throw InputError("generation: label strengths must be finite and above 0");
  const int tau = c.context_frames, pose = c.pose_size, disp = c.displacement_size;
  const ad::Matrix d = normalised(control.displacement, normalisation_, pose);
  condition_.middleCols(c.pose_column(0), tau * pose) = poses_;
  condition_.middleCols(c.displacement_column(0), tau * disp) = displacements_;
  condition_.middleCols(c.displacement_column(tau), disp) = d;
  condition_.rightCols(c.num_styles + c.num_contents).setZero();
  for (Eigen::Index r = 0; r < rows; ++r) {
    const Eigen::Index content = control.contents[size_t(r)];
    write_labels(condition_, r, c, control.styles[size_t(r)], content, strength_.style,
                 control.content_strengths.empty() ? strength_.content(content) : control.content_strengths[size_t(r)]);
  }
  const ad::Matrix x = flow_.inverse_next(z, condition_, control.styles, state_);
  // Slide the context by one frame.
  if (tau > 0) {
    poses_.leftCols((tau - 1) * pose) = poses_.rightCols((tau - 1) * pose).eval();
    poses_.rightCols(pose) = x;
    displacements_.leftCols((tau - 1) * disp) = displacements_.rightCols((tau - 1) * disp).eval();
    displacements_.rightCols(disp) = d;
  }
  return denormalised(x, normalisation_, 0);
}

ad::Matrix encode_clip(const Flow& flow, const Normalisation& normalisation, const Eigen::MatrixXf& poses,
                       const Eigen::MatrixXf& displacements, const std::vector<Eigen::Index>& styles,
                       const std::vector<Eigen::Index>& contents) {
  const FlowConfig& c = flow.config();
  const Eigen::Index frames = poses.rows();
  if (frames < 1 || displacements.rows() != frames || styles.size() != size_t(frames) ||
      contents.size() != size_t(frames))
    throw InputError("encoding: poses, displacements and labels need one row per frame");
  const int tau = c.context_frames, pose = c.pose_size, disp = c.displacement_size;
  const ad::Matrix x = normalised(poses, normalisation, 0);
  const ad::Matrix d = normalised(displacements, normalisation, pose);
  const ad::Matrix still = normalised(Eigen::MatrixXf::Zero(1, disp), normalisation, pose);
  ad::Matrix condition = ad::Matrix::Zero(frames, c.condition_size());
  for (Eigen::Index t = 0; t < frames; ++t) {
    for (int k = 0; k <= tau; ++k) {
      const Eigen::Index f = t - tau + k;
      if (k < tau) condition.row(t).segment(c.pose_column(k), pose) = x.row(std::max<Eigen::Index>(f, 0));
      condition.row(t).segment(c.displacement_column(k), disp) = f >= 0 ? d.row(f) : still.row(0);
    }
    write_labels(condition, t, c, styles[size_t(t)], contents[size_t(t)]);
  }
  ad::NoGradGuard no_grad;
  const FlowInput input{{1, static_cast<int>(frames)}, ad::constant(condition), styles};
  return flow.forward(ad::constant(x), input).z.value();
}

LatentProcess measure_latent_process(const Flow& flow, const Normalisation& normalisation, const Dataset& dataset,
                                     bool test) {
  const FlowConfig& c = flow.config();
  const int tau = c.context_frames;
  const ad::Matrix& means = flow.latent().means();
  // Sums of products at lags 0, 1 and 2 over each clip's frames: the biased estimator, whose
  // correlations are always a stationary process's.
  double sums[3] = {0, 0, 0};
  bool measured = false;
  for (const DatasetClip& clip : dataset.clips) {
    if (clip.test != test || clip.num_frames <= tau + 2) continue;
    const Eigen::MatrixXf poses = dataset.poses.middleRows(clip.first_frame, clip.num_frames).cast<float>();
    const Eigen::MatrixXf displacements =
        dataset.displacements.middleRows(clip.first_frame, clip.num_frames).cast<float>();
    const ad::Matrix z = encode_clip(flow, normalisation, poses, displacements,
                                     std::vector<Eigen::Index>(size_t(clip.num_frames), clip.style),
                                     std::vector<Eigen::Index>(size_t(clip.num_frames), clip.content));
    const Eigen::MatrixXd e = (z.bottomRows(clip.num_frames - tau).rowwise() - means.row(clip.style)).cast<double>();
    for (Eigen::Index t = 0; t < e.rows(); ++t)
      for (int k = 0; k <= 2 && k <= t; ++k) sums[k] += e.row(t).dot(e.row(t - k));
    measured = true;
  }
  if (!measured || !(sums[0] > 0))
    throw InputError(std::string("no ") + (test ? "test" : "training") +
                     " clip is long enough to measure the latent process (over " + std::to_string(tau + 2) +
                     " frames)");
  return LatentProcess::from_correlations(sums[1] / sums[0], sums[2] / sums[0]);
}

}  // namespace svr
