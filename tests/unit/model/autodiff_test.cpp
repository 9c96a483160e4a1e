#include "model/autodiff.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <pthread.h>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Dense>

#include "core/error.h"

namespace svr::ad {
namespace {

using Function = std::function<Var(const std::vector<Var>&)>;
using Inputs = std::vector<Matrix>;
constexpr float kMasked = -std::numeric_limits<float>::infinity();

struct Shape {
  Eigen::Index rows, cols;
};
// Non-square both ways, and the 1-row, 1-column and 1 x 1 edge cases.
const std::vector<Shape> kShapes = {{3, 5}, {5, 2}, {1, 4}, {4, 1}, {1, 1}};

std::string name_of(Shape shape) { return std::to_string(shape.rows) + "x" + std::to_string(shape.cols); }

Matrix uniform(Eigen::Index rows, Eigen::Index cols, std::mt19937& rng, float low = -1.0f, float high = 1.0f) {
  std::uniform_real_distribution<float> draw(low, high);
  Matrix m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = draw(rng);
  return m;
}

// |x| in [low, high] with a random sign: keeps finite differences off kinks and poles.
Matrix away_from_zero(Eigen::Index rows, Eigen::Index cols, std::mt19937& rng, float low = 0.2f,
                      float high = 1.5f) {
  Matrix m = uniform(rows, cols, rng, low, high);
  std::bernoulli_distribution flip(0.5);
  for (Eigen::Index i = 0; i < m.size(); ++i)
    if (flip(rng)) m.data()[i] = -m.data()[i];
  return m;
}

Matrix reference(Eigen::Index rows, Eigen::Index cols, const std::function<double(Eigen::Index, Eigen::Index)>& at) {
  Matrix m(rows, cols);
  for (Eigen::Index r = 0; r < rows; ++r)
    for (Eigen::Index c = 0; c < cols; ++c) m(r, c) = static_cast<float>(at(r, c));
  return m;
}

// |actual - expected| <= tolerance * (1 + |expected|) everywhere, equal shapes.
::testing::AssertionResult near(const Matrix& actual, const Matrix& expected, double tolerance) {
  if (actual.rows() != expected.rows() || actual.cols() != expected.cols())
    return ::testing::AssertionFailure() << "shape " << actual.rows() << "x" << actual.cols() << ", expected "
                                         << expected.rows() << "x" << expected.cols();
  for (Eigen::Index r = 0; r < actual.rows(); ++r)
    for (Eigen::Index c = 0; c < actual.cols(); ++c) {
      const double a = actual(r, c), e = expected(r, c);
      if (!(std::abs(a - e) <= tolerance * (1.0 + std::abs(e))))
        return ::testing::AssertionFailure() << "(" << r << ", " << c << "): " << a << ", expected " << e;
    }
  return ::testing::AssertionSuccess();
}

// ---------------------------------------------------------------------------------------
// Finite-difference gradient check.
//
// The loss is a random projection L = sum(W .* f(inputs)), W uniform in [-1, 1], so every
// output element contributes with its own weight. Its gradient from backward() is compared
// with central differences (L(x + h) - L(x - h)) / (2h), L summed in double from float
// forward passes, h = 1e-2 * max(1, |x|) (the denominator is the step actually taken in
// float). Error budget for inputs and derivatives of order 1:
//  - truncation: h^2 |L'''| / 6, about 2e-5 (2e-4 for log near 0.5, where L''' ~ 16);
//  - rounding: the float forward is off by a few ulp (~3e-7 relative) per element, so L
//    is off by ~3e-7 * sqrt(n) |y| and its difference quotient by that over 2h = 2e-2: about
//    1.5e-5 * sqrt(n), i.e. up to ~2e-4 for the composite graphs (n ~ 100 outputs, deeper
//    rounding).
// The tolerance, 2e-3 * (|fd| + the largest |fd| of that input) + 1e-4 * the largest |fd|
// over all inputs, + 1e-5 (for gradients that are exactly 0: rounding of the accumulated
// check's (prefill + g) - prefill, prefill in [-1, 1], is ~1e-7), leaves a margin of about 10
// over that budget (the worst ratio measured over all checks here is 0.13), while a wrong gradient
// (missing term, wrong transpose or factor) is off by the order of the gradient itself;
// GradientCheck.DetectsAWrongGradient shows that an error of 1% of the gradient's scale in
// a single element is caught.
struct GradientReport {
  double worst_ratio = 0.0;  // max |analytic - numeric| / tolerance; < 1 passes
  std::string worst_place;
};

double projection(const Matrix& weights, const Matrix& y) {
  double total = 0.0;
  for (Eigen::Index i = 0; i < y.size(); ++i) total += double(weights.data()[i]) * double(y.data()[i]);
  return total;
}

GradientReport compare_gradients(const std::vector<Matrix>& analytic, const std::vector<Matrix>& numeric) {
  double global_scale = 0.0;
  for (const Matrix& g : numeric) global_scale = std::max(global_scale, double(g.cwiseAbs().maxCoeff()));
  GradientReport report;
  for (std::size_t i = 0; i < numeric.size(); ++i) {
    const double input_scale = numeric[i].cwiseAbs().maxCoeff();
    for (Eigen::Index j = 0; j < numeric[i].size(); ++j) {
      const double fd = numeric[i].data()[j];
      const double ad = analytic[i].data()[j];
      const double tolerance = 2e-3 * (std::abs(fd) + input_scale) + 1e-4 * global_scale + 1e-5;
      const double ratio = std::abs(ad - fd) / tolerance;
      if (!(ratio <= report.worst_ratio)) {  // NaN counts as worst
        report.worst_ratio = std::isnan(ratio) ? std::numeric_limits<double>::infinity() : ratio;
        report.worst_place = "input " + std::to_string(i) + " element " + std::to_string(j) +
                             ": backward " + std::to_string(ad) + ", finite differences " + std::to_string(fd);
      }
    }
  }
  return report;
}

struct Gradients {
  std::vector<Matrix> analytic, numeric;
  // The same gradients from a backward() into gradients that already held something: the
  // accumulating (+=) code paths rather than the first-contribution (=) ones.
  std::vector<Matrix> accumulated;
};

Gradients gradients(const Function& f, const Inputs& inputs, std::uint32_t seed = 7) {
  std::mt19937 rng(seed);
  Matrix weights;
  std::vector<Matrix> prefill;
  auto backpropagate = [&](bool prefilled) {
    std::vector<Var> parameters;
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      parameters.push_back(parameter(inputs[i]));
      if (prefilled) parameters.back().grad() = prefill[i];
    }
    const Var out = f(parameters);
    if (weights.size() == 0) weights = uniform(out.rows(), out.cols(), rng);
    backward(sum(mul(constant(weights), out)));
    std::vector<Matrix> grads;
    for (std::size_t i = 0; i < inputs.size(); ++i)
      grads.push_back(prefilled ? Matrix(parameters[i].grad() - prefill[i]) : parameters[i].grad());
    return grads;
  };
  Gradients result;
  result.analytic = backpropagate(false);
  for (const Matrix& input : inputs) prefill.push_back(uniform(input.rows(), input.cols(), rng));
  result.accumulated = backpropagate(true);

  NoGradGuard no_grad;
  auto evaluate = [&](const Inputs& values) {
    std::vector<Var> constants;
    for (const Matrix& value : values) constants.push_back(constant(value));
    return projection(weights, f(constants).value());
  };
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    Matrix numeric(inputs[i].rows(), inputs[i].cols());
    Inputs shifted = inputs;
    for (Eigen::Index j = 0; j < inputs[i].size(); ++j) {
      const float x = inputs[i].data()[j];
      const float step = 1e-2f * std::max(1.0f, std::abs(x));
      const float up = x + step, down = x - step;
      shifted[i].data()[j] = up;
      const double loss_up = evaluate(shifted);
      shifted[i].data()[j] = down;
      const double loss_down = evaluate(shifted);
      shifted[i].data()[j] = x;
      numeric.data()[j] = static_cast<float>((loss_up - loss_down) / (double(up) - double(down)));
    }
    result.numeric.push_back(std::move(numeric));
  }
  return result;
}

void expect_gradients(const Function& f, const Inputs& inputs, const std::string& what) {
  const Gradients g = gradients(f, inputs);
  const GradientReport report = compare_gradients(g.analytic, g.numeric);
  EXPECT_LT(report.worst_ratio, 1.0) << what << ": " << report.worst_place;
  const GradientReport accumulated = compare_gradients(g.accumulated, g.numeric);
  EXPECT_LT(accumulated.worst_ratio, 1.0) << what << ", accumulated: " << accumulated.worst_place;
}

TEST(GradientCheck, DetectsAWrongGradient) {
  std::mt19937 rng(1);
  const Inputs inputs = {uniform(3, 4, rng), uniform(4, 2, rng)};
  Gradients g = gradients([](const std::vector<Var>& in) { return matmul(in[0], in[1]); }, inputs);
  EXPECT_LT(compare_gradients(g.analytic, g.numeric).worst_ratio, 1.0);
  g.analytic[1](2, 1) += 0.01f * g.numeric[1].cwiseAbs().maxCoeff();
  EXPECT_GT(compare_gradients(g.analytic, g.numeric).worst_ratio, 1.0);
  g.analytic[1](2, 1) -= 0.01f * g.numeric[1].cwiseAbs().maxCoeff();
  g.analytic[0].transposeInPlace();  // a wrong layout of a right gradient
  g.analytic[0].resize(3, 4);
  EXPECT_GT(compare_gradients(g.analytic, g.numeric).worst_ratio, 1.0);
}

// ---------------------------------------------------------------------------------------
// Elementwise functions

struct UnaryCase {
  const char* name;
  Var (*op)(const Var&);
  double (*expected)(double);
  float low, high;       // input range
  bool away_from_zero;   // |x| in [low, high] with a random sign
};

double sigmoid_of(double x) { return 1.0 / (1.0 + std::exp(-x)); }
double gelu_of(double x) {
  return 0.5 * x * (1.0 + std::tanh(std::sqrt(2.0 / M_PI) * (x + 0.044715 * x * x * x)));
}
double softplus_of(double x) { return std::log1p(std::exp(x)); }

const UnaryCase kUnaryCases[] = {
    {"sigmoid", &sigmoid, &sigmoid_of, -3.0f, 3.0f, false},
    {"exp", &exp, [](double x) { return std::exp(x); }, -2.0f, 2.0f, false},
    {"log", &log, [](double x) { return std::log(x); }, 0.5f, 3.0f, false},
    {"tanh", &tanh, [](double x) { return std::tanh(x); }, -2.5f, 2.5f, false},
    {"relu", &relu, [](double x) { return std::max(x, 0.0); }, 0.2f, 1.5f, true},
    {"gelu", &gelu, &gelu_of, -3.0f, 3.0f, false},
    {"square", &square, [](double x) { return x * x; }, -2.0f, 2.0f, false},
    {"abs", &abs, [](double x) { return std::abs(x); }, 0.2f, 1.5f, true},
    {"softplus", &softplus, &softplus_of, -4.0f, 4.0f, false},
};

TEST(Elementwise, ValuesAndGradients) {
  std::mt19937 rng(11);
  for (const UnaryCase& unary : kUnaryCases) {
    for (const Shape shape : kShapes) {
      const Matrix x = unary.away_from_zero ? away_from_zero(shape.rows, shape.cols, rng, unary.low, unary.high)
                                            : uniform(shape.rows, shape.cols, rng, unary.low, unary.high);
      const std::string what = std::string(unary.name) + " " + name_of(shape);
      const Matrix expected =
          reference(x.rows(), x.cols(), [&](Eigen::Index r, Eigen::Index c) { return unary.expected(x(r, c)); });
      // A few ulp of Eigen's vectorised exp, log, tanh and logistic.
      EXPECT_TRUE(near(unary.op(constant(x)).value(), expected, 2e-6)) << what;
      expect_gradients([&](const std::vector<Var>& in) { return unary.op(in[0]); }, {x}, what);
    }
  }
}

TEST(Elementwise, SubgradientsAtZeroAndStableSoftplus) {
  const Var x = parameter(Matrix{{-1.0f, 0.0f, 2.0f}});
  backward(sum(abs(x)));
  EXPECT_EQ(x.grad(), (Matrix{{-1.0f, 0.0f, 1.0f}}));
  x.zero_grad();
  backward(sum(relu(x)));
  EXPECT_EQ(x.grad(), (Matrix{{0.0f, 0.0f, 1.0f}}));
  const Matrix big{{-200.0f, 200.0f}};
  const Matrix y = softplus(constant(big)).value();
  EXPECT_EQ(y(0, 0), 0.0f);
  EXPECT_EQ(y(0, 1), 200.0f);
}

struct BinaryCase {
  const char* name;
  Var (*op)(const Var&, const Var&);
  double (*expected)(double, double);
};

const BinaryCase kBinaryCases[] = {
    {"add", &add, [](double a, double b) { return a + b; }},
    {"sub", &sub, [](double a, double b) { return a - b; }},
    {"mul", &mul, [](double a, double b) { return a * b; }},
    {"div", &div, [](double a, double b) { return a / b; }},
};

TEST(Elementwise, BinaryValuesAndGradients) {
  std::mt19937 rng(12);
  for (const BinaryCase& binary : kBinaryCases) {
    for (const Shape shape : kShapes) {
      const Matrix a = uniform(shape.rows, shape.cols, rng);
      const Matrix b = away_from_zero(shape.rows, shape.cols, rng, 0.5f, 2.0f);
      const std::string what = std::string(binary.name) + " " + name_of(shape);
      const Matrix expected = reference(a.rows(), a.cols(), [&](Eigen::Index r, Eigen::Index c) {
        return binary.expected(a(r, c), b(r, c));
      });
      EXPECT_TRUE(near(binary.op(constant(a), constant(b)).value(), expected, 1e-7)) << what;
      expect_gradients([&](const std::vector<Var>& in) { return binary.op(in[0], in[1]); }, {a, b}, what);
      // The same Var on both sides: contributions add up.
      expect_gradients([&](const std::vector<Var>& in) { return binary.op(in[0], in[0]); }, {b}, what + " (a, a)");
    }
  }
  EXPECT_THROW(add(constant(Matrix::Zero(2, 3)), constant(Matrix::Zero(3, 2))), UsageError);
  EXPECT_THROW(mul(constant(Matrix::Zero(2, 3)), Var()), UsageError);
}

TEST(Elementwise, ScaleAndAddScalar) {
  std::mt19937 rng(13);
  for (const Shape shape : kShapes) {
    const Matrix a = uniform(shape.rows, shape.cols, rng);
    EXPECT_TRUE(near(scale(constant(a), -2.5f).value(), a * -2.5f, 1e-7));
    EXPECT_TRUE(near(add_scalar(constant(a), 0.75f).value(), (a.array() + 0.75f).matrix(), 1e-7));
    expect_gradients([](const std::vector<Var>& in) { return scale(in[0], -2.5f); }, {a}, "scale " + name_of(shape));
    expect_gradients([](const std::vector<Var>& in) { return add_scalar(in[0], 0.75f); }, {a},
                     "add_scalar " + name_of(shape));
  }
}

// ---------------------------------------------------------------------------------------
// Broadcasts

TEST(Broadcast, RowsAndColumns) {
  std::mt19937 rng(14);
  for (const Shape shape : kShapes) {
    const Matrix a = uniform(shape.rows, shape.cols, rng);
    const Matrix row = uniform(1, shape.cols, rng);
    const Matrix col = uniform(shape.rows, 1, rng);
    const std::string s = name_of(shape);
    EXPECT_TRUE(near(add_row(constant(a), constant(row)).value(),
                     reference(a.rows(), a.cols(), [&](auto r, auto c) { return a(r, c) + row(0, c); }), 1e-7));
    EXPECT_TRUE(near(mul_row(constant(a), constant(row)).value(),
                     reference(a.rows(), a.cols(), [&](auto r, auto c) { return a(r, c) * row(0, c); }), 1e-7));
    EXPECT_TRUE(near(add_col(constant(a), constant(col)).value(),
                     reference(a.rows(), a.cols(), [&](auto r, auto c) { return a(r, c) + col(r, 0); }), 1e-7));
    EXPECT_TRUE(near(mul_col(constant(a), constant(col)).value(),
                     reference(a.rows(), a.cols(), [&](auto r, auto c) { return a(r, c) * col(r, 0); }), 1e-7));
    expect_gradients([](const std::vector<Var>& in) { return add_row(in[0], in[1]); }, {a, row}, "add_row " + s);
    expect_gradients([](const std::vector<Var>& in) { return mul_row(in[0], in[1]); }, {a, row}, "mul_row " + s);
    expect_gradients([](const std::vector<Var>& in) { return add_col(in[0], in[1]); }, {a, col}, "add_col " + s);
    expect_gradients([](const std::vector<Var>& in) { return mul_col(in[0], in[1]); }, {a, col}, "mul_col " + s);
  }
  const Var a = constant(Matrix::Zero(2, 3));
  EXPECT_THROW(add_row(a, constant(Matrix::Zero(1, 2))), UsageError);
  EXPECT_THROW(add_row(a, constant(Matrix::Zero(2, 3))), UsageError);
  EXPECT_THROW(mul_col(a, constant(Matrix::Zero(3, 1))), UsageError);
  // A 1 x 1 "row" does not stand for a scalar: no implicit broadcasting.
  EXPECT_THROW(mul_row(a, constant(Matrix::Zero(1, 1))), UsageError);
}

// ---------------------------------------------------------------------------------------
// Reductions

TEST(Reductions, ValuesAndGradients) {
  std::mt19937 rng(15);
  for (const Shape shape : kShapes) {
    const Matrix a = uniform(shape.rows, shape.cols, rng);
    const std::string s = name_of(shape);
    double total = 0.0;
    for (Eigen::Index i = 0; i < a.size(); ++i) total += a.data()[i];
    EXPECT_NEAR(sum(constant(a)).value()(0, 0), total, 1e-6);
    EXPECT_NEAR(mean(constant(a)).value()(0, 0), total / a.size(), 1e-6);
    EXPECT_TRUE(near(sum_rows(constant(a)).value(), reference(1, a.cols(), [&](auto, auto c) {
                       double t = 0;
                       for (Eigen::Index r = 0; r < a.rows(); ++r) t += a(r, c);
                       return t;
                     }),
                     1e-6));
    EXPECT_TRUE(near(sum_cols(constant(a)).value(), reference(a.rows(), 1, [&](auto r, auto) {
                       double t = 0;
                       for (Eigen::Index c = 0; c < a.cols(); ++c) t += a(r, c);
                       return t;
                     }),
                     1e-6));
    expect_gradients([](const std::vector<Var>& in) { return sum(in[0]); }, {a}, "sum " + s);
    expect_gradients([](const std::vector<Var>& in) { return mean(in[0]); }, {a}, "mean " + s);
    expect_gradients([](const std::vector<Var>& in) { return sum_rows(in[0]); }, {a}, "sum_rows " + s);
    expect_gradients([](const std::vector<Var>& in) { return sum_cols(in[0]); }, {a}, "sum_cols " + s);
    // Reductions of an intermediate whose gradient another consumer started.
    expect_gradients([](const std::vector<Var>& in) {
      const Var x = exp(in[0]);
      return add_col(add_row(x, sum_rows(x)), sum_cols(x));
    }, {a}, "reductions of a shared intermediate " + s);
  }
  EXPECT_THROW(mean(constant(Matrix(0, 3))), UsageError);
}

// ---------------------------------------------------------------------------------------
// Products

TEST(Products, MatmulVariants) {
  std::mt19937 rng(16);
  struct Dims {
    Eigen::Index m, k, n;
  };
  for (const Dims d : {Dims{3, 4, 2}, Dims{1, 5, 1}, Dims{4, 1, 3}, Dims{1, 1, 1}, Dims{2, 3, 1}, Dims{1, 3, 4}}) {
    const std::string s = std::to_string(d.m) + "x" + std::to_string(d.k) + "x" + std::to_string(d.n);
    const Matrix a = uniform(d.m, d.k, rng);
    const Matrix b = uniform(d.k, d.n, rng);
    const Matrix product = reference(d.m, d.n, [&](auto r, auto c) {
      double t = 0;
      for (Eigen::Index i = 0; i < d.k; ++i) t += double(a(r, i)) * b(i, c);
      return t;
    });
    const Matrix bt = b.transpose(), at = a.transpose();
    EXPECT_TRUE(near(matmul(constant(a), constant(b)).value(), product, 1e-6)) << s;
    EXPECT_TRUE(near(matmul_nt(constant(a), constant(bt)).value(), product, 1e-6)) << s;
    EXPECT_TRUE(near(matmul_tn(constant(at), constant(b)).value(), product, 1e-6)) << s;
    EXPECT_TRUE(near(transpose(constant(a)).value(), at, 0.0)) << s;
    expect_gradients([](const std::vector<Var>& in) { return matmul(in[0], in[1]); }, {a, b}, "matmul " + s);
    expect_gradients([](const std::vector<Var>& in) { return matmul_nt(in[0], in[1]); }, {a, bt}, "matmul_nt " + s);
    expect_gradients([](const std::vector<Var>& in) { return matmul_tn(in[0], in[1]); }, {at, b}, "matmul_tn " + s);
    expect_gradients([](const std::vector<Var>& in) { return transpose(in[0]); }, {a}, "transpose " + s);
  }
  // A square matrix times itself: both contributions reach the same gradient.
  expect_gradients([](const std::vector<Var>& in) { return matmul(in[0], in[0]); }, {uniform(3, 3, rng)},
                   "matmul (a, a)");
  EXPECT_THROW(matmul(constant(Matrix::Zero(2, 3)), constant(Matrix::Zero(2, 3))), UsageError);
  EXPECT_THROW(matmul_nt(constant(Matrix::Zero(2, 3)), constant(Matrix::Zero(3, 2))), UsageError);
  EXPECT_THROW(matmul_tn(constant(Matrix::Zero(2, 3)), constant(Matrix::Zero(3, 2))), UsageError);
}

TEST(Products, OnlyInputsThatNeedGradientsGetThem) {
  std::mt19937 rng(17);
  const Var data = constant(uniform(4, 3, rng));
  const Var weights = parameter(uniform(3, 2, rng));
  backward(sum(matmul(data, weights)));
  EXPECT_TRUE(near(weights.grad(), data.value().colwise().sum().transpose().replicate(1, 2), 1e-6));
  EXPECT_THROW(data.grad(), UsageError);
}

// ---------------------------------------------------------------------------------------
// Structure

TEST(Structure, ConcatSliceGather) {
  std::mt19937 rng(18);
  const Matrix a = uniform(3, 2, rng), b = uniform(3, 1, rng), c = uniform(3, 4, rng);
  Matrix side_by_side(3, 7);
  side_by_side << a, b, c;
  EXPECT_TRUE(near(concat_cols({constant(a), constant(b), constant(c)}).value(), side_by_side, 0.0));
  expect_gradients([](const std::vector<Var>& in) { return concat_cols({in[0], in[1], in[2]}); }, {a, b, c},
                   "concat_cols");
  expect_gradients([](const std::vector<Var>& in) { return concat_cols({in[0]}); }, {a}, "concat_cols of one");
  // A constant part and a repeated part.
  expect_gradients([&](const std::vector<Var>& in) { return concat_cols({in[0], constant(b), in[0]}); }, {a},
                   "concat_cols with a constant");

  const Matrix d = uniform(2, 3, rng), e = uniform(1, 3, rng);
  Matrix stacked(3, 3);
  stacked << d, e;
  EXPECT_TRUE(near(concat_rows({constant(d), constant(e)}).value(), stacked, 0.0));
  expect_gradients([](const std::vector<Var>& in) { return concat_rows({in[0], in[1]}); }, {d, e}, "concat_rows");

  EXPECT_TRUE(near(slice_cols(constant(c), 1, 2).value(), c.middleCols(1, 2), 0.0));
  EXPECT_TRUE(near(slice_rows(constant(c), 2, 1).value(), c.middleRows(2, 1), 0.0));
  expect_gradients([](const std::vector<Var>& in) { return slice_cols(in[0], 1, 2); }, {c}, "slice_cols");
  expect_gradients([](const std::vector<Var>& in) { return slice_cols(in[0], 3, 1); }, {c}, "slice_cols last");
  expect_gradients([](const std::vector<Var>& in) { return slice_rows(in[0], 2, 1); }, {c}, "slice_rows");
  expect_gradients([](const std::vector<Var>& in) { return slice_rows(in[0], 0, 3); }, {c}, "slice_rows all");
  // Two slices of one input, overlapping.
  expect_gradients([](const std::vector<Var>& in) { return add(slice_cols(in[0], 0, 3), slice_cols(in[0], 1, 3)); },
                   {c}, "overlapping slices");

  const Matrix table = uniform(4, 3, rng);
  const std::vector<Eigen::Index> indices = {2, 0, 2, 3, 2};
  const Matrix gathered = gather_rows(constant(table), indices).value();
  ASSERT_EQ(gathered.rows(), 5);
  for (std::size_t i = 0; i < indices.size(); ++i)
    EXPECT_EQ(gathered.row(static_cast<Eigen::Index>(i)), table.row(indices[i]));
  expect_gradients([&](const std::vector<Var>& in) { return gather_rows(in[0], indices); }, {table}, "gather_rows");
  const Var table_parameter = parameter(table);
  backward(sum(gather_rows(table_parameter, indices)));
  EXPECT_EQ(table_parameter.grad().col(0), (Eigen::VectorXf(4) << 1, 0, 3, 1).finished());  // row 1 unused

  EXPECT_THROW(concat_cols({}), UsageError);
  EXPECT_THROW(concat_cols({constant(a), constant(d)}), UsageError);
  EXPECT_THROW(concat_rows({constant(a), constant(d)}), UsageError);
  EXPECT_THROW(slice_cols(constant(c), 3, 2), UsageError);
  EXPECT_THROW(slice_rows(constant(c), -1, 1), UsageError);
  EXPECT_THROW(gather_rows(constant(table), {0, 4}), UsageError);
  EXPECT_THROW(gather_rows(constant(table), {-1}), UsageError);
}

// ---------------------------------------------------------------------------------------
// Softmax

Matrix band_mask(Eigen::Index size, Eigen::Index window) {  // row t keeps t - window .. t
  Matrix mask = Matrix::Constant(size, size, kMasked);
  for (Eigen::Index t = 0; t < size; ++t)
    for (Eigen::Index s = std::max<Eigen::Index>(0, t - window); s <= t; ++s) mask(t, s) = 0.0f;
  return mask;
}

Matrix softmax_reference(const Matrix& scores) {
  Matrix out(scores.rows(), scores.cols());
  for (Eigen::Index r = 0; r < scores.rows(); ++r) {
    double total = 0.0;
    for (Eigen::Index c = 0; c < scores.cols(); ++c) total += std::exp(double(scores(r, c)));
    for (Eigen::Index c = 0; c < scores.cols(); ++c) out(r, c) = static_cast<float>(std::exp(double(scores(r, c))) / total);
  }
  return out;
}

TEST(Softmax, ValuesAndGradients) {
  std::mt19937 rng(19);
  for (const Shape shape : kShapes) {
    const Matrix scores = uniform(shape.rows, shape.cols, rng, -2.0f, 2.0f);
    EXPECT_TRUE(near(softmax_rows(constant(scores)).value(), softmax_reference(scores), 1e-6)) << name_of(shape);
    expect_gradients([](const std::vector<Var>& in) { return softmax_rows(in[0]); }, {scores},
                     "softmax_rows " + name_of(shape));
  }
  // Shifted by the row maximum: no overflow.
  const Matrix large{{1000.0f, 999.0f, -1000.0f}};
  const Matrix y = softmax_rows(constant(large)).value();
  EXPECT_TRUE(y.allFinite());
  EXPECT_NEAR(y(0, 0), 1.0 / (1.0 + std::exp(-1.0)), 1e-6);
}

TEST(Softmax, BandMaskEqualsSoftmaxOfTheKeptEntries) {
  std::mt19937 rng(20);
  const Eigen::Index size = 7, window = 2;
  const Matrix scores = uniform(size, size, rng, -3.0f, 3.0f);
  const Matrix mask = band_mask(size, window);
  const Matrix y = softmax_rows(constant(scores), mask).value();
  for (Eigen::Index t = 0; t < size; ++t) {
    const Eigen::Index first = std::max<Eigen::Index>(0, t - window);
    const Matrix kept = softmax_reference(scores.block(t, first, 1, t - first + 1));
    EXPECT_TRUE(near(y.block(t, first, 1, t - first + 1), kept, 1e-6)) << "row " << t;
    for (Eigen::Index s = 0; s < size; ++s)
      if (s < first || s > t) {
        EXPECT_EQ(y(t, s), 0.0f) << t << ", " << s;  // exactly
      }
  }
  expect_gradients([&](const std::vector<Var>& in) { return softmax_rows(in[0], mask); }, {scores},
                   "masked softmax_rows");
  // A rectangular mask (queries x keys) on a 1-row case.
  const Matrix one_row_mask{{kMasked, 0.0f, 0.0f, kMasked}};
  expect_gradients([&](const std::vector<Var>& in) { return softmax_rows(in[0], one_row_mask); },
                   {uniform(1, 4, rng)}, "masked softmax_rows, one row");
}

TEST(Softmax, RejectsBadMasks) {
  const Var scores = constant(Matrix::Zero(3, 3));
  Matrix mask = band_mask(3, 1);
  mask.row(1).setConstant(kMasked);
  EXPECT_THROW(softmax_rows(scores, mask), UsageError);
  mask = band_mask(3, 1);
  mask(2, 2) = -1e9f;  // only 0 and -inf are masks
  EXPECT_THROW(softmax_rows(scores, mask), UsageError);
  EXPECT_THROW(softmax_rows(scores, band_mask(2, 1)), UsageError);
  EXPECT_THROW(softmax_rows(constant(Matrix(2, 0))), UsageError);
}

// ---------------------------------------------------------------------------------------
// Layer norm, inverse

TEST(LayerNorm, ValuesAndGradients) {
  std::mt19937 rng(21);
  for (const Shape shape : {Shape{3, 5}, Shape{1, 4}, Shape{4, 2}, Shape{2, 1}}) {
    const Matrix a = uniform(shape.rows, shape.cols, rng, -2.0f, 2.0f);
    const Matrix gamma = uniform(1, shape.cols, rng, 0.5f, 1.5f), beta = uniform(1, shape.cols, rng);
    const float eps = 1e-3f;
    const Matrix expected = reference(a.rows(), a.cols(), [&](Eigen::Index r, Eigen::Index c) {
      double m = 0, v = 0;
      for (Eigen::Index k = 0; k < a.cols(); ++k) m += a(r, k);
      m /= a.cols();
      for (Eigen::Index k = 0; k < a.cols(); ++k) v += (a(r, k) - m) * (a(r, k) - m);
      v /= a.cols();
      return (a(r, c) - m) / std::sqrt(v + eps) * gamma(0, c) + beta(0, c);
    });
    EXPECT_TRUE(near(layer_norm_rows(constant(a), constant(gamma), constant(beta), eps).value(), expected, 1e-5))
        << name_of(shape);
    // With 1 column the normalised value is 0 whatever a is: its gradient is 0, checked too.
    expect_gradients(
        [&](const std::vector<Var>& in) { return layer_norm_rows(in[0], in[1], in[2], eps); }, {a, gamma, beta},
        "layer_norm_rows " + name_of(shape));
  }
  const Var a = constant(Matrix::Zero(2, 3));
  EXPECT_THROW(layer_norm_rows(a, constant(Matrix::Ones(1, 2)), constant(Matrix::Zero(1, 3))), UsageError);
  EXPECT_THROW(layer_norm_rows(a, constant(Matrix::Ones(1, 3)), constant(Matrix::Zero(1, 3)), 0.0f), UsageError);
}

TEST(Inverse, ValuesAndGradients) {
  std::mt19937 rng(22);
  for (const Eigen::Index size : {1, 2, 4, 6}) {
    // Well conditioned: identity plus a perturbation of norm well under 1.
    const Matrix a = Matrix::Identity(size, size) + uniform(size, size, rng, -0.3f, 0.3f) / float(size);
    const Eigen::MatrixXd expected = a.cast<double>().inverse();
    EXPECT_TRUE(near(inverse(constant(a)).value(), expected.cast<float>(), 1e-6)) << size;
    expect_gradients([](const std::vector<Var>& in) { return inverse(in[0]); }, {a}, "inverse " + std::to_string(size));
  }
  // A rotation (as W0 of the 1x1 convolution): the inverse is its transpose to float accuracy.
  const Eigen::MatrixXd q = Eigen::MatrixXd::Random(8, 8).householderQr().householderQ();
  const Matrix rotation = q.cast<float>();
  const Matrix inverse_rotation = inverse(constant(rotation)).value();
  EXPECT_LT((inverse_rotation * rotation - Matrix::Identity(8, 8)).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_THROW(inverse(constant(Matrix{{1.0f, 2.0f}, {2.0f, 4.0f}})), InputError);
  EXPECT_THROW(inverse(constant(Matrix::Zero(2, 3))), UsageError);
}

// ---------------------------------------------------------------------------------------
// Composites

Var mlp(const std::vector<Var>& in) {  // x, w1, b1, w2, b2
  const Var hidden = gelu(add_row(matmul(in[0], in[1]), in[2]));
  return add_row(matmul(hidden, in[3]), in[4]);
}

TEST(Composite, TwoLayerMlp) {
  std::mt19937 rng(23);
  const Inputs inputs = {uniform(6, 4, rng), uniform(4, 8, rng), uniform(1, 8, rng), uniform(8, 3, rng),
                         uniform(1, 3, rng)};
  expect_gradients(mlp, inputs, "mlp");
}

// One head of masked self-attention over 6 frames, with a residual and a layer norm.
Var attention_block(const std::vector<Var>& in) {  // x, wq, wk, wv, wo, gamma, beta
  const Var& x = in[0];
  const Var q = matmul(x, in[1]), k = matmul(x, in[2]), v = matmul(x, in[3]);
  const float inverse_sqrt_dim = 1.0f / std::sqrt(static_cast<float>(in[1].cols()));
  const Var weights = softmax_rows(scale(matmul_nt(q, k), inverse_sqrt_dim), band_mask(x.rows(), 2));
  return layer_norm_rows(add(x, matmul(matmul(weights, v), in[4])), in[5], in[6]);
}

TEST(Composite, MaskedSelfAttention) {
  std::mt19937 rng(24);
  const Inputs inputs = {uniform(6, 4, rng),      uniform(4, 3, rng), uniform(4, 3, rng),
                         uniform(4, 3, rng),      uniform(3, 4, rng), uniform(1, 4, rng, 0.5f, 1.5f),
                         uniform(1, 4, rng)};
  expect_gradients(attention_block, inputs, "attention");
}

// local_attention against the dense computation it replaces: per head, all scores, a mask
// that keeps frames t - window .. t of the same sequence, softmax, times the values.
Matrix dense_local_attention(const Matrix& qkv, const Matrix& bias, int frames, int heads, int window) {
  const Eigen::Index rows = qkv.rows(), width = qkv.cols() / 3, hw = width / heads;
  Matrix out(rows, width);
  for (int h = 0; h < heads; ++h) {
    Matrix scores = qkv.middleCols(h * hw, hw) * qkv.middleCols(width + h * hw, hw).transpose() /
                    std::sqrt(static_cast<float>(hw));
    Matrix mask = Matrix::Constant(rows, rows, -std::numeric_limits<float>::infinity());
    for (Eigen::Index r = 0; r < rows; ++r)
      for (Eigen::Index j = r - r % frames; j <= r; ++j)
        if (r - j <= window) {
          mask(r, j) = 0.0f;
          scores(r, j) += bias(h, std::min<Eigen::Index>(r - j, bias.cols() - 1));
        }
    out.middleCols(h * hw, hw) = softmax_rows(constant(scores), mask).value() * qkv.middleCols(2 * width + h * hw, hw);
  }
  return out;
}

TEST(LocalAttention, EqualsTheDenseMaskedAttention) {
  std::mt19937 rng(31);
  for (const int window : {0, 1, 2, 10}) {
    const Matrix qkv = uniform(3 * 5, 3 * 2 * 3, rng, -2.0f, 2.0f);  // 3 sequences of 5 frames, 2 heads of 3
    const Matrix bias = uniform(2, 3, rng);                           // offsets past 2 share the last column
    const Matrix fused = local_attention(constant(qkv), constant(bias), 5, 2, window).value();
    EXPECT_LT((fused - dense_local_attention(qkv, bias, 5, 2, window)).cwiseAbs().maxCoeff(), 1e-5f)
        << "window " << window;
  }
}

TEST(LocalAttention, Gradients) {
  std::mt19937 rng(32);
  for (const int window : {1, 3}) {
    const Inputs inputs = {uniform(2 * 4, 3 * 2 * 2, rng), uniform(2, 3, rng)};
    expect_gradients([&](const std::vector<Var>& in) { return local_attention(in[0], in[1], 4, 2, window); }, inputs,
                     "local_attention, window " + std::to_string(window));
  }
}

TEST(LocalAttention, RejectsShapesThatDoNotFit) {
  const Var qkv = constant(Matrix::Zero(6, 12)), bias = constant(Matrix::Zero(2, 3));
  EXPECT_THROW(local_attention(constant(Matrix::Zero(6, 11)), bias, 3, 2, 1), UsageError);  // not 3 parts
  EXPECT_THROW(local_attention(qkv, bias, 4, 2, 1), UsageError);                           // rows not sequences
  EXPECT_THROW(local_attention(qkv, bias, 3, 3, 1), UsageError);                           // width not heads
  EXPECT_THROW(local_attention(qkv, constant(Matrix::Zero(1, 3)), 3, 2, 1), UsageError);   // bias rows
  EXPECT_THROW(local_attention(qkv, bias, 3, 2, -1), UsageError);
}

// ---------------------------------------------------------------------------------------
// Graph, backward and grad mode

TEST(Backward, AccumulatesUntilZeroGrad) {
  const Var p = parameter(Matrix{{1.0f, 2.0f}});
  backward(sum(square(p)));
  EXPECT_EQ(p.grad(), (Matrix{{2.0f, 4.0f}}));
  backward(sum(scale(p, 3.0f)));
  EXPECT_EQ(p.grad(), (Matrix{{5.0f, 7.0f}}));
  p.zero_grad();
  EXPECT_EQ(p.grad(), Matrix::Zero(1, 2));
  // The loss may be the parameter itself.
  const Var q = parameter(Matrix{{4.0f}});
  backward(q);
  EXPECT_EQ(q.grad()(0, 0), 1.0f);
}

TEST(Backward, FreesTheGraphAndRefusesASecondPass) {
  const Var p = parameter(Matrix{{1.0f, 2.0f, 3.0f}});
  const Var hidden = exp(p);
  const Var loss = sum(mul(hidden, hidden));
  EXPECT_EQ(graph_size(loss), 4u);  // p, hidden, mul, sum
  backward(loss);
  EXPECT_EQ(graph_size(loss), 1u);
  EXPECT_FLOAT_EQ(hidden.value()(0, 2), std::exp(3.0f));  // held values stay readable
  EXPECT_FLOAT_EQ(loss.value()(0, 0), std::exp(2.0f) + std::exp(4.0f) + std::exp(6.0f));
  EXPECT_THROW(backward(loss), UsageError);
  // A new graph through a node freed by an earlier backward: refused, and nothing is written.
  const Matrix before = p.grad();
  EXPECT_THROW(backward(sum(add(hidden, p))), UsageError);
  EXPECT_EQ(p.grad(), before);
  EXPECT_THROW(hidden.grad(), UsageError);
  EXPECT_THROW(hidden.mutable_value(), UsageError);
}

TEST(Backward, RejectsLossesThatAreNotScalarParameterFunctions) {
  const Var p = parameter(Matrix::Ones(2, 2));
  EXPECT_THROW(backward(square(p)), UsageError);
  EXPECT_THROW(backward(sum(constant(Matrix::Ones(2, 2)))), UsageError);
  EXPECT_THROW(backward(Var()), UsageError);
}

// Runs `body` on a thread with a stack of `stack_bytes`.
void run_with_stack(std::size_t stack_bytes, const std::function<void()>& body) {
  pthread_attr_t attributes;
  ASSERT_EQ(pthread_attr_init(&attributes), 0);
  ASSERT_EQ(pthread_attr_setstacksize(&attributes, stack_bytes), 0);
  pthread_t thread;
  auto trampoline = [](void* argument) -> void* {
    (*static_cast<const std::function<void()>*>(argument))();
    return nullptr;
  };
  ASSERT_EQ(pthread_create(&thread, &attributes, trampoline, const_cast<std::function<void()>*>(&body)), 0);
  pthread_join(thread, nullptr);
  pthread_attr_destroy(&attributes);
}

TEST(Backward, LongChainsNeedNoDeepStack) {
  // 100000 nodes on a 1 MB stack: a recursive sort or teardown (tens of bytes of stack per
  // node) would crash here.
  run_with_stack(1 << 20, [] {
    const int length = 100000;
    const Var p = parameter(Matrix::Ones(1, 4));
    Var x = p;
    for (int i = 0; i < length; ++i) x = add_scalar(x, 1e-3f);
    EXPECT_EQ(graph_size(x), static_cast<std::size_t>(length) + 1);
    backward(sum(x));
    EXPECT_EQ(p.grad(), Matrix::Ones(1, 4));
    Var y = p;
    for (int i = 0; i < length; ++i) y = add_scalar(y, 1e-3f);
    y = Var();  // dropped without backward
  });
}

TEST(Backward, SharedSubexpressionsAreVisitedOnce) {
  // A diamond repeated 30 times: 2^30 paths, linear work. Each level doubles the gradient.
  const Var p = parameter(Matrix{{1.0f}});
  Var x = p;
  for (int i = 0; i < 30; ++i) x = add(x, x);
  backward(sum(x));
  EXPECT_EQ(p.grad()(0, 0), std::ldexp(1.0f, 30));
}

TEST(GradMode, NoGradGuardRecordsNothing) {
  std::mt19937 rng(25);
  const Var p = parameter(uniform(3, 3, rng));
  Matrix recorded_value;
  {
    const Var y = exp(matmul(p, p));
    recorded_value = y.value();
    EXPECT_TRUE(y.requires_grad());
    EXPECT_EQ(graph_size(y), 3u);
  }
  Var y;
  {
    NoGradGuard no_grad;
    EXPECT_FALSE(grad_enabled());
    y = exp(matmul(p, p));
    {
      NoGradGuard nested;
    }
    EXPECT_FALSE(grad_enabled());
  }
  EXPECT_TRUE(grad_enabled());
  EXPECT_FALSE(y.requires_grad());
  EXPECT_EQ(graph_size(y), 1u);
  EXPECT_EQ(y.value(), recorded_value);
  EXPECT_THROW(backward(sum(y)), UsageError);
  EXPECT_EQ(p.grad(), Matrix::Zero(3, 3));
  // Constants only: nothing recorded either.
  EXPECT_EQ(graph_size(add(constant(p.value()), constant(p.value()))), 1u);
}

TEST(GradMode, IsPerThread) {
  NoGradGuard no_grad;
  bool other_thread_records = false;
  std::thread other([&] {
    const Var p = parameter(Matrix::Ones(1, 1));
    other_thread_records = grad_enabled() && square(p).requires_grad();
  });
  other.join();
  EXPECT_TRUE(other_thread_records);
  EXPECT_FALSE(square(parameter(Matrix::Ones(1, 1))).requires_grad());
}

// ---------------------------------------------------------------------------------------
// Data-parallel training

struct Model {
  std::vector<Var> parameters;
  explicit Model(std::mt19937& rng) {
    for (const Shape shape : {Shape{16, 32}, Shape{1, 32}, Shape{1, 32}, Shape{1, 32}, Shape{32, 3}, Shape{1, 3}})
      parameters.push_back(parameter(uniform(shape.rows, shape.cols, rng, -0.5f, 0.5f)));
  }
  // Sum over rows of the squared error of a layer-normed GELU MLP.
  Var loss(const Matrix& inputs, const Matrix& targets) const {
    const auto& p = parameters;
    const Var hidden = gelu(layer_norm_rows(add_row(matmul(constant(inputs), p[0]), p[1]), p[2], p[3]));
    return sum(square(sub(add_row(matmul(hidden, p[4]), p[5]), constant(targets))));
  }
};

double relative_difference(const Matrix& actual, const Matrix& expected) {
  return (actual - expected).norm() / expected.norm();
}

TEST(DataParallel, TwoThreadsSumToTheSingleThreadGradient) {
  std::mt19937 rng(26);
  const Model model(rng);
  const Matrix inputs = uniform(64, 16, rng), targets = uniform(64, 3, rng);

  backward(model.loss(inputs, targets));
  std::vector<Matrix> expected;
  for (Var p : model.parameters) {
    expected.push_back(p.grad());
    p.zero_grad();
  }

  for (int repeat = 0; repeat < 20; ++repeat) {
    GradientBuffer first, second;
    std::thread worker([&] { backward(model.loss(inputs.topRows(32), targets.topRows(32)), first); });
    backward(model.loss(inputs.bottomRows(32), targets.bottomRows(32)), second);
    worker.join();
    ASSERT_EQ(first.size(), model.parameters.size());
    for (Var p : model.parameters) ASSERT_EQ(p.grad(), Matrix::Zero(p.rows(), p.cols())) << "written by a thread";
    first.add_to_parameter_grads();
    second.add_to_parameter_grads();
    for (std::size_t i = 0; i < expected.size(); ++i) {
      Var p = model.parameters[i];
      EXPECT_LT(relative_difference(p.grad(), expected[i]), 1e-5) << "parameter " << i;
      EXPECT_TRUE(near(p.grad(), expected[i], 1e-5)) << "parameter " << i;
      p.zero_grad();
    }
    // Merging buffers first gives the same sum.
    first.add(second);
    first.add_to_parameter_grads();
    for (std::size_t i = 0; i < expected.size(); ++i) {
      Var p = model.parameters[i];
      EXPECT_LT(relative_difference(p.grad(), expected[i]), 1e-5) << "merged, parameter " << i;
      p.zero_grad();
    }
  }
}

TEST(DataParallel, BufferReportsOnlyReachedParameters) {
  const Var used = parameter(Matrix::Ones(1, 2)), unused = parameter(Matrix::Ones(1, 2));
  GradientBuffer buffer;
  backward(sum(scale(used, 2.0f)), buffer);
  ASSERT_NE(buffer.find(used), nullptr);
  EXPECT_EQ(*buffer.find(used), (Matrix{{2.0f, 2.0f}}));
  EXPECT_EQ(buffer.find(unused), nullptr);
  backward(sum(used), buffer);  // accumulates
  EXPECT_EQ(*buffer.find(used), (Matrix{{3.0f, 3.0f}}));
  buffer.clear();
  EXPECT_EQ(buffer.find(used), nullptr);
}

}  // namespace
}  // namespace svr::ad
