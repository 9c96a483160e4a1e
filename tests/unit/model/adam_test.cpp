#include "model/adam.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "core/error.h"

namespace svr::ad {
namespace {

// loss = sum((p - target)^2 * weights): a quadratic with a gradient of a different size per
// element.
Var quadratic(const Var& p, const Matrix& target, const Matrix& weights) {
  return sum(mul(square(sub(p, constant(target))), constant(weights)));
}

Matrix random_matrix(Eigen::Index rows, Eigen::Index cols, std::mt19937& rng) {
  std::uniform_real_distribution<float> draw(-1.0f, 1.0f);
  Matrix m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = draw(rng);
  return m;
}

TEST(Adam, FirstTwoStepsMatchTheHandComputedUpdate) {
  const Matrix start{{0.5f, -1.0f, 2.0f}}, target{{0.0f, 1.0f, 2.5f}}, weights{{1.0f, 3.0f, 0.25f}};
  const AdamOptions options{.learning_rate = 0.01f, .beta1 = 0.9f, .beta2 = 0.999f, .epsilon = 1e-8f};
  const Var p = parameter(start);
  Adam adam({p}, options);

  // In double, from the float constants (0.999f is 0.99900001; 1 - 0.999f is 1.3e-5 off 0.001).
  const double lr = options.learning_rate, beta1 = options.beta1, beta2 = options.beta2, eps = options.epsilon;
  double m[3] = {0, 0, 0}, v[3] = {0, 0, 0}, x[3];
  for (int i = 0; i < 3; ++i) x[i] = start(0, i);
  for (int t = 1; t <= 2; ++t) {
    adam.zero_grad();
    backward(quadratic(p, target, weights));
    adam.step();
    for (int i = 0; i < 3; ++i) {
      const double g = 2.0 * (x[i] - target(0, i)) * weights(0, i);
      m[i] = beta1 * m[i] + (1 - beta1) * g;
      v[i] = beta2 * v[i] + (1 - beta2) * g * g;
      const double m_hat = m[i] / (1 - std::pow(beta1, t)), v_hat = v[i] / (1 - std::pow(beta2, t));
      x[i] -= lr * m_hat / (std::sqrt(v_hat) + eps);
      // Float rounding: a few ulp (6e-8 relative each) of the values and moments.
      EXPECT_NEAR(p.value()(0, i), x[i], 1e-6 * (1 + std::abs(x[i]))) << "step " << t << " element " << i;
      EXPECT_NEAR(adam.first_moment(0)(0, i), m[i], 1e-6 * std::abs(m[i])) << "step " << t;
      EXPECT_NEAR(adam.second_moment(0)(0, i), v[i], 1e-6 * std::abs(v[i])) << "step " << t;
    }
    if (t == 1) {  // m_hat / sqrt(v_hat) = sign(g): each element moves by lr against its gradient
      EXPECT_NEAR(p.value()(0, 0), 0.5 - 0.01, 1e-6);
      EXPECT_NEAR(p.value()(0, 1), -1.0 + 0.01, 1e-6);
      EXPECT_NEAR(p.value()(0, 2), 2.0 + 0.01, 1e-6);
    }
  }
  EXPECT_EQ(adam.step_count(), 2);
}

TEST(Adam, FirstStepIsTheLearningRateTimesTheMultiplier) {
  const Var plain = parameter(Matrix{{1.0f}}), scaled = parameter(Matrix{{1.0f}});
  Adam adam({plain}, {.learning_rate = 1e-3f});
  adam.add_group({scaled}, 10.0f);
  ASSERT_EQ(adam.parameters().size(), 2u);
  EXPECT_EQ(adam.learning_rate_multiplier(1), 10.0f);
  backward(add(sum(scale(plain, 5.0f)), sum(scale(scaled, 0.1f))));
  adam.step();
  // m_hat / sqrt(v_hat) = sign(g) on the first step, whatever |g|.
  EXPECT_NEAR(plain.value()(0, 0), 1.0f - 1e-3f, 1e-7);
  EXPECT_NEAR(scaled.value()(0, 0), 1.0f - 1e-2f, 1e-7);
}

TEST(Adam, ConvergesOnAQuadratic) {
  std::mt19937 rng(3);
  const Matrix target = random_matrix(4, 3, rng), weights = random_matrix(4, 3, rng).cwiseAbs().array() + 0.5f;
  const Var p = parameter(Matrix::Zero(4, 3));
  Adam adam({p}, {.learning_rate = 0.05f});
  for (int i = 0; i < 1000; ++i) {
    adam.zero_grad();
    backward(quadratic(p, target, weights));
    adam.step();
  }
  EXPECT_LT((p.value() - target).cwiseAbs().maxCoeff(), 1e-3);
}

// A small regression problem with two parameter groups.
struct TrainingRun {
  Var weights, bias;
  Adam adam;
  TrainingRun(Matrix w, Matrix b)
      : weights(parameter(std::move(w))), bias(parameter(std::move(b))), adam({weights}, {.learning_rate = 3e-3f}) {
    adam.add_group({bias}, 4.0f);
  }
  void steps(int count, const Matrix& inputs, const Matrix& targets) {
    for (int i = 0; i < count; ++i) {
      adam.set_learning_rate(3e-3f * (1.0f - 0.01f * static_cast<float>(adam.step_count())));  // a schedule
      adam.zero_grad();
      const Var prediction = add_row(matmul(constant(inputs), weights), bias);
      backward(mean(square(sub(tanh(prediction), constant(targets)))));
      adam.step();
    }
  }
};

TEST(Adam, ResumedRunIsBitIdentical) {
  std::mt19937 rng(4);
  const Matrix inputs = random_matrix(16, 5, rng), targets = random_matrix(16, 2, rng) * 0.5f;
  const Matrix w0 = random_matrix(5, 2, rng), b0 = random_matrix(1, 2, rng);

  TrainingRun uninterrupted(w0, b0);
  uninterrupted.steps(30, inputs, targets);

  TrainingRun first_half(w0, b0);
  first_half.steps(12, inputs, targets);
  // What a checkpoint holds: parameter values and the optimiser state.
  const Matrix saved_w = first_half.weights.value(), saved_b = first_half.bias.value();
  const AdamState saved_state = first_half.adam.state();

  TrainingRun resumed(saved_w, saved_b);
  resumed.adam.load_state(saved_state);
  EXPECT_EQ(resumed.adam.step_count(), 12);
  resumed.steps(18, inputs, targets);

  EXPECT_TRUE((resumed.weights.value().array() == uninterrupted.weights.value().array()).all());
  EXPECT_TRUE((resumed.bias.value().array() == uninterrupted.bias.value().array()).all());
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_TRUE((resumed.adam.first_moment(i).array() == uninterrupted.adam.first_moment(i).array()).all());
    EXPECT_TRUE((resumed.adam.second_moment(i).array() == uninterrupted.adam.second_moment(i).array()).all());
  }
  // Without the state the continuation differs: the test can tell.
  TrainingRun restarted(saved_w, saved_b);
  restarted.steps(18, inputs, targets);
  EXPECT_FALSE((restarted.weights.value().array() == uninterrupted.weights.value().array()).all());
}

TEST(Adam, ZeroGradAndUnreachedParameters) {
  const Var used = parameter(Matrix{{1.0f, 1.0f}}), unused = parameter(Matrix{{2.0f}});
  Adam adam({used, unused});
  backward(sum(used));
  adam.step();
  EXPECT_EQ(unused.value()(0, 0), 2.0f);  // g = 0 and zero moments: no move
  adam.zero_grad();
  EXPECT_EQ(used.grad(), Matrix::Zero(1, 2));
}

TEST(Adam, RejectsBadArguments) {
  const Var p = parameter(Matrix::Zero(2, 2));
  EXPECT_THROW(Adam({constant(Matrix::Zero(1, 1))}), UsageError);
  EXPECT_THROW(Adam({p, p}), UsageError);
  EXPECT_THROW(Adam({p}, {.learning_rate = -1.0f}), UsageError);
  EXPECT_THROW(Adam({p}, {.beta1 = 1.0f}), UsageError);
  EXPECT_THROW(Adam({p}, {.epsilon = 0.0f}), UsageError);
  Adam adam({p});
  EXPECT_THROW(adam.add_group({p}, 2.0f), UsageError);
  EXPECT_THROW(adam.add_group({parameter(Matrix::Zero(1, 1))}, 0.0f), UsageError);
  AdamState state = adam.state();
  state.first_moments[0] = Matrix::Zero(2, 3);
  EXPECT_THROW(adam.load_state(state), UsageError);
  state = adam.state();
  state.second_moments.clear();
  EXPECT_THROW(adam.load_state(state), UsageError);
  state = adam.state();
  state.step_count = -1;
  EXPECT_THROW(adam.load_state(state), UsageError);
}

}  // namespace
}  // namespace svr::ad
