#include "formats/training_session.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "formats/bvh_import.h"
#include "formats/synthetic_bvh.h"
#include "model/training.h"

namespace svr {
namespace {

Dataset synthetic_dataset() {
  std::vector<LabelledClip> clips;
  for (int i = 0; i < 6; ++i) {
    SyntheticGait gait;
    gait.num_frames = 120 + 20 * i;
    gait.spine_lean_degrees = 8.0 * i;
    gait.turn_degrees_per_second = 10.0 * (i - 2);
    ImportOptions options;
    options.style = i % 2 ? "old" : "proud";
    options.content = i % 3 ? "walk" : "run";
    clips.push_back({import_bvh(synthetic_gait(gait), "clip" + std::to_string(i) + ".bvh", options), i == 5});
  }
  DatasetOptions options;
  options.window = 16;
  return build_dataset(clips, options);
}

SessionOptions tiny_session(const std::string& folder, int steps) {
  SessionOptions s;
  s.config = preset("tiny");
  s.preset = "tiny";
  s.train.batch_size = 4;
  s.train.window_length = 16;
  s.train.steps = steps;
  s.train.threads = 2;
  s.checkpoint = folder + "/run.ckpt";
  s.checkpoint_every = 3;
  s.evaluate_every = 2;
  s.log_every = 1;
  s.log = folder + "/log.jsonl";
  return s;
}

// tiny_session in a folder of its own, without checkpoints or a log.
SessionOptions unlogged_session(const std::string& folder, int steps) {
  std::filesystem::create_directories(folder);
  SessionOptions s = tiny_session(folder, steps);
  s.checkpoint.clear();
  s.log.clear();
  return s;
}

void write(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

TEST(TrainingSession, ResumingGivesTheUninterruptedResult) {
  const std::string folder = testing::TempDir() + "/training_session";
  std::filesystem::create_directories(folder);
  const Dataset dataset = synthetic_dataset();
  std::ostringstream progress;
  // The run writes checkpoints at steps 3 and 6; keep the one of step 3 as if the run had
  // been stopped there.
  std::string step3;
  auto keep_first = [&](const std::string& path, const std::string& bytes) {
    if (step3.empty()) step3 = bytes;
    write(path, bytes);
  };
  const LoadedModel straight = train_model(dataset, "synthetic", tiny_session(folder, 6), progress, keep_first);
  write(folder + "/step3.ckpt", step3);
  // The interrupted run's log went on past its checkpoint, to a line cut off at step 5.
  std::vector<nlohmann::json> straight_log;
  {
    std::ifstream in(folder + "/log.jsonl");
    for (std::string line; std::getline(in, line);) straight_log.push_back(nlohmann::json::parse(line));
  }
  std::string interrupted;
  for (int i = 0; i <= 4; ++i) interrupted += straight_log[size_t(i)].dump() + "\n";
  write(folder + "/resumed.jsonl", interrupted + "{\"step\":5,\"train_n");
  SessionOptions rest = tiny_session(folder, 6);
  rest.resume = folder + "/step3.ckpt";
  rest.log = folder + "/resumed.jsonl";
  const LoadedModel resumed = train_model(dataset, "synthetic", rest, progress, write);
  const auto& a = straight.flow->parameters().all();
  const auto& b = resumed.flow->parameters().all();
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].second.value(), b[i].second.value()) << a[i].first;
  EXPECT_NE(progress.str().find("resuming at step 3"), std::string::npos);
  // The log: JSON lines, step 0 (the initialised model) and one a step.
  std::ifstream log(folder + "/log.jsonl");
  std::vector<int> steps;
  for (std::string line; std::getline(log, line);) steps.push_back(nlohmann::json::parse(line).at("step"));
  EXPECT_EQ(steps, (std::vector<int>{0, 1, 2, 3, 4, 5, 6}));
  // The resumed run's log reads as the uninterrupted one's: its steps once each, the same
  // losses, the wall time going on from the interrupted run's.
  std::ifstream resumed_log(folder + "/resumed.jsonl");
  std::vector<nlohmann::json> entries;
  for (std::string line; std::getline(resumed_log, line);) entries.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(entries.size(), straight_log.size());
  for (size_t i = 0; i < entries.size(); ++i) {
    EXPECT_EQ(entries[i].at("step"), straight_log[i].at("step"));
    if (i == 0) continue;
    EXPECT_EQ(entries[i].at("train_nll"), straight_log[i].at("train_nll")) << "step " << i;
    EXPECT_GE(entries[i].at("wall_seconds").get<double>(), entries[i - 1].at("wall_seconds").get<double>());
  }
}

TEST(TrainingSession, FineTuningStartsFromTheModelInItsUnits) {
  const std::string folder = testing::TempDir() + "/training_fine_tuning";
  const Dataset dataset = synthetic_dataset();
  std::ostringstream progress;
  const SessionOptions first = unlogged_session(folder, 3);
  const LoadedModel model = train_model(dataset, "synthetic", first, progress, write);
  write(folder + "/first.npz", model_file::encode(model.info, *model.flow));
  // Data of the same labels whose statistics differ (their means shifted).
  Dataset other = dataset;
  other.mean.array() += 0.1;
  SessionOptions tune = first;
  tune.init = folder + "/first.npz";
  tune.train.steps = 1;
  progress.str("");
  const LoadedModel tuned = train_model(other, "other", tune, progress, write);
  EXPECT_EQ(tuned.info.normalisation.mean, model.info.normalisation.mean);
  EXPECT_EQ(tuned.info.normalisation.std, model.info.normalisation.std);
  EXPECT_EQ(tuned.info.training.at("init"), tune.init);
  // Step 0 is the model as it was: its test NLL, not an initialised flow's.
  progress.str("");
  train_model(dataset, "synthetic", tune, progress, write);
  const double start = std::stod(progress.str().substr(progress.str().find("test nll ") + 9));
  EXPECT_NEAR(start, model.info.training["final_test_nll"].get<double>(), 1e-3);
  Dataset relabelled = dataset;
  relabelled.style_names[0] = "other";
  EXPECT_THROW(train_model(relabelled, "relabelled", tune, progress, write), InputError);
}

// The data-dependent start (identity couplings) does not depend on which frames attend to
// which, so the fit may take each row as a sequence of its own, as global attention needs
// (one sequence of the 40,000 rows would want their squares of attention weights).
TEST(Trainer, GlobalAttentionStartsWhereLocalAttentionDoes) {
  const Dataset dataset = synthetic_dataset();
  TrainOptions options;
  options.window_length = 16;
  std::vector<std::unique_ptr<Flow>> flows;
  for (const bool local : {true, false}) {
    FlowConfig config = preset("tiny");
    config.num_styles = static_cast<int>(dataset.style_names.size());
    config.num_contents = static_cast<int>(dataset.content_names.size());
    config.local_attention = local;
    flows.push_back(std::make_unique<Flow>(config));
    Trainer(*flows.back(), dataset, options).initialize();
  }
  const auto& a = flows[0]->parameters().all();
  const auto& b = flows[1]->parameters().all();
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].second.value(), b[i].second.value()) << a[i].first;
}

TEST(TrainingSession, TheFlowLearns) {
  // Without the linear step's closed-form start, training alone must lower the NLL.
  const Dataset dataset = synthetic_dataset();
  std::ostringstream progress;
  SessionOptions s = unlogged_session(testing::TempDir() + "/training_learns", 60);
  s.config.linear_step = false;
  s.train.learning_rate = 3e-3f;
  s.train.final_learning_rate = 1e-3f;
  const LoadedModel model = train_model(dataset, "synthetic", s, progress, write);
  const double before = std::stod(progress.str().substr(progress.str().find("test nll ") + 9));
  const double after = model.info.training["final_test_nll"];
  EXPECT_LT(after, before - 10.0) << progress.str();
}

}  // namespace
}  // namespace svr
