#include "model/flow.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <memory>
#include <stdexcept>

#include "formats/model_file.h"
#include "formats/npz.h"

namespace svr {
namespace {

// Golden outputs of the PyTorch port of the flow (tests/torch/flowsmm.py), written by
// tests/fixtures/golden/make_flow_golden.py for two tiny configurations with random parameters.
// The port computes them in float64 from the same float32 parameters and inputs, so what
// differs is the C++ float32 rounding alone: about 1e-7 relative per operation, grown by the
// blocks' Jacobians (values up to about 12, exp of log scales, matrix inverses) and, in
// generation, fed back through the conditions; the worst measured is 2e-6. A change of
// the maths (a constant, an offset, a mask) moves the outputs by far more than 1e-4.
constexpr double kTolerance = 1e-4;  // absolute below 1, relative above

// Entry prefixes: the main case, then a smaller one with every ablation switched on (global
// attention, a Gaussian mixture, one actnorm, no linear step).
const std::vector<std::string> kCases = {"", "ablation/"};

const npz::Entries& golden() {
  static const npz::Entries entries = [] {
    const std::string path = std::string(SVR_TEST_FIXTURES_DIR) + "/golden/flow_tiny.npz";
    std::ifstream in(path, std::ios::binary);
    EXPECT_TRUE(in) << "missing " << path << ": run tests/fixtures/golden/make_flow_golden.py";
    return npz::decode(std::string(std::istreambuf_iterator<char>(in), {}), path);
  }();
  return entries;
}

const npy::Array& entry(const std::string& name) {
  const npy::Array* array = npz::find(golden(), name);
  if (!array) throw std::runtime_error("flow_tiny.npz has no " + name);
  return *array;
}

// A 1-d array as a column.
Eigen::MatrixXd matrix(const std::string& name) {
  const npy::Array& array = entry(name);
  const std::vector<double> values = array.to_float64(name);
  const auto rows = static_cast<Eigen::Index>(array.shape.at(0));
  const auto cols = static_cast<Eigen::Index>(array.shape.size() > 1 ? array.shape[1] : 1);
  return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(values.data(),
                                                                                                  rows, cols);
}

ad::Matrix float_matrix(const std::string& name) { return matrix(name).cast<float>(); }

std::vector<Eigen::Index> indices(const std::string& name) {
  std::vector<Eigen::Index> out;
  for (std::int32_t i : entry(name).to_int32(name)) out.push_back(i);
  return out;
}

void expect_matches(const ad::Matrix& actual, const std::string& name) {
  const Eigen::MatrixXd expected = matrix(name);
  ASSERT_EQ(actual.rows(), expected.rows()) << name;
  ASSERT_EQ(actual.cols(), expected.cols()) << name;
  const Eigen::ArrayXXd error =
      (actual.cast<double>() - expected).array().abs() / expected.array().abs().cwiseMax(1.0);
  Eigen::Index r = 0, c = 0;
  EXPECT_LE(error.maxCoeff(&r, &c), kTolerance)
      << name << "(" << r << ", " << c << "): " << actual(r, c) << ", the golden " << expected(r, c);
}

FlowConfig golden_config(const std::string& at) {
  const std::string json = entry(at + "config").to_strings("config").at(0);
  return model_file::config_from_json(nlohmann::ordered_json::parse(json), "flow_tiny.npz");
}

std::unique_ptr<Flow> golden_flow(const std::string& at) {
  auto flow = std::make_unique<Flow>(golden_config(at));
  for (const auto& [name, var] : flow->parameters().all()) {
    const ad::Matrix value = float_matrix(at + "param/" + name);
    if (value.rows() != var.rows() || value.cols() != var.cols())
      throw std::runtime_error("the golden " + name + " has another shape");
    var.mutable_value() = value;
  }
  size_t golden_parameters = 0;
  for (const auto& [name, array] : golden()) golden_parameters += name.rfind(at + "param/", 0) == 0;
  EXPECT_EQ(golden_parameters, flow->parameters().all().size()) << "the port has other parameters";
  flow->set_latent_means(float_matrix(at + "latent_means"));
  return flow;
}

FlowInput golden_input(const std::string& at) {
  const std::vector<std::int32_t> layout = entry(at + "layout").to_int32("layout");
  return {{layout.at(0), layout.at(1)}, ad::constant(float_matrix(at + "condition")), indices(at + "styles")};
}

TEST(FlowGolden, ThePortDerivesTheSeededPartsAsTheCppDoes) {
  // The 1x1 linears' permutations and signs are not parameters: the port derives them from the
  // seed, as it does the latent means. The initial LU factors show the same rotations.
  for (const std::string& at : kCases) {
    SCOPED_TRACE("case '" + at + "'");
    const Flow flow(golden_config(at));
    int checked = 0;
    for (const auto& [name, var] : flow.parameters().all()) {
      if (!npz::find(golden(), at + "seeded/" + name)) continue;
      EXPECT_LT((var.value() - float_matrix(at + "seeded/" + name)).cwiseAbs().maxCoeff(), 1e-6f) << name;
      ++checked;
    }
    EXPECT_EQ(checked, 3 * flow.config().num_steps);
    EXPECT_LT((flow.latent().means() - float_matrix(at + "latent_means")).cwiseAbs().maxCoeff(), 1e-6f);
  }
}

TEST(FlowGolden, ForwardMatchesPyTorch) {
  for (const std::string& at : kCases) {
    const auto flow = golden_flow(at);
    ad::NoGradGuard no_grad;
    const Flow::Encoded encoded = flow->forward(ad::constant(float_matrix(at + "x")), golden_input(at));
    expect_matches(encoded.z.value(), at + "z");
    expect_matches(encoded.log_det.value(), at + "log_det");
  }
}

TEST(FlowGolden, NegativeLogLikelihoodMatchesPyTorch) {
  for (const std::string& at : kCases) {
    const auto flow = golden_flow(at);
    ad::NoGradGuard no_grad;
    expect_matches(flow->negative_log_likelihood(ad::constant(float_matrix(at + "x")), golden_input(at)).value(),
                   at + "nll");
  }
}

TEST(FlowGolden, InverseMatchesPyTorch) {
  for (const std::string& at : kCases) {
    const auto flow = golden_flow(at);
    ad::NoGradGuard no_grad;
    expect_matches(flow->inverse(ad::constant(float_matrix(at + "z_in")), golden_input(at)).value(), at + "inverse");
  }
}

TEST(FlowGolden, FrameByFrameGenerationMatchesPyTorch) {
  for (const std::string& at : kCases) {
    const auto flow = golden_flow(at);
    const FlowConfig& c = flow->config();
    const std::vector<std::int32_t> layout = entry(at + "gen/layout").to_int32("gen/layout");
    const int sequences = layout.at(0), frames = layout.at(1), tau = c.context_frames, pose = c.pose_size;
    const ad::Matrix context = float_matrix(at + "gen/context"), conditions = float_matrix(at + "gen/condition");
    const ad::Matrix z = float_matrix(at + "gen/z");
    const std::vector<Eigen::Index> styles = indices(at + "gen/styles");
    ad::Matrix generated(sequences * frames, pose);
    Flow::GenerationState state;
    for (int t = 0; t < frames; ++t) {
      ad::Matrix condition(sequences, c.condition_size()), z_t(sequences, pose);
      for (int s = 0; s < sequences; ++s) {
        condition.row(s) = conditions.row(s * frames + t);
        // The tau poses before frame t, from this test's own results: the context's, then the
        // generated ones (position j of the motion).
        for (int k = 0; k < tau; ++k) {
          const int j = t + k;
          if (j < tau)
            condition.row(s).segment(k * pose, pose) = context.row(s * tau + j);
          else
            condition.row(s).segment(k * pose, pose) = generated.row(s * frames + j - tau);
        }
        z_t.row(s) = z.row(s * frames + t);
      }
      const ad::Matrix x = flow->inverse_next(z_t, condition, styles, state);
      for (int s = 0; s < sequences; ++s) generated.row(s * frames + t) = x.row(s);
    }
    expect_matches(generated, at + "gen/x");
  }
}

}  // namespace
}  // namespace svr
