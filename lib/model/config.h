// FlowSMM hyper-parameters: everything that fixes the architecture, recorded in the model
// file (formats/model_file.h) so that a model is rebuilt exactly as it was trained.
//
// The model (after Ji et al., StyleVR, TVCG 2023): a conditional normalizing flow from the
// normalised pose x_t (63 values, the 21 joints' root-local positions) to a latent z_t of
// the same size, conditioned on the context c_t = (x_{t-tau..t-1}, d_{t-tau..t}, style_t,
// content_t). Data to latent:
//
//   linear step        y = (x - A c - a) M, M upper triangular: the linear-Gaussian
//                      autoregressive model, fitted in closed form at initialisation, so
//                      the flow starts from that baseline (not in the paper)
//   K times:
//     actnorm          y = (x + b[s]) * exp(l[s]), one (b, l) per style class s (or per
//                      (style, content) pair)
//     1x1 linear       y = x W, W = P L U (Glow's LU form)
//     affine coupling  hi' = (hi + shift) * exp(scale_bound * tanh(raw / scale_bound)),
//                      (shift, raw) from a transformer over the frames' tokens
//                      [lo_t, context code_t] with causal local attention (frame t sees
//                      t-tau..t) and a learned relative position bias per head
//   latent             Student's t (nu), one component per style at a seeded mean mu_s;
//                      or the ablations: Gaussian mixture, single Gaussian (MoGlow-like)
//
// The context code is a shared encoder gelu(c W + w) computed once per frame. The
// coupling's scale is bounded in both directions (the predecessors' sigmoid(raw + 2) only
// contracts), so the inverse divides by at least exp(-scale_bound).
#pragma once

#include <cstdint>
#include <string>

namespace svr {

enum class LatentKind { student_t_mixture, gaussian_mixture, gaussian };

struct FlowConfig {
  int pose_size = 63;
  // Control values per frame: the displacement (dx, dz, dyaw), then with gait_clock the
  // features of the frame's gait clock (kinematics/gait_clock.h, kClockFeatures values):
  // 11 with it, 3 without.
  int displacement_size = 3;
  bool gait_clock = false;
  int num_styles = 1;
  int num_contents = 1;
  int context_frames = 10;     // tau
  int num_steps = 8;           // K
  int context_width = 128;     // width of the shared context code
  int model_width = 64;        // transformer width (divisible by num_heads)
  int num_heads = 8;
  int num_layers = 2;
  int feedforward_width = 128;
  float scale_bound = 2.0f;    // |log scale| of a coupling stays below this
  LatentKind latent = LatentKind::student_t_mixture;
  float degrees_of_freedom = 50.0f;  // nu of the Student's t components
  bool multi_actnorm = true;   // false: one actnorm for every style (ablation)
  // With multi_actnorm: one actnorm per (style, content) pair, the content read from the
  // frame's content one-hot, instead of one per style.
  bool content_actnorm = false;
  bool local_attention = true; // false: causal attention over the whole window (ablation)
  bool linear_step = true;
  std::uint64_t seed = 1;      // initialisation and latent means

  int lower_size() const { return pose_size / 2; }         // 31: the half a coupling keeps
  int upper_size() const { return pose_size - lower_size(); }  // 32: the half it transforms
  int head_width() const { return model_width / num_heads; }
  // Context values per frame: tau poses, tau + 1 displacements, style and content one-hots.
  // Their columns: pose x_{t-tau+k} (k < tau), then displacement d_{t-tau+k} (k <= tau),
  // then the one-hots.
  int condition_size() const { return content_column(num_contents); }
  int pose_column(int k) const { return k * pose_size; }
  int displacement_column(int k) const { return context_frames * pose_size + k * displacement_size; }
  int style_column(int s) const { return displacement_column(context_frames + 1) + s; }
  int content_column(int c) const { return style_column(num_styles) + c; }
  // Classes of the actnorms: one, one per style, or one per (style, content) pair.
  int actnorm_classes() const { return multi_actnorm ? num_styles * (content_actnorm ? num_contents : 1) : 1; }
  // Throws UsageError when the sizes do not fit together.
  void validate() const;
};

// Named presets: "default" (fits the training budget on two cores) and "paper" (K = 16,
// tau = 10, 2 layers of 8 heads, as in the paper).
FlowConfig preset(const std::string& name);

const char* latent_name(LatentKind kind);
LatentKind latent_from_name(const std::string& name);  // UsageError when unknown

}  // namespace svr
