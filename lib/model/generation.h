// Running a trained flow: autoregressive generation (paper eq. 15) and the encoding half of
// style transfer (eq. 13). Poses here are root-local (kinematics/root_frame.h), 63 values
// in metres; displacements (dx, dz, dyaw) in metres and radians; the flow sees both
// normalised by the model's statistics.
#pragma once

#include <vector>

#include "model/batch.h"

namespace svr {

// One frame of a batch of sequences: a row each.
struct FrameControl {
  Eigen::MatrixXf displacement;      // rows x 3: d_t of this frame
  std::vector<Eigen::Index> styles;  // the model's label indices
  std::vector<Eigen::Index> contents;
  // The value of each row's content one-hot, instead of the generator's LabelStrength;
  // empty: the generator's.
  std::vector<float> content_strengths = {};
};

// How strongly generation is told each frame's labels: the values it writes in the style and
// content one-hots of the flow's condition, where training always writes 1. Above 1 the
// condition goes on past the label's, along the line from no label (zeros) through it, as
// classifier-free guidance extrapolates; 1 is the model as trained. Encoding (encode_clip)
// always writes 1. Set by name: synthesis/label_strengths.h, LabelStrengths.
struct LabelStrength {
  float style = 1.0f;
  std::vector<float> contents;  // by the model's content index; empty: 1 for every content
  float content(Eigen::Index index) const { return contents.empty() ? 1.0f : contents[size_t(index)]; }
};

// Frame-by-frame generation of several sequences at once (they share the matrix products):
// each new pose is the inverse flow of its latent under the context of the poses generated
// before it and the displacements up to its own. The context starts as tau mean poses
// standing still (zero displacements), or as given real poses (start()); callers generate
// a few frames first and drop them for a settled start. Cost and memory per frame do not
// grow with the frame count.
class Generator {
 public:
  Generator(const Flow& flow, const Normalisation& normalisation, int sequences, LabelStrength strength = {});

  int sequences() const { return static_cast<int>(poses_.rows()); }
  // Before the first frame: the context of one sequence, the last tau poses (tau x 63) and
  // displacements (tau x 3) before its first frame.
  void start(int sequence, const Eigen::MatrixXf& poses, const Eigen::MatrixXf& displacements);
  // Before the first frame: the context encode_clip gives a clip's first frame, the pose
  // (1 x 63) repeated tau times, standing still.
  void start_standing(int sequence, const Eigen::RowVectorXf& pose);
  // The next pose of every sequence (rows x 63) from its latent (rows x 63).
  Eigen::MatrixXf next(const ad::Matrix& z, const FrameControl& control);

 private:
  const Flow& flow_;
  Normalisation normalisation_;
  LabelStrength strength_;
  ad::Matrix poses_;          // rows x tau*63: the last tau poses, normalised, oldest first
  ad::Matrix displacements_;  // rows x tau*3: the last tau displacements, normalised
  ad::Matrix condition_;      // rows x condition_size: the workspace of next()
  Flow::GenerationState state_;
};

// The latent of every frame of one clip under its own context (teacher forcing): frames x
// 63. The first tau frames see a context padded with the clip's first pose standing still.
ad::Matrix encode_clip(const Flow& flow, const Normalisation& normalisation, const Eigen::MatrixXf& poses,
                       const Eigen::MatrixXf& displacements, const std::vector<Eigen::Index>& styles,
                       const std::vector<Eigen::Index>& contents);

// The latent process of real motion under the flow (model/latent.h): the latents of the
// dataset's training clips (test clips with `test`), augmented copies included, each clip
// encoded under its own context (encode_clip) without its first tau frames; their
// deviations from their style's mean, pooled over channels and clips, give the
// correlations at lags 1 and 2 (the biased estimator: sums of products over the sum of
// squares, so that they are always a stationary process's), and the process is the AR(2)
// of those. `dataset` holds the model's control (control_dataset). InputError when no clip
// is longer than tau + 2 frames.
LatentProcess measure_latent_process(const Flow& flow, const Normalisation& normalisation, const Dataset& dataset,
                                     bool test = false);

}  // namespace svr
