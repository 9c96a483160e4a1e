// A whole training run of flow-train: initialise or resume, step, evaluate, log and write
// checkpoints, then the final model file.
//
// Progress goes to `progress` (a line every log_every steps: step, loss terms, learning
// rate, frames/s, ETA); the log file gets one JSON object a line:
//   {"step", "train_nll", "test_nll" (when evaluated), "continuity", "foot_contact",
//    "bone_length", "loss",
//    "learning_rate", "frames_per_second", "wall_seconds"}
// Checkpoints are written atomically every checkpoint_every steps; resuming from one gives
// the same parameters as the run that was not interrupted. A run that diverges
// (DivergenceGuard) stops with an InputError, its log ending with {"step", "train_nll",
// "loss", "diverged": true, "wall_seconds"}; no checkpoint is written while its loss is above
// the guard's margin (also at the end of a run stopped early), so the last one kept is from
// before the divergence.
#pragma once

#include <functional>
#include <iosfwd>
#include <string>

#include "formats/model_file.h"
#include "model/training.h"

namespace svr {

struct SessionOptions {
  TrainOptions train;
  FlowConfig config;
  std::string preset = "default";
  std::string checkpoint;          // path; empty: no checkpoints
  int checkpoint_every = 200;
  std::string resume;              // a checkpoint to continue from
  // A model file (or checkpoint) whose flow and normalisation training starts from, with a
  // new optimiser and schedule (fine-tuning); the flow's architecture is the model's.
  std::string init;
  std::string log;                 // JSON-lines log path; empty: none
  int log_every = 20;
  int evaluate_every = 100;        // test NLL every this many steps
  int evaluate_windows = 128;      // test windows per evaluation (all at the end)
  double max_minutes = 0;          // > 0: stop early, with the model of the last step
  int stop_after = 0;              // > 0: stop after this many steps of this run
  double divergence_margin = 1000;  // DivergenceGuard's margin (nats a frame); 0: no guard
};

// `write_file(path, bytes)` writes atomically. Returns the trained model. With `init`, the
// dataset must have the model's labels (InputError otherwise); the flow is not initialised
// again, and the data are normalised by the model's statistics, not the dataset's.
LoadedModel train_model(const Dataset& dataset, const std::string& dataset_name, const SessionOptions& options,
                      std::ostream& progress, const std::function<void(const std::string&, const std::string&)>& write_file);

// The parts of a trained model that flow-train measures on its dataset rather than learns,
// measured again by this release's code (flow-train --remeasure): the gait cadence of a
// gait clock model and the latent process. The flow is kept as it is; training does not
// depend on either, so the model is the one this release would train. InputError when the
// dataset's labels are not the model's, or the model is a checkpoint.
void remeasure_model(LoadedModel& model, const Dataset& data, const std::string& where);

}  // namespace svr
