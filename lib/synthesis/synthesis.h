// The paper's two tasks over motion streams (core/motion.h) with a loaded model
// (formats/model_file.h): stylized generation along given displacements (eq. 15) and style
// transfer from one clip to another (eqs. 13-14). Both give the 21-joint world positions
// along the root trajectory, with the labels the model used, and foot contacts detected
// on the result (kinematics/contacts.h kGeneratedContacts).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "formats/model_file.h"
#include "model/generation.h"
#include "synthesis/label_strengths.h"

namespace svr {

// The model's index of each frame's label; throws InputError naming the unknown label and
// listing the model's. A non-empty `override_name` labels every frame with it.
std::vector<Eigen::Index> label_indices(const LabelTrack& track, const std::vector<std::string>& model_names,
                                        const std::string& kind, const std::string& override_name = {});

// The default cutoff of the low-pass filter on generated poses (flow-sample's --smooth,
// kinematics/low_pass.h): 8 Hz. The sampling noise of the flow shakes the motion at 8 to
// 15 Hz, where real walks and runs have little (examples/models/README.md).
inline constexpr double kDefaultSmoothingHz = 8.0;

struct SampleOptions {
  float temperature = kDefaultTemperature;  // spread of the latents around their style's mean
  LabelStrengths label_strength;  // of the labels (above)
  // Consecutive frames' latents follow the model's latent process (model/latent.h), or when
  // set an AR(1) of this correlation (0: independent draws, as in the paper).
  std::optional<float> latent_correlation;
  // Cutoff of the low-pass filter on the generated root-local poses, Hz (0: none). The
  // model's context is the unfiltered poses; the filter makes the output its radius late.
  double smoothing_hz = kDefaultSmoothingHz;
  std::uint64_t seed = 0;    // take k draws from its own generator, seeded by (seed, k)
  int takes = 1;             // varied motions for the same control, generated together
  // Each take's gait clock starts at its own phase, drawn from a generator of its own
  // seeded by (seed, k), instead of where the start context leaves it: takes of one
  // control step apart rather than together. Off by default: along controls that start at
  // speed the clock and the context then disagree, and runs are kept less often.
  bool out_of_step = false;
  std::string style;         // non-empty: this style on every frame
  // Frames generated before the first and dropped, with the first frame's control: they
  // take the context from the mean pose into the motion. -1: the model's tau.
  int warmup_frames = -1;
  // When set, each frame of each take is handed over as soon as the filter gives it out, as
  // a one-frame motion (fps, positions, root, displacements, labels; no skeleton or
  // contacts, which need the whole motion), and sample_motions keeps nothing and returns
  // no motion.
  std::function<void(int frame, int take, const Motion& motion)> on_frame;
};

// Stylized generation (eq. 15): z_t from the style's latent component, decoded frame by
// frame, the output low-passed (SampleOptions::smoothing_hz). The control needs fps (the
// model's), displacements, style and content labels; a root trajectory, when present,
// places the motion (else it starts at the origin facing +z). One motion per take.
std::vector<Motion> sample_motions(const LoadedModel& model, const Motion& control, const SampleOptions& options);

// Style transfer (eqs. 13-14): the style clip's latents, encoded under its own context and
// labels, decoded frame by frame along the content clip's displacements with the style
// clip's style label and the content clip's content label. Frame t takes the style clip's
// latent of frame t modulo its length: a shorter style clip repeats from its start. Both
// clips need fps (the model's), positions, root and labels; the result has the content
// clip's length and root trajectory. Decoding starts from the content clip's first pose,
// standing, the context that encoding gives a clip's first frame: a clip restyled with
// itself comes back as it was (with smoothing_hz 0; low-passed as sample_motions' output
// otherwise, its start mirrored).
Motion transfer_style(const LoadedModel& model, const Motion& content, const Motion& style,
                      double smoothing_hz = kDefaultSmoothingHz);

}  // namespace svr
