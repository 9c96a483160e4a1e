#include "formats/model_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <random>

#include "core/error.h"
#include "formats/npz.h"

namespace svr {
namespace {

ModelInfo info_for(const FlowConfig& config) {
  ModelInfo info;
  info.preset = "tiny";
  for (int s = 0; s < config.num_styles; ++s) info.style_names.push_back("style" + std::to_string(s));
  for (int c = 0; c < config.num_contents; ++c) info.content_names.push_back("content" + std::to_string(c));
  info.normalisation = {Eigen::VectorXf::Constant(kNumChannels, 0.5f), Eigen::VectorXf::Constant(kNumChannels, 2.0f)};
  info.training = {{"steps", 3}};
  return info;
}

FlowConfig tiny() {
  FlowConfig config = preset("tiny");
  config.num_styles = 3;
  config.num_contents = 2;
  return config;
}

std::string error_of(std::string_view bytes) {
  try {
    model_file::decode(bytes, "m.npz");
  } catch (const InputError& e) {
    return e.message();
  }
  return "no error";
}

TEST(ModelFile, RoundTripKeepsEveryTensorAndTheConfiguration) {
  FlowConfig config = tiny();
  config.latent = LatentKind::gaussian_mixture;
  config.multi_actnorm = false;
  Flow flow(config);
  for (const auto& [name, var] : flow.parameters().all()) var.mutable_value().setRandom();
  const std::string bytes = model_file::encode(info_for(config), flow);
  const LoadedModel back = model_file::decode(bytes, "m.npz");
  EXPECT_EQ(model_file::config_to_json(back.flow->config()), model_file::config_to_json(config));
  EXPECT_EQ(back.info.style_names, info_for(config).style_names);
  EXPECT_EQ(back.info.normalisation.std, info_for(config).normalisation.std);
  EXPECT_EQ(back.flow->latent().means(), flow.latent().means());
  ASSERT_EQ(back.flow->parameters().all().size(), flow.parameters().all().size());
  for (size_t i = 0; i < flow.parameters().all().size(); ++i)
    EXPECT_EQ(back.flow->parameters().all()[i].second.value(), flow.parameters().all()[i].second.value());
  EXPECT_FALSE(back.trainer_state);
  EXPECT_EQ(model_file::encode(back.info, *back.flow), bytes);
}

TEST(ModelFile, KeepsContentActnormAndReadsAFileWithoutItAsPerStyle) {
  FlowConfig config = tiny();
  config.content_actnorm = true;
  const Flow flow(config);
  const LoadedModel back = model_file::decode(model_file::encode(info_for(config), flow), "m.npz");
  EXPECT_TRUE(back.flow->config().content_actnorm);
  nlohmann::ordered_json older = model_file::config_to_json(tiny());
  older.erase("content_actnorm");
  EXPECT_FALSE(model_file::config_from_json(older, "m.npz").content_actnorm);
}

TEST(ModelFile, ACheckpointKeepsTheTrainersStateAndTheGuardsBest) {
  const FlowConfig config = tiny();
  Flow flow(config);
  TrainerState state;
  state.adam_step = 7;
  for (const auto& [name, var] : flow.parameters().all()) {
    state.adam_first.push_back(ad::Matrix::Constant(var.rows(), var.cols(), 0.5f));
    state.adam_second.push_back(ad::Matrix::Constant(var.rows(), var.cols(), 0.25f));
  }
  state.sampler = "12345";
  state.guard_best = -377.25;
  const LoadedModel back = model_file::decode(model_file::encode(info_for(config), flow, &state), "c.npz");
  ASSERT_TRUE(back.trainer_state);
  EXPECT_EQ(back.trainer_state->adam_step, 7);
  EXPECT_EQ(back.trainer_state->adam_first, state.adam_first);
  EXPECT_EQ(back.trainer_state->sampler, "12345");
  EXPECT_EQ(back.trainer_state->guard_best, -377.25);
  // No best yet (a guard that has seen no step, or an older checkpoint): none is stored.
  state.guard_best = INFINITY;
  const LoadedModel fresh = model_file::decode(model_file::encode(info_for(config), flow, &state), "c.npz");
  EXPECT_EQ(fresh.trainer_state->guard_best, INFINITY);
  // A best that is not a finite number is named.
  state.guard_best = 1.0;
  npz::Entries entries = npz::decode(model_file::encode(info_for(config), flow, &state), "c.npz");
  for (auto& [name, array] : entries)
    if (name == "guard/best") {
      const double nan = NAN;
      array = npy::Array::from_float64(&nan, {});
    }
  try {
    model_file::decode(npz::encode(entries), "c.npz");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "c.npz: guard/best");
  }
}

TEST(ModelFile, AGaitClockModelKeepsItsCadence) {
  FlowConfig config = tiny();
  config.gait_clock = true;
  config.displacement_size = 3 + kClockFeatures;
  Flow flow(config);
  ModelInfo info = info_for(config);
  info.normalisation = {Eigen::VectorXf::Constant(63 + config.displacement_size, 0.5f),
                        Eigen::VectorXf::Constant(63 + config.displacement_size, 2.0f)};
  info.cadence.rate = Eigen::MatrixXd::Constant(3, 2, 0.15);
  info.cadence.speed = Eigen::MatrixXd::Constant(3, 2, 1.25);
  const std::string bytes = model_file::encode(info, flow);
  const LoadedModel back = model_file::decode(bytes, "m.npz");
  EXPECT_TRUE(back.flow->config().gait_clock);
  EXPECT_NEAR((back.info.cadence.rate.array() - 0.15).abs().maxCoeff(), 0.0, 1e-7);
  EXPECT_NEAR((back.info.cadence.speed.array() - 1.25).abs().maxCoeff(), 0.0, 1e-7);
  // A negative rate is refused, by name.
  npz::Entries entries = npz::decode(bytes, "m.npz");
  for (auto& [name, array] : entries)
    if (name == "gait_rate") {
      const ad::Matrix wrong = ad::Matrix::Constant(3, 2, -1.0f);
      array = npy::Array::from_float32(wrong.data(), {3, 2});
    }
  EXPECT_NE(error_of(npz::encode(entries)).find("gait_rate"), std::string::npos);
  // Without the clock the config says so: the models before it load as they were.
  EXPECT_FALSE(model_file::decode(model_file::encode(info_for(tiny()), Flow(tiny())), "m.npz").flow->config().gait_clock);
}

TEST(ModelFile, KeepsTheLatentProcess) {
  const FlowConfig config = tiny();
  Flow flow(config);
  ModelInfo info = info_for(config);
  // None: independent draws, and no array.
  const std::string plain = model_file::encode(info, flow);
  EXPECT_TRUE(model_file::decode(plain, "m.npz").info.latent_process.independent());
  EXPECT_EQ(npz::find(npz::decode(plain, "m.npz"), "latent_process"), nullptr);
  info.latent_process = LatentProcess::from_correlations(0.82, 0.57);
  const std::string bytes = model_file::encode(info, flow);
  EXPECT_EQ(model_file::decode(bytes, "m.npz").info.latent_process.coefficients, info.latent_process.coefficients);
  // A process that is not stationary is refused, by name.
  npz::Entries entries = npz::decode(bytes, "m.npz");
  for (auto& [name, array] : entries)
    if (name == "latent_process") {
      const double explosive[] = {1.5, 0.2};
      array = npy::Array::from_float64(explosive, {2});
    }
  EXPECT_NE(error_of(npz::encode(entries)).find("latent_process"), std::string::npos);
}

TEST(ModelFile, AWrongShapeIsNamed) {
  const FlowConfig config = tiny();
  Flow flow(config);
  npz::Entries entries = npz::decode(model_file::encode(info_for(config), flow), "m.npz");
  for (auto& [name, array] : entries)
    if (name == "param/steps.0.linear.lower") {
      const ad::Matrix wrong = ad::Matrix::Zero(62, 63);
      array = npy::Array::from_float32(wrong.data(), {62, 63});
    }
  EXPECT_EQ(error_of(npz::encode(entries)),
            "'param/steps.0.linear.lower' is (62, 63), expected (63, 63) (m.npz)");
}

TEST(ModelFile, DamagedOrForeignFilesFail) {
  const FlowConfig config = tiny();
  Flow flow(config);
  const std::string bytes = model_file::encode(info_for(config), flow);
  for (size_t length : {size_t{0}, size_t{10}, bytes.size() / 3, bytes.size() - 1})
    EXPECT_THROW(model_file::decode(std::string_view(bytes).substr(0, length), "m.npz"), InputError);
  npz::Entries entries = npz::decode(bytes, "m.npz");
  entries.erase(entries.begin() + 10);
  EXPECT_NE(error_of(npz::encode(entries)).find("has no"), std::string::npos);
  EXPECT_NE(error_of(npz::encode({{"format", npy::Array::from_string("stylevr-dataset")}})).find("not a model file"),
            std::string::npos);
}

TEST(ModelFile, TheCommittedTinyModelLoads) {
  std::ifstream in(std::string(SVR_TEST_FIXTURES_DIR) + "/model/tiny.npz", std::ios::binary);
  ASSERT_TRUE(in);
  const std::string bytes(std::istreambuf_iterator<char>(in), {});
  const LoadedModel model = model_file::decode(bytes, "tiny.npz");
  EXPECT_EQ(model.info.preset, "tiny");
  EXPECT_EQ(model.info.style_names, (std::vector<std::string>{"neutral", "old", "proud"}));
  EXPECT_EQ(model.info.training["steps"], 20);
  // It is a working flow: latents map back to finite poses.
  const FlowConfig& config = model.flow->config();
  FlowInput input;
  input.layout = {1, 4};
  ad::Matrix condition = ad::Matrix::Zero(4, config.condition_size());  // the mean poses, still
  input.styles = {0, 1, 2, 0};
  for (int row = 0; row < 4; ++row) {
    condition(row, config.style_column(static_cast<int>(input.styles[size_t(row)]))) = 1.0f;
    condition(row, config.content_column(row % config.num_contents)) = 1.0f;
  }
  input.condition = ad::constant(condition);
  std::mt19937_64 generator(1);
  ad::NoGradGuard no_grad;
  const ad::Matrix z = model.flow->latent().sample(input.styles, 1.0f, generator);
  const ad::Matrix x = model.flow->inverse(ad::constant(z), input).value();
  EXPECT_TRUE(x.allFinite());
  // The flow of the tiny model expands strongly (the synthetic clips are nearly
  // deterministic), so compare in pose space: the poses' latents give the poses back.
  const ad::Matrix again = model.flow->inverse(model.flow->forward(ad::constant(x), input).z, input).value();
  EXPECT_LT((again - x).cwiseAbs().maxCoeff(), 1e-4f);
}

}  // namespace
}  // namespace svr
