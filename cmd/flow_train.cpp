// flow-train: trains a FlowSMM model on a dataset file (bvh-import --dataset) and writes
// the model file. See flow-train(1).
#include <iostream>

#include "cmd/common/cli.h"
#include "cmd/common/output.h"
#include "core/error.h"
#include "formats/dataset_file.h"
#include "formats/training_session.h"
#include "kinematics/gait_clock.h"

int main(int argc, char** argv) {
  using namespace svr;
  cli::Tool tool("flow-train", "Train a FlowSMM model on a dataset file made by bvh-import --dataset.",
                 cli::Takes{.input = true, .output = true, .format = false, .seed = true});
  SessionOptions session;
  std::string latent = "student-t-mixture";
  bool single_actnorm = false, content_actnorm = false, global_attention = false, no_linear_step = false;
  bool no_gait_clock = false;
  CLI::App& app = tool.app;
  app.add_option("dataset", tool.options.input, "Dataset file (NPZ)")->excludes(app.get_option("--input"));
  app.add_option("--preset", session.preset, "Architecture: default, paper or tiny")
      ->check(CLI::IsMember({"default", "paper", "tiny"}))->capture_default_str();
  app.add_option("--latent", latent, "Latent: student-t-mixture, gaussian-mixture or gaussian")
      ->check(CLI::IsMember({"student-t-mixture", "gaussian-mixture", "gaussian"}))->capture_default_str();
  app.add_flag("--single-actnorm", single_actnorm, "One actnorm for all styles (ablation)");
  app.add_flag("--content-actnorm", content_actnorm, "One actnorm per style and content, not per style")
      ->excludes("--single-actnorm");
  app.add_flag("--global-attention", global_attention, "Attention over the whole window (ablation)");
  app.add_flag("--no-linear-step", no_linear_step, "Without the linear-Gaussian first step (ablation)");
  app.add_flag("--no-gait-clock", no_gait_clock,
               "Without the gait clock beside the displacements in the control (the models before it)");
  TrainOptions& train = session.train;
  app.add_option("--steps", train.steps, "Optimisation steps")->capture_default_str()->check(CLI::Range(1, 10000000));
  app.add_option("--batch-size", train.batch_size, "Windows per step")->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--window", train.window_length, "Frames per window, the first tau as context")
      ->capture_default_str()->check(CLI::Range(2, 100000));
  app.add_option("--learning-rate", train.learning_rate, "Learning rate at the first step")
      ->capture_default_str()->check(cli::positive_number(1));
  app.add_option("--final-learning-rate", train.final_learning_rate, "Learning rate at the last step (linear decay)")
      ->capture_default_str()->check(cli::positive_number(1));
  app.add_option("--continuity-weight", train.continuity_weight, "Weight of the continuity loss")
      ->capture_default_str()->check(cli::number_in(0, 1e6));
  app.add_option("--foot-contact-weight", train.foot_contact_weight,
                 "Weight of the foot contact loss: the sliding (m/s) of sampled feet where the data's stand; 0: off")
      ->capture_default_str()->check(cli::number_in(0, 1e6));
  app.add_option("--bone-length-weight", train.bone_length_weight,
                 "Weight of the bone length loss: the relative deviation of sampled bones from the data's; 0: off")
      ->capture_default_str()->check(cli::number_in(0, 1e6));
  app.add_option("--context-dropout", train.context.dropout, "Probability of replacing a training row's context poses by the mean pose (its rolled-out context with --rollout, else where --context-noise applies)")
      ->capture_default_str()->check(cli::number_in(0, 1));
  app.add_option("--context-noise", train.context.noise, "Largest standard deviation of the noise on the context poses of the rows the linear step is fitted to, and of every training row with --rollout 0 (normalised units; each row draws its own from 0 up to it)")
      ->capture_default_str()->check(cli::number_in(0, 10));
  app.add_option("--rollout", train.rollout, "Train under the model's own continuation of each window, its latents the real frames' plus noise of this standard deviation (0: the data's contexts)")
      ->capture_default_str()->check(cli::number_in(0, 10));
  app.add_option("--free-rollout", train.free_rollout,
                 "Share of the windows rolled out from latents drawn from their style's component, as generation draws them")
      ->capture_default_str()->check(cli::number_in(0, 1));
  app.add_option("--content-balance", train.content_balance,
                 "Draw a window of a content with n training windows in proportion to n^-B: 0 every window alike, 1 every content alike")
      ->capture_default_str()->check(cli::number_in(0, 1));
  app.add_option("--rest-start", train.rest_start,
                 "Share of the windows rolled out from a standstill (the mean pose, not moving) instead of their first "
                 "real frames, so that the model learns to start off in style")
      ->capture_default_str()->check(cli::number_in(0, 1));
  app.add_option("--style-dropout", train.style_dropout,
                 "Probability of dropping a window's style label from its condition, so that style strengths above 1 "
                 "extrapolate as classifier-free guidance does")
      ->capture_default_str()->check(cli::number_in(0, 1));
  app.add_option("--threads", train.threads, "Threads")->capture_default_str()->check(CLI::Range(1, 64));
  app.add_option("--checkpoint", session.checkpoint, "Checkpoint file, written atomically");
  app.add_option("--checkpoint-every", session.checkpoint_every, "Steps between checkpoints")
      ->capture_default_str()->check(CLI::Range(1, 10000000));
  app.add_option("--resume", session.resume, "Continue from this checkpoint");
  app.add_option("--init", session.init,
                 "Model file to fine-tune: its flow and normalisation to start from, with a new schedule")
      ->type_name("MODEL")
      ->excludes("--resume", "--preset", "--latent", "--single-actnorm", "--content-actnorm", "--global-attention",
                 "--no-linear-step", "--no-gait-clock");
  app.add_option("--log", session.log, "Training log, one JSON object a line");
  app.add_option("--evaluate-every", session.evaluate_every, "Steps between test NLL evaluations")
      ->capture_default_str()->check(CLI::Range(1, 10000000));
  app.add_option("--max-minutes", session.max_minutes, "Stop after this many minutes")
      ->check(cli::positive_number(1e6));
  app.add_option("--divergence-margin", session.divergence_margin,
                 "Stop with an error once the training loss has stayed this far above its best for 20 steps; 0: never")
      ->capture_default_str()->check(cli::number_in(0, 1e30));
  app.add_option("--stop-after", session.stop_after,
                 "Stop after this many steps of this run (the schedule still spans --steps); resume later")
      ->check(CLI::Range(1, 10000000));
  std::string remeasure;
  app.add_option("--remeasure", remeasure,
                 "Do not train: write MODEL again with its gait cadence and latent process measured on the "
                 "dataset by this release")
      ->type_name("MODEL")
      ->excludes(app.get_option("--resume"), app.get_option("--init"));

  return tool.run(argc, argv, [&] {
    cli::refuse_binary_terminal(tool.options.output);
    for (const std::string& path : {tool.options.output, session.checkpoint}) cli::check_writable(path);
    if (train.free_rollout > 0 && !(train.rollout > 0))
      throw UsageError("--free-rollout needs --rollout above 0: its windows are part of the rollouts");
    if (train.rest_start > 0 && !(train.rollout > 0))
      throw UsageError("--rest-start needs --rollout above 0: its windows are part of the rollouts");
    ad::keep_freed_memory();
    session.config = preset(session.preset);
    session.config.latent = latent_from_name(latent);
    session.config.multi_actnorm = !single_actnorm;
    session.config.content_actnorm = content_actnorm;
    session.config.local_attention = !global_attention;
    session.config.linear_step = !no_linear_step;
    session.config.gait_clock = !no_gait_clock;
    session.config.displacement_size = no_gait_clock ? 3 : 3 + kClockFeatures;
    session.config.seed = tool.options.seed;
    train.seed = tool.options.seed;
    const std::string where = tool.options.input == "-" ? "stdin" : tool.options.input;
    const Dataset dataset = dataset_file::decode(cli::read_input(tool.options.input), where);
    if (!remeasure.empty()) {
      LoadedModel model = model_file::decode(cli::read_input(remeasure), remeasure);
      remeasure_model(model, dataset, remeasure);
      tool.log("measured the gait cadence and the latent process of " + remeasure + " on " + where);
      cli::write_output(tool.options.output, model_file::encode(model.info, *model.flow), true);
      return;
    }
    std::ostream null_stream(nullptr);
    const LoadedModel model = train_model(dataset, where, session, tool.options.quiet ? null_stream : std::cerr,
                                          [](const std::string& path, const std::string& bytes) {
                                            cli::write_output(path, bytes, true);
                                          });
    tool.log("test NLL per frame " + model.info.training["final_test_nll"].dump() + ", train " +
             model.info.training["final_train_nll"].dump() + " (normalised units)");
    cli::write_output(tool.options.output, model_file::encode(model.info, *model.flow), true);
  });
}
