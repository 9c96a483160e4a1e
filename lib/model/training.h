// Training FlowSMM on a dataset (kinematics/dataset.h): loss = NLL + continuity_weight *
// L_con (paper eq. 17), Adam, data-parallel over threads.
//
// NLL is per modelled frame, in the normalised units of the dataset statistics (nats; it is
// often negative). L_con is |(x_t - x_{t-1}) - (x'_t - x'_{t-1})|, averaged over channels
// and consecutive pairs of real frames, where x' = f(z') with z' drawn from the frame's style
// component under the same teacher-forced context: averaging (not the paper's sum over 63
// channels) keeps the two terms of the same order, which the training log shows.
// With foot_contact_weight and bone_length_weight, two more terms (not in the paper):
// foot_contact_loss and bone_length_loss of the same x'.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "model/adam.h"
#include "model/batch.h"

namespace svr {

struct TrainOptions {
  int batch_size = 32;           // windows per step
  int window_length = 32;        // frames per window (tau of them context)
  int steps = 1000;
  float learning_rate = 5e-4f;   // at step 0, falling linearly to final_learning_rate
  float final_learning_rate = 5e-5f;
  // The linear step starts at its least-squares fit: a smaller rate keeps it near there.
  float linear_step_rate = 0.1f;
  // 24 in the paper, on L_con summed over the 63 channels (1,512 on the mean used here);
  // with the gait clock, 300 gives steadier steps than 100 (flow-train(1)).
  float continuity_weight = 300.0f;
  // Weight of the foot contact loss (below) per m/s of sliding of sampled feet where the
  // data's stand. 0: off (the paper's loss).
  float foot_contact_weight = 15.0f;
  // Weight of the bone length loss (below): the mean relative deviation of sampled bones
  // from the data's. 0: off (the paper's loss).
  float bone_length_weight = 0.0f;
  // In the linear step's fit, and in the steps when rollout (below) is 0. Without noise the
  // autoregression of the fitted model diverges from its own poses within a second of
  // generation; with it alone the model learns to damp its context, and generated legs
  // stop swinging. With rollout above 0 the dropout applies to the rolled-out contexts
  // instead (drop_contexts, model/batch.h), not to the linear step's fit: a row without
  // its context must be told by its gait clock and labels alone.
  ContextCorruption context{.dropout = 0.0f, .noise = 0.4f};
  // Above 0: each step's contexts come from the model itself. Every window is generated on
  // from its first tau real frames, frame by frame, each from the real frame's latent plus
  // Gaussian noise of this standard deviation, and the model learns the real frames under
  // those contexts: it meets its own drift in training and learns to steer it back.
  float rollout = 0.5f;
  // The share of windows rolled out free instead: each frame decoded from a latent drawn
  // from the window's style component as generation draws them (LatentSequence, model/
  // latent.h: kDefaultTemperature, consecutive latents correlated 0.85), so that the
  // contexts drift as generated ones do and the model learns the real frames, its labels
  // and gait clock, under them.
  float free_rollout = 0.0f;
  // The share of windows rolled out from a standstill instead of their first tau real
  // frames: the context starts as the mean pose, not moving (zero displacement, no gait
  // clock), and the model learns the window's real frames from it and from its own frames
  // after it. The data holds no start from rest; generation starts off from one at a path's
  // beginning and after every stop, and without it the style comes back only slowly.
  float rest_start = 0.0f;
  // Draw a training window of a content that has n training windows with probability
  // proportional to n^-content_balance: 0 draws every window alike (Xia's walks are 68% of
  // them, its runs 9%), 1 every content alike.
  float content_balance = 0.0f;
  // Above 0: each window's style label is dropped from its condition with this probability
  // (drop_styles, model/batch.h), after its rollout, so that generation's style strengths
  // above 1 extrapolate from a condition trained without the label, as classifier-free
  // guidance does. 0: the label is always given (the paper).
  float style_dropout = 0.0f;
  int threads = 2;
  std::uint64_t seed = 1;
};

struct StepLosses {
  double nll = 0;         // per frame
  double continuity = 0;  // L_con
  double foot_contact = 0;  // m/s
  double bone_length = 0;   // relative
  double loss = 0;        // nll + weights * (continuity, foot contact, bone length)
};

// The windows of the dataset's test (or training) clips that model at least one frame (longer
// than the context): what a Trainer evaluates (or trains) on.
std::vector<int> windows_of(const Dataset& dataset, bool test, int context_frames);

// The weight of each of these windows of the dataset (indices into Dataset::windows) when
// windows are drawn by content balance (TrainOptions::content_balance): n^-balance, n the
// number of these windows of its content.
std::vector<double> content_weights(const Dataset& dataset, const std::vector<int>& windows, double balance);

// Mean NLL per modelled frame over the given windows, each cut or padded to window_length,
// without gradients: the test NLL of the training log.
double mean_negative_log_likelihood(const Flow& flow, const Dataset& dataset, const Normalisation& normalisation,
                                    const std::vector<int>& windows, int window_length);

// L_con of a batch as training computes it (above): z' drawn at temperature 1 from each row's
// style component with a generator seeded by noise_seed, decoded under the batch's
// (teacher-forced) context. 1 x 1; an undefined Var when the batch has no consecutive pair of
// real frames. Differentiable unless grad mode is off.
ad::Var continuity_loss(const Flow& flow, const Batch& batch, std::uint64_t noise_seed);

// x' of the continuity loss: z' drawn at temperature 1 from each row's style component with a
// generator seeded by noise_seed, decoded under the batch's context (normalised poses).
ad::Var sampled_poses(const Flow& flow, const Batch& batch, std::uint64_t noise_seed);
// L_con of the batch for these sampled poses x'.
ad::Var continuity_of(const Batch& batch, const ad::Var& sampled);
// The foot contact loss of sampled poses x' (rows x pose size, normalised): for each foot
// joint (skeleton21::kFootJoints) and each pair of consecutive real frames at both of which
// the data has it in contact (Batch::contacts), its world-space step from the first frame to
// the second in x' (the displacement of the second frame moves and turns its root frame;
// core/conventions.h), its length on the floor times fps: m/s, averaged over those pairs
// (a length under 0.1 mm a frame is smoothed, so that the gradient is defined). x' is a
// sample, so the loss asks sampled motion to keep standing feet still. 1 x 1; undefined when
// the batch has no such pair.
ad::Var foot_contact_loss(const FlowConfig& config, const Batch& batch, const Normalisation& normalisation,
                          const ad::Var& sampled, double fps);

// The bone length loss of sampled poses x' (rows x pose size, normalised, the 21 joints of
// skeleton21): for each of the 20 bones and each real frame, |length in x' - length in the
// data| / length in the data, in metres (a length under 0.1 mm is smoothed, so that the
// gradient is defined), averaged over bones and real frames. The flow models joint
// positions, not bones: the loss asks sampled poses to keep the skeleton. 1 x 1; undefined
// when the batch has no real frame.
ad::Var bone_length_loss(const Batch& batch, const Normalisation& normalisation, const ad::Var& sampled);

// The batch's contexts replaced by the model's own continuation of each window (see
// TrainOptions::rollout): latents of the real frames plus noise of standard deviation
// `noise`, drawn with a generator seeded by noise_seed; or, for a window drawn with
// probability free_share, latents drawn from its style's component (TrainOptions::
// free_rollout). A window drawn with probability rest_share (by a generator seeded by
// noise_seed + 2) starts from a standstill instead of its real first frames (TrainOptions::
// rest_start): those context frames become the mean pose with zero displacement and no
// clock, in the rollout and in the rows' conditions. The batch's rows are whole windows
// from their first modelled frame (make_batch), its context clean.
void roll_out_contexts(const Flow& flow, const Normalisation& normalisation, Batch& batch, float noise,
                       std::uint64_t noise_seed, float free_share = 0.0f, float rest_share = 0.0f);
// The share of windows rolled out free at a step (TrainOptions::free_rollout): 0 until a
// quarter of the steps, growing linearly to free_rollout at half of them, then constant.
// Free rollouts of an untrained model run away (from the first steps, the loss diverges
// within 400).
float free_rollout_share(const TrainOptions& options, int step);

// Tells a diverging run from a noisy one: it has diverged once its training loss has stayed
// more than `margin` above the lowest loss seen so far for `patience` consecutive steps.
// Healthy runs of the default recipe come at most 84 above their best (the default model's
// and the ablations' logs), nearly all of it in the first 200 steps; the two runs of this
// recipe that diverged (the Gaussian latents) went 10^5 above theirs within 40 steps.
class DivergenceGuard {
 public:
  explicit DivergenceGuard(double margin, int patience = 20) : margin_(margin), patience_(patience) {}
  // A resumed run's guard: the best loss before its checkpoint.
  void restore(double best) { best_ = best; }
  // Records a step's loss (a margin of 0 or less never calls it diverged). True once diverged.
  bool update(double loss);
  // Whether the last loss recorded was more than the margin above the best.
  bool above() const { return above_ > 0; }
  double best() const { return best_; }
  int patience() const { return patience_; }

 private:
  double margin_;
  int patience_;
  double best_ = INFINITY;
  int above_ = 0;  // consecutive steps above best + margin
};

class Trainer {
 public:
  Trainer(Flow& flow, const Dataset& dataset, const TrainOptions& options);

  // Data-dependent initialisation on a batch holding every style of the training set.
  void initialize();
  // One optimisation step; throws InputError when the loss is not finite.
  StepLosses step();
  int steps_done() const { return step_; }
  float learning_rate() const;
  // Mean NLL per frame over the test windows (or the training ones when train = true).
  double evaluate_nll(bool train, int max_windows = -1) const;

  // Checkpoint state beyond the parameters: the optimiser's and the sampler's.
  ad::Adam& optimizer() { return optimizer_; }
  std::string sampler_state() const;
  void restore(int steps_done, const std::string& sampler_state);

 private:
  // The losses of one batch; with `gradients`, also d(gradient_scale * loss)/d parameters.
  StepLosses losses(const Batch& batch, std::uint64_t noise_seed, ad::GradientBuffer* gradients,
                    float gradient_scale = 1.0f) const;
  std::vector<int> next_windows();

  Flow& flow_;
  const Dataset& dataset_;
  TrainOptions options_;
  Normalisation normalisation_;
  std::vector<int> train_windows_, test_windows_;
  // Draws an index into train_windows_ by content_balance; none: every window alike.
  std::optional<std::discrete_distribution<size_t>> weighted_pick_;
  ad::Adam optimizer_;
  std::mt19937_64 sampler_;
  int step_ = 0;
};

}  // namespace svr
