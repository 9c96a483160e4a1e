// The model file: a FlowSMM model (lib/model) as a numpy archive (NPZ), version 1.
// Self-describing; np.load reads it.
//   format "stylevr-model" (str), version (int32)
//   config (str): JSON of every hyper-parameter (model/config.h), the preset's name
//   style_names, content_names (str): the labels, in the index order of the model
//   normalisation_mean, normalisation_std (float32, 63 + displacement_size): the dataset
//     statistics (pose channels, then dx, dz, dyaw) that the model's inputs are normalised
//     by; for a gait clock model, then 0 and 1 for each of the clock's features (left as
//     they are)
//   latent_means (float32, styles x 63): the fixed means of the latent components
//   training (str): JSON of the training data summary, options, steps and losses
//   start_labels (int32, N x 2), start_poses (float32, N x tau*63), start_displacements
//     (float32, N x tau*3): optional; per (style, content) index pair, the first tau
//     root-local poses (metres) and displacements of a training clip, frames in order,
//     where generation starts (kinematics/dataset.h, start_contexts); a gait clock model's
//     displacements are tau x 11, each with its frame's clock features
//   gait_rate, gait_speed (float32, styles x contents): a gait clock model's cadence of
//     each (style, content) in the training clips (kinematics/gait_clock.h,
//     measure_cadence), rad per frame and m/s; 0 where none was measured
//   latent_process (float64, 1 or 2): optional; the coefficients of the autoregression that
//     generation draws consecutive latents from (model/latent.h, LatentProcess), measured
//     on the training clips by flow-train; absent: independent draws
//   param/<name> (float32, rows x cols): each tensor by canonical name
// A checkpoint is a model file with the trainer's state as well:
//   adam/step (int32), adam/first/<name>, adam/second/<name> (float32), sampler (str),
//   guard/best (float64): the divergence guard's best loss so far (optional; absent: none)
// Loading checks every tensor's presence and shape, and says which one is wrong.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "kinematics/gait_clock.h"
#include "model/batch.h"
#include "model/flow.h"

namespace svr {

// What a model file says besides the tensors.
struct ModelInfo {
  std::string preset;
  std::vector<std::string> style_names;
  std::vector<std::string> content_names;
  Normalisation normalisation;
  nlohmann::ordered_json training = nlohmann::ordered_json::object();
  std::vector<StartContext> starts;  // empty: generation starts from the mean pose
  GaitCadence cadence;  // of a gait clock model (FlowConfig::gait_clock); else empty
  LatentProcess latent_process;  // of consecutive latents in generation; empty: independent
};

// A checkpoint's trainer state: the optimiser's moments in parameter order, its step, and
// the window sampler's state.
struct TrainerState {
  int adam_step = 0;
  std::vector<ad::Matrix> adam_first, adam_second;
  std::string sampler;
  double guard_best = INFINITY;  // the divergence guard's best loss so far
};

struct LoadedModel {
  ModelInfo info;
  std::unique_ptr<Flow> flow;
  std::optional<TrainerState> trainer_state;
};

namespace model_file {

inline constexpr int kVersion = 1;
inline constexpr std::string_view kFormatName = "stylevr-model";

std::string encode(const ModelInfo& info, const Flow& flow, const TrainerState* trainer_state = nullptr);
LoadedModel decode(std::string_view bytes, const std::string& where);

nlohmann::ordered_json config_to_json(const FlowConfig& config);
FlowConfig config_from_json(const nlohmann::ordered_json& json, const std::string& where);

}  // namespace model_file
}  // namespace svr
