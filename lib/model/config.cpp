#include "model/config.h"

#include "core/error.h"
#include "kinematics/gait_clock.h"

namespace svr {

void FlowConfig::validate() const {
  auto check = [](bool ok, const std::string& what) {
    if (!ok) throw UsageError("model configuration: " + what);
  };
  check(pose_size >= 2 && displacement_size >= 0, "pose_size must be at least 2");
  check(!gait_clock || displacement_size == 3 + kClockFeatures,
        "a gait clock model's control has the 3 displacement values and the clock's " +
            std::to_string(kClockFeatures) + " per frame");
  check(num_styles >= 1 && num_contents >= 1, "there must be at least one style and one content");
  check(context_frames >= 1, "context_frames (tau) must be at least 1");
  check(num_steps >= 1 && num_layers >= 1, "num_steps and num_layers must be at least 1");
  check(num_heads >= 1 && model_width % num_heads == 0,
        "model_width " + std::to_string(model_width) + " is not divisible by num_heads " + std::to_string(num_heads));
  check(context_width >= 1 && feedforward_width >= 1, "widths must be positive");
  check(scale_bound > 0.0f, "scale_bound must be positive");
  check(degrees_of_freedom > 0.0f, "degrees_of_freedom must be positive");
}

FlowConfig preset(const std::string& name) {
  FlowConfig config;
  if (name == "default") return config;
  if (name == "paper") {
    config.num_steps = 16;
    config.model_width = 128;
    config.context_width = 256;
    config.feedforward_width = 256;
    return config;
  }
  if (name == "tiny") {  // for tests and fixtures
    config.num_steps = 2;
    config.model_width = 16;
    config.num_heads = 2;
    config.num_layers = 1;
    config.context_width = 16;
    config.feedforward_width = 16;
    return config;
  }
  throw UsageError("unknown preset '" + name + "'; the presets are default, paper and tiny");
}

const char* latent_name(LatentKind kind) {
  switch (kind) {
    case LatentKind::student_t_mixture: return "student-t-mixture";
    case LatentKind::gaussian_mixture: return "gaussian-mixture";
    case LatentKind::gaussian: return "gaussian";
  }
  return "";
}

LatentKind latent_from_name(const std::string& name) {
  for (LatentKind kind : {LatentKind::student_t_mixture, LatentKind::gaussian_mixture, LatentKind::gaussian})
    if (name == latent_name(kind)) return kind;
  throw UsageError("unknown latent '" + name + "'; expected student-t-mixture, gaussian-mixture or gaussian");
}

}  // namespace svr
