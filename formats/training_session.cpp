#include "formats/training_session.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <optional>
#include <ostream>
#include <sstream>

#include "core/error.h"
#include "model/generation.h"

namespace svr {

namespace {

using Clock = std::chrono::steady_clock;
using Json = nlohmann::ordered_json;

std::string read_file(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open the " + what, path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// InputError unless the model (or checkpoint) at `where` has the dataset's labels.
void require_labels(const ModelInfo& info, const Dataset& data, const std::string& where) {
  if (info.style_names != data.style_names || info.content_names != data.content_names)
    throw InputError("was trained on other labels than this dataset's", where);
}

// A resumed run's log: the lines of the interrupted run up to the checkpoint's step (those
// after it are redone), so that the log reads as the uninterrupted run's. `wall_seconds`
// becomes the last kept line's wall time, from which the resumed run counts on. A line that
// does not parse (cut off by the interruption) ends what is kept.
std::string log_up_to(const std::string& path, int step, double& wall_seconds) {
  std::ifstream in(path);
  std::string kept, line;
  while (std::getline(in, line)) {
    const Json entry = Json::parse(line, nullptr, false);
    if (entry.is_discarded() || !entry.is_object() || !entry.contains("step") || !entry["step"].is_number()) break;
    if (entry["step"].get<int>() > step) break;
    if (entry.contains("wall_seconds") && entry["wall_seconds"].is_number())
      wall_seconds = entry["wall_seconds"].get<double>();
    kept += line + "\n";
  }
  return kept;
}

}  // namespace

LoadedModel train_model(const Dataset& data, const std::string& dataset_name, const SessionOptions& options,
                        std::ostream& progress,
                        const std::function<void(const std::string&, const std::string&)>& write_file) {
  LoadedModel model;
  std::optional<TrainerState> resumed;
  if (!options.resume.empty()) {
    model = model_file::decode(read_file(options.resume, "checkpoint"), options.resume);
    if (!model.trainer_state) throw InputError("is a model file, not a checkpoint", options.resume);
    require_labels(model.info, data, options.resume);
    resumed = std::move(model.trainer_state);
  } else if (!options.init.empty()) {
    model = model_file::decode(read_file(options.init, "model"), options.init);
    require_labels(model.info, data, options.init);
    model.trainer_state.reset();
  } else {
    FlowConfig config = options.config;
    config.num_styles = static_cast<int>(data.style_names.size());
    config.num_contents = static_cast<int>(data.content_names.size());
    model.flow = std::make_unique<Flow>(config);
  }
  // The model a fine-tuning run started from, kept through its checkpoints.
  const std::string init = resumed ? model.info.training.value("init", std::string()) : options.init;
  Dataset dataset = control_dataset(data, model.flow->config());
  if (!init.empty()) {
    // The flow has learnt the normalised units of its first training: the new data are seen in them.
    dataset.mean = model.info.normalisation.mean.cast<double>();
    dataset.std = model.info.normalisation.std.cast<double>();
  }
  if (!resumed) {
    if (init.empty()) model.info.preset = options.preset;
    model.info.style_names = dataset.style_names;
    model.info.content_names = dataset.content_names;
    model.info.normalisation = normalisation_of(dataset);
    if (model.flow->config().gait_clock)
      model.info.cadence = measure_cadence(data);
  }
  Trainer trainer(*model.flow, dataset, options.train);
  if (resumed) {
    trainer.optimizer().load_state({resumed->adam_step, resumed->adam_first, resumed->adam_second});
    trainer.restore(resumed->adam_step, resumed->sampler);
    progress << "flow-train: resuming at step " << resumed->adam_step << "\n";
  } else if (init.empty()) {
    trainer.initialize();
  }
  std::ofstream log;
  double earlier_seconds = 0;  // of the interrupted run, when resuming
  if (!options.log.empty()) {
    const std::string kept = resumed ? log_up_to(options.log, resumed->adam_step, earlier_seconds) : std::string();
    log.open(options.log, std::ios::trunc);
    if (!log) throw InputError("cannot write the training log", options.log);
    log << kept;
  }
  const int rows_per_step =
      options.train.batch_size * (options.train.window_length - model.flow->config().context_frames);
  const auto start = Clock::now();
  auto seconds = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  auto record = [&] {
    model.info.training = {{"dataset", dataset_name},
                           {"steps", trainer.steps_done()},
                           {"batch_size", options.train.batch_size},
                           {"window_length", options.train.window_length},
                           {"learning_rate", options.train.learning_rate},
                           {"final_learning_rate", options.train.final_learning_rate},
                           {"continuity_weight", options.train.continuity_weight},
                           {"foot_contact_weight", options.train.foot_contact_weight},
                           {"bone_length_weight", options.train.bone_length_weight},
                           {"content_balance", options.train.content_balance},
                           {"context_dropout", options.train.context.dropout},
                           {"context_noise", options.train.context.noise},
                           {"rollout", options.train.rollout},
                           {"seed", options.train.seed},
                           {"windows", dataset.windows.size()}};
    if (options.train.rest_start > 0) model.info.training["rest_start"] = options.train.rest_start;
    if (options.train.style_dropout > 0) model.info.training["style_dropout"] = options.train.style_dropout;
    if (!init.empty()) model.info.training["init"] = init;
  };
  DivergenceGuard guard(options.divergence_margin);
  if (resumed) guard.restore(resumed->guard_best);
  auto checkpoint = [&] {
    record();
    const ad::AdamState& adam = trainer.optimizer().state();
    const TrainerState state{static_cast<int>(adam.step_count), adam.first_moments, adam.second_moments,
                             trainer.sampler_state(), guard.best()};
    write_file(options.checkpoint, model_file::encode(model.info, *model.flow, &state));
  };
  if (!resumed) {
    const double initial = trainer.evaluate_nll(false, options.evaluate_windows);
    progress << "flow-train: step 0 (initialised)  test nll " << initial << "\n";
    if (log) log << Json{{"step", 0}, {"test_nll", initial}, {"wall_seconds", seconds()}}.dump() << "\n";
  }
  int steps_this_run = 0;
  int checkpointed = resumed ? resumed->adam_step : -1;  // the step of the last checkpoint kept
  while (trainer.steps_done() < options.train.steps) {
    if (options.stop_after > 0 && steps_this_run >= options.stop_after) break;
    if (options.max_minutes > 0 && seconds() > options.max_minutes * 60) {
      progress << "flow-train: time budget of " << options.max_minutes << " min reached at step "
               << trainer.steps_done() << "\n";
      break;
    }
    const StepLosses losses = trainer.step();
    ++steps_this_run;
    const int step = trainer.steps_done();
    const bool evaluate = step % options.evaluate_every == 0 || step == options.train.steps;
    const double test_nll = evaluate ? trainer.evaluate_nll(false, options.evaluate_windows) : NAN;
    if (step % options.log_every == 0 || evaluate || step == 1) {
      const double rate = steps_this_run * rows_per_step / std::max(seconds(), 1e-9);
      const double eta = (options.train.steps - step) * seconds() / steps_this_run;
      char line[256];
      std::snprintf(line, sizeof line,
                    "flow-train: step %d/%d  nll %.3f  continuity %.4f  foot %.3f m/s  bones %.3f  loss %.3f  "
                    "lr %.2e  %.0f frames/s  ETA %.0f s",
                    step, options.train.steps, losses.nll, losses.continuity, losses.foot_contact,
                    losses.bone_length, losses.loss, trainer.learning_rate(), rate, eta);
      progress << line;
      if (evaluate) progress << "  test nll " << test_nll;
      progress << "\n" << std::flush;
      if (log) {
        Json entry = {{"step", step}, {"train_nll", losses.nll}};
        if (evaluate) entry["test_nll"] = test_nll;
        entry["continuity"] = losses.continuity;
        entry["foot_contact"] = losses.foot_contact;
        entry["bone_length"] = losses.bone_length;
        entry["loss"] = losses.loss;
        entry["learning_rate"] = trainer.learning_rate();
        entry["frames_per_second"] = rate;
        entry["wall_seconds"] = earlier_seconds + seconds();
        log << entry.dump() << "\n" << std::flush;
      }
    }
    if (guard.update(losses.loss)) {
      if (log)
        log << Json{{"step", step}, {"train_nll", losses.nll}, {"loss", losses.loss}, {"diverged", true},
                    {"wall_seconds", earlier_seconds + seconds()}}.dump()
            << "\n" << std::flush;
      std::ostringstream why;
      why << "training diverged at step " << step << ": its loss stayed more than " << options.divergence_margin
          << " above its best (" << guard.best() << ") for " << guard.patience() << " steps";
      if (checkpointed >= 0) why << "; the checkpoint of step " << checkpointed << " is kept";
      throw InputError(why.str());
    }
    if (!options.checkpoint.empty() && step % options.checkpoint_every == 0 && !guard.above()) {
      checkpoint();
      checkpointed = step;
    }
  }
  // A run stopped while its loss is above the guard's margin keeps the checkpoint from
  // before, as a diverging one does.
  if (!options.checkpoint.empty()) {
    if (!guard.above())
      checkpoint();
    else
      progress << "flow-train: the loss is more than " << options.divergence_margin << " above its best; the "
               << (checkpointed >= 0 ? "checkpoint of step " + std::to_string(checkpointed) + " is kept"
                                     : std::string("checkpoint is not written"))
               << "\n";
  }
  record();
  model.info.starts = start_contexts(dataset, model.flow->config().context_frames);
  model.info.training["final_test_nll"] = trainer.evaluate_nll(false);
  model.info.training["final_train_nll"] = trainer.evaluate_nll(true, 256);
  model.info.latent_process = measure_latent_process(*model.flow, model.info.normalisation, dataset);
  const auto [lag1, lag2] = model.info.latent_process.correlations();
  progress << "flow-train: latent process of the training clips: correlation " << lag1 << " at one frame, " << lag2
           << " at two\n";
  model.trainer_state.reset();
  return model;
}

void remeasure_model(LoadedModel& model, const Dataset& data, const std::string& where) {
  if (model.trainer_state) throw InputError("is a checkpoint; --remeasure takes a model file", where);
  require_labels(model.info, data, where);
  const Dataset dataset = control_dataset(data, model.flow->config());
  if (model.flow->config().gait_clock) model.info.cadence = measure_cadence(data);
  model.info.latent_process = measure_latent_process(*model.flow, model.info.normalisation, dataset);
}

}  // namespace svr
