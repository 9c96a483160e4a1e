#include "model/autodiff.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <malloc.h>
#include <span>
#include <string>
#include <unordered_set>
#include <utility>

#include <Eigen/LU>

#include "core/error.h"

namespace svr::ad {
namespace detail {

enum class NodeKind : std::uint8_t { constant, parameter, operation };

struct BackwardContext;

// One node of the graph. An op is a subclass that knows its backward; its parents sit in
// the base so that teardown can walk them without knowing the op. A virtual call per node
// was measured cheaper than a std::function (which allocates once its captures exceed two
// pointers) and keeps op-specific saved data typed.
class Node {
 public:
  Node() = default;
  Node(NodeKind node_kind, Matrix node_value) : value(std::move(node_value)), kind(node_kind) {}
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;
  virtual ~Node();

  // Adds d loss / d input (from `grad` = d loss / d value) to each input's gradient slot.
  virtual void backward(BackwardContext&) {}
  // After backward: drops the gradient, the parents and whatever backward needed.
  virtual void release() {
    grad = Matrix();
    for (std::uint8_t i = 0; i < num_inline_inputs; ++i) inline_inputs[i].reset();
    num_inline_inputs = 0;
    many_inputs = {};
    released = true;
  }

  std::span<const std::shared_ptr<Node>> inputs() const {
    if (!many_inputs.empty()) return many_inputs;
    return {inline_inputs, num_inline_inputs};
  }
  bool has_inputs() const { return num_inline_inputs != 0 || !many_inputs.empty(); }
  const std::shared_ptr<Node>& input(std::size_t i) const { return inline_inputs[i]; }

  Matrix value;
  // Of an operation: d loss / d value, empty until backward reaches it. Of a parameter: the
  // accumulated gradient, empty meaning zero.
  Matrix grad;
  NodeKind kind = NodeKind::constant;
  bool released = false;  // an operation whose backward has run
  bool visited = false;   // by the running backward's topological sort
  std::uint8_t num_inline_inputs = 0;
  std::shared_ptr<Node> inline_inputs[3];
  std::vector<std::shared_ptr<Node>> many_inputs;  // concatenations only

 private:
  void move_inputs_to(std::vector<std::shared_ptr<Node>>& pending) {
    for (std::uint8_t i = 0; i < num_inline_inputs; ++i) pending.push_back(std::move(inline_inputs[i]));
    num_inline_inputs = 0;
    for (auto& input : many_inputs) pending.push_back(std::move(input));
    many_inputs = {};
  }
};

// Dropping a long chain of nodes recursively would overflow the stack; unlink the parents
// that die with this node iteratively instead. use_count() == 1 cannot be a false positive
// (nobody else holds the node), and a false negative only means the last owner frees it.
Node::~Node() {
  bool deep = false;
  for (const auto& input : inputs()) deep = deep || (input.use_count() == 1 && input->has_inputs());
  if (!deep) return;
  std::vector<std::shared_ptr<Node>> pending;
  move_inputs_to(pending);
  while (!pending.empty()) {
    std::shared_ptr<Node> node = std::move(pending.back());
    pending.pop_back();
    if (node.use_count() == 1) node->move_inputs_to(pending);
  }
}

struct Access {
  static const std::shared_ptr<Node>& node(const Var& var) { return var.node_; }
  static Var wrap(std::shared_ptr<Node> node) { return Var(std::move(node)); }
  static Matrix& buffer_slot(GradientBuffer& buffer, const std::shared_ptr<Node>& parameter) {
    auto [it, inserted] = buffer.entries_.try_emplace(parameter.get());
    if (inserted) it->second.parameter = parameter;
    return it->second.grad;
  }
  static const auto& entries(const GradientBuffer& buffer) { return buffer.entries_; }
};

struct BackwardContext {
  GradientBuffer* buffer = nullptr;

  // Where the gradient of `input` accumulates (empty meaning zero so far), or nullptr when
  // it needs none.
  Matrix* slot(const std::shared_ptr<Node>& input) const {
    switch (input->kind) {
      case NodeKind::constant:
        return nullptr;
      case NodeKind::parameter:
        return buffer != nullptr ? &Access::buffer_slot(*buffer, input) : &input->grad;
      case NodeKind::operation:
        return &input->grad;
    }
    return nullptr;
  }
};

}  // namespace detail

namespace {

using detail::Access;
using detail::BackwardContext;
using detail::Node;
using detail::NodeKind;
using Array = Eigen::Array<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

thread_local bool t_grad_enabled = true;

// Gradient accumulation. An empty target is zero: the first contribution is assigned,
// which saves a pass of zero-filling per node.
template <class Expression>
void accumulate(Matrix& target, const Expression& contribution) {
  if (target.size() == 0) {
    target = contribution;
  } else {
    target.array() += contribution.array();
  }
}

template <class Lhs, class Rhs>
void accumulate_product(Matrix& target, const Lhs& lhs, const Rhs& rhs) {
  if (target.size() == 0) {
    target.noalias() = lhs * rhs;
  } else {
    target.noalias() += lhs * rhs;
  }
}

// For a node's own gradient on its last use: moved, not copied, into an empty target.
void accumulate_moved(Matrix& target, Matrix& contribution) {
  if (target.size() == 0) {
    target.swap(contribution);
  } else {
    target += contribution;
  }
}

Matrix& zero_filled(Matrix& target, Eigen::Index rows, Eigen::Index cols) {
  if (target.size() == 0) target.setZero(rows, cols);
  return target;
}

std::string shape_of(const Matrix& m) {
  // Appended piece by piece: "[" + std::string trips a false -Wrestrict in GCC 12.
  std::string shape(1, '[');
  shape += std::to_string(m.rows());
  shape += " x ";
  shape += std::to_string(m.cols());
  shape += ']';
  return shape;
}

const Matrix& value_of(const char* op, const Var& var) {
  if (!var.defined()) throw UsageError(std::string(op) + ": argument is an empty Var");
  return var.value();
}

[[noreturn]] void shape_error(const char* op, const std::string& problem) {
  throw UsageError(std::string(op) + ": " + problem);
}

void require_same_shape(const char* op, const Matrix& a, const Matrix& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    shape_error(op, "shapes differ: " + shape_of(a) + " and " + shape_of(b));
}

bool recording(std::initializer_list<const Var*> inputs) {
  if (!t_grad_enabled) return false;
  for (const Var* input : inputs)
    if (Access::node(*input)->kind != NodeKind::constant) return true;
  return false;
}

Var constant_result(Matrix value) {
  return Access::wrap(std::make_shared<Node>(NodeKind::constant, std::move(value)));
}

// The result of an op: a recorded node with its parents, or a constant when nothing needs
// a gradient. `saved` goes to OpNode's constructor (dropped when not recording).
template <class OpNode, class... Saved>
Var result(Matrix value, std::initializer_list<const Var*> inputs, Saved&&... saved) {
  if (!recording(inputs)) return constant_result(std::move(value));
  auto node = std::make_shared<OpNode>(std::forward<Saved>(saved)...);
  node->kind = NodeKind::operation;
  node->value = std::move(value);
  for (const Var* input : inputs) node->inline_inputs[node->num_inline_inputs++] = Access::node(*input);
  return Access::wrap(std::move(node));
}

// ---------------------------------------------------------------------------------------
// Products

class MatmulNode final : public Node {
 public:
  void backward(BackwardContext& context) override {
    const Matrix& a = input(0)->value;
    const Matrix& b = input(1)->value;
    if (Matrix* slot = context.slot(input(0))) accumulate_product(*slot, grad, b.transpose());
    if (Matrix* slot = context.slot(input(1))) accumulate_product(*slot, a.transpose(), grad);
  }
};

class MatmulNtNode final : public Node {
 public:
  void backward(BackwardContext& context) override {
    const Matrix& a = input(0)->value;
    const Matrix& b = input(1)->value;
    if (Matrix* slot = context.slot(input(0))) accumulate_product(*slot, grad, b);
    if (Matrix* slot = context.slot(input(1))) accumulate_product(*slot, grad.transpose(), a);
  }
};

class MatmulTnNode final : public Node {
 public:
  void backward(BackwardContext& context) override {
    const Matrix& a = input(0)->value;
    const Matrix& b = input(1)->value;
    if (Matrix* slot = context.slot(input(0))) accumulate_product(*slot, b, grad.transpose());
    if (Matrix* slot = context.slot(input(1))) accumulate_product(*slot, a, grad);
  }
};

class TransposeNode final : public Node {
 public:
  void backward(BackwardContext& context) override {
    if (Matrix* slot = context.slot(input(0))) accumulate(*slot, grad.transpose());
  }
};

// ---------------------------------------------------------------------------------------
// Elementwise arithmetic

class AddNode final : public Node {
 public:
  void backward(BackwardContext& context) override {
    if (Matrix* slot = context.slot(input(1))) accumulate(*slot, grad);
    if (Matrix* slot = context.slot(input(0))) accumulate_moved(*slot, grad);
  }
};

class SubNode final : public Node {
 public:
  void backward(BackwardContext& context) override {
    if (Matrix* slot = context.slot(input(1))) accumulate(*slot, -grad);
    if (Matrix* slot = context.slot(input(0))) accumulate_moved(*slot, grad);
  }
};

class MulNode final : public Node {
 public:
  void backward(BackwardContext& context) override {
    const Matrix& a = input(0)->value;
    const Matrix& b = input(1)->value;
    if (Matrix* slot = context.slot(input(0))) accumulate(*slot, grad.cwiseProduct(b));
    if (Matrix* slot = context.slot(input(1))) accumulate(*slot, grad.cwiseProduct(a));
  }
};

class DivNode final : public Node {
 public:
  void backward(BackwardContext& context) override {
    const Matrix& b = input(1)->value;
    if (Matrix* slot = context.slot(input(1)))
      accumulate(*slot, -(grad.array() * value.array() / b.array()));
    if (Matrix* slot = context.slot(input(0))) accumulate(*slot, grad.array() / b.array());
  }
};

class ScaleNode final : public Node {
 public:
  explicit ScaleNode(float factor) : factor_(factor) {}
  void backward(BackwardContext& context) override {
    if (Matrix* slot = context.slot(input(0))) {
      grad *= factor_;
      accumulate_moved(*slot, grad);
    }
  }

 private:
  float factor_;
};

class PassThroughNode final : public Node {  // add_scalar
 public:
  void backward(BackwardContext& context) override {
    if (Matrix* slot = context.slot(input(0))) accumulate_moved(*slot, grad);
  }
};

// ---------------------------------------------------------------------------------------
// Broadcasts

class AddRowNode final : public Node {
 public:
  void backward(BackwardContext& context) override {
    if (Matrix* slot = context.slot(input(1))) accumulate(*slot, grad.colwise().sum());
    if (Matrix* slot = context.slot(input(0))) accumulate_moved(*slot, grad);
  }
};

class MulRowNode final : public Node {
 public:
  void backward(BackwardContext& context) override {
    const Matrix& a = input(0)->value;
    const Matrix& row = input(1)->value;
    if (Matrix* slot = context.slot(input(1)))
      accumulate(*slot, grad.cwiseProduct(a).colwise().sum());
    if (Matrix* slot = context.slot(input(0)))
      accumulate(*slot, grad.array().rowwise() * row.row(0).array());
  }
};

class AddColNode final : public Node {
 public:
  void backward(BackwardContext& context) override {
    if (Matrix* slot = context.slot(input(1))) accumulate(*slot, grad.rowwise().sum());
    if (Matrix* slot = context.slot(input(0))) accumulate_moved(*slot, grad);
  }
};

class MulColNode final : public Node {
 public:
  void backward(BackwardContext& context) override {
    const Matrix& a = input(0)->value;
    const Matrix& col = input(1)->value;
    if (Matrix* slot = context.slot(input(1)))
      accumulate(*slot, grad.cwiseProduct(a).rowwise().sum());
    if (Matrix* slot = context.slot(input(0)))
      accumulate(*slot, grad.array().colwise() * col.col(0).array());
  }
};

// ---------------------------------------------------------------------------------------
// Elementwise functions

class SigmoidNode final : public Node {
 public:
  void backward(BackwardContext& context) override {
    if (Matrix* slot = context.slot(input(0)))
      accumulate(*slot, grad.array() * value.array() * (1.0f - value.array()));
  }
};

class ExpNode final : public Node {
 public:
  void backward(BackwardContext& context) override {
    if (Matrix* slot = context.slot(input(0))) accumulate(*slot, grad.cwiseProduct(value));
  }
};

class LogNode final : public Node {
 public:
  void backward(BackwardContext& context) override {
    if (Matrix* slot = context.slot(input(0)))
      accumulate(*slot, grad.array() / input(0)->value.array());
  }
};

class TanhNode final : public Node {
 public:
  void backward(BackwardContext& context) override {
    if (Matrix* slot = context.slot(input(0)))
      accumulate(*slot, grad.array() * (1.0f - value.array().square()));
  }
};

class ReluNode final : public Node {
 public:
  void backward(BackwardContext& context) override {
    if (Matrix* slot = context.slot(input(0)))
      accumulate(*slot, (input(0)->value.array() > 0.0f).select(grad.array(), 0.0f));
  }
};

constexpr float kGeluScale = 0.7978845608028654f;  // sqrt(2 / pi)
constexpr float kGeluCubic = 0.044715f;

class GeluNode final : public Node {
 public:
  explicit GeluNode(Array tanh_inner) : tanh_inner_(std::move(tanh_inner)) {}
  void backward(BackwardContext& context) override {
    if (Matrix* slot = context.slot(input(0))) {
      const auto x = input(0)->value.array();
      const auto& t = tanh_inner_;
      accumulate(*slot, grad.array() * (0.5f * (1.0f + t) + 0.5f * x * (1.0f - t.square()) * kGeluScale *
                                                                 (1.0f + 3.0f * kGeluCubic * x.square())));
    }
  }
  void release() override {
    tanh_inner_ = Array();
    Node::release();
  }

 private:
  Array tanh_inner_;  // tanh(sqrt(2/pi) (x + 0.044715 x^3))
};

class SquareNode final : public Node {
 public:
  void backward(BackwardContext& context) override {
    if (Matrix* slot = context.slot(input(0)))
      accumulate(*slot, 2.0f * grad.array() * input(0)->value.array());
  }
};

class AbsNode final : public Node {
 public:
  void backward(BackwardContext& context) override {
    if (Matrix* slot = context.slot(input(0)))
      accumulate(*slot, grad.array() * input(0)->value.array().sign());
  }
};

class SoftplusNode final : public Node {
 public:
  void backward(BackwardContext& context) override {
    if (Matrix* slot = context.slot(input(0)))
      accumulate(*slot, grad.array() * input(0)->value.array().logistic());
  }
};

// ---------------------------------------------------------------------------------------
// Reductions

class SumNode final : public Node {
 public:
  explicit SumNode(float factor) : factor_(factor) {}  // 1 for sum, 1 / n for mean
  void backward(BackwardContext& context) override {
    if (Matrix* slot = context.slot(input(0))) {
      const Matrix& a = input(0)->value;
      accumulate(*slot, Matrix::Constant(a.rows(), a.cols(), grad(0, 0) * factor_));
    }
  }

 private:
  float factor_;
};

class SumRowsNode final : public Node {
 public:
  void backward(BackwardContext& context) override {
    if (Matrix* slot = context.slot(input(0))) {
      const Eigen::Index rows = input(0)->value.rows();
      if (slot->size() == 0) {
        *slot = grad.replicate(rows, 1);
      } else {
        slot->rowwise() += grad.row(0);
      }
    }
  }
};

class SumColsNode final : public Node {
 public:
  void backward(BackwardContext& context) override {
    if (Matrix* slot = context.slot(input(0))) {
      const Eigen::Index cols = input(0)->value.cols();
      if (slot->size() == 0) {
        *slot = grad.replicate(1, cols);
      } else {
        slot->colwise() += grad.col(0);
      }
    }
  }
};

// ---------------------------------------------------------------------------------------
// Structure

class ConcatColsNode final : public Node {
 public:
  void backward(BackwardContext& context) override {
    Eigen::Index offset = 0;
    for (const auto& part : many_inputs) {
      const Eigen::Index cols = part->value.cols();
      if (Matrix* slot = context.slot(part)) accumulate(*slot, grad.middleCols(offset, cols));
      offset += cols;
    }
  }
};

class ConcatRowsNode final : public Node {
 public:
  void backward(BackwardContext& context) override {
    Eigen::Index offset = 0;
    for (const auto& part : many_inputs) {
      const Eigen::Index rows = part->value.rows();
      if (Matrix* slot = context.slot(part)) accumulate(*slot, grad.middleRows(offset, rows));
      offset += rows;
    }
  }
};

class SliceColsNode final : public Node {
 public:
  explicit SliceColsNode(Eigen::Index start) : start_(start) {}
  void backward(BackwardContext& context) override {
    if (Matrix* slot = context.slot(input(0))) {
      const Matrix& a = input(0)->value;
      zero_filled(*slot, a.rows(), a.cols()).middleCols(start_, grad.cols()) += grad;
    }
  }

 private:
  Eigen::Index start_;
};

class SliceRowsNode final : public Node {
 public:
  explicit SliceRowsNode(Eigen::Index start) : start_(start) {}
  void backward(BackwardContext& context) override {
    if (Matrix* slot = context.slot(input(0))) {
      const Matrix& a = input(0)->value;
      zero_filled(*slot, a.rows(), a.cols()).middleRows(start_, grad.rows()) += grad;
    }
  }

 private:
  Eigen::Index start_;
};

class GatherRowsNode final : public Node {
 public:
  explicit GatherRowsNode(std::vector<Eigen::Index> indices) : indices_(std::move(indices)) {}
  void backward(BackwardContext& context) override {
    if (Matrix* slot = context.slot(input(0))) {
      const Matrix& table = input(0)->value;
      Matrix& target = zero_filled(*slot, table.rows(), table.cols());
      for (std::size_t i = 0; i < indices_.size(); ++i)
        target.row(indices_[i]) += grad.row(static_cast<Eigen::Index>(i));
    }
  }
  void release() override {
    indices_ = {};
    Node::release();
  }

 private:
  std::vector<Eigen::Index> indices_;
};

// ---------------------------------------------------------------------------------------
// Softmax, layer norm, inverse

class SoftmaxRowsNode final : public Node {
 public:
  // d a = y .* (g - rowsum(g .* y)); masked entries have y = 0 and get no gradient.
  void backward(BackwardContext& context) override {
    if (Matrix* slot = context.slot(input(0))) {
      const Eigen::VectorXf dot = grad.cwiseProduct(value).rowwise().sum();
      accumulate(*slot, value.array() * (grad.colwise() - dot).array());
    }
  }
};

// Saves the attention weights, rows x (heads x offsets), 0 where an offset reaches before
// the sequence. Backward, per row and head, with g the output's gradient:
//   da_o = g . v_{t-o},  ds_o = a_o (da_o - sum_o a_o da_o),
//   dq_t += sum_o ds_o k_{t-o} / sqrt(hw),  dk_{t-o} += ds_o q_t / sqrt(hw),
//   dv_{t-o} += a_o g,  dbias[h, min(o, last)] += ds_o.
class LocalAttentionNode final : public Node {
 public:
  LocalAttentionNode(Matrix weights, int frames, int heads, int offsets)
      : weights_(std::move(weights)), frames_(frames), heads_(heads), offsets_(offsets) {}

  void backward(BackwardContext& context) override {
    const Matrix& x = input(0)->value;
    const Eigen::Index bias_columns = input(1)->value.cols();
    Matrix* d_qkv = context.slot(input(0));
    Matrix* d_bias = context.slot(input(1));
    if (!d_qkv && !d_bias) return;
    const Eigen::Index rows = x.rows(), width = x.cols() / 3, hw = width / heads_;
    const float inverse_sqrt = 1.0f / std::sqrt(static_cast<float>(hw));
    Matrix dx = Matrix::Zero(rows, x.cols());
    Matrix db = Matrix::Zero(heads_, bias_columns);
    std::vector<float> ds(static_cast<size_t>(offsets_));
    for (Eigen::Index r = 0; r < rows; ++r) {
      const int valid = std::min<int>(static_cast<int>(r % frames_), offsets_ - 1) + 1;
      for (int h = 0; h < heads_; ++h) {
        const Eigen::Index q0 = h * hw, k0 = width + h * hw, v0 = 2 * width + h * hw;
        const auto g = grad.row(r).segment(q0, hw);
        const float* a = weights_.row(r).data() + h * offsets_;
        float dot = 0.0f;
        for (int o = 0; o < valid; ++o) {
          ds[size_t(o)] = g.dot(x.row(r - o).segment(v0, hw));
          dot += a[o] * ds[size_t(o)];
        }
        for (int o = 0; o < valid; ++o) {
          const float d = a[o] * (ds[size_t(o)] - dot);
          dx.row(r).segment(q0, hw) += (d * inverse_sqrt) * x.row(r - o).segment(k0, hw);
          dx.row(r - o).segment(k0, hw) += (d * inverse_sqrt) * x.row(r).segment(q0, hw);
          dx.row(r - o).segment(v0, hw) += a[o] * g;
          db(h, std::min<Eigen::Index>(o, bias_columns - 1)) += d;
        }
      }
    }
    if (d_qkv) accumulate_moved(*d_qkv, dx);
    if (d_bias) accumulate_moved(*d_bias, db);
  }
  void release() override {
    weights_ = Matrix();
    Node::release();
  }

 private:
  Matrix weights_;
  int frames_, heads_, offsets_;
};

class LayerNormNode final : public Node {
 public:
  LayerNormNode(Array normalized, Eigen::VectorXf inverse_std)
      : normalized_(std::move(normalized)), inverse_std_(std::move(inverse_std)) {}

  void backward(BackwardContext& context) override {
    const Matrix& gamma = input(1)->value;
    if (Matrix* slot = context.slot(input(2))) accumulate(*slot, grad.colwise().sum());
    if (Matrix* slot = context.slot(input(1)))
      accumulate(*slot, (grad.array() * normalized_).matrix().colwise().sum());
    if (Matrix* slot = context.slot(input(0))) {
      const Array d_normalized = grad.array().rowwise() * gamma.row(0).array();
      const Eigen::ArrayXf mean_d = d_normalized.rowwise().mean();
      const Eigen::ArrayXf mean_d_normalized = (d_normalized * normalized_).rowwise().mean();
      accumulate(*slot, ((d_normalized.colwise() - mean_d) - normalized_.colwise() * mean_d_normalized)
                            .colwise() *
                        inverse_std_.array());
    }
  }
  void release() override {
    normalized_ = Array();
    inverse_std_ = Eigen::VectorXf();
    Node::release();
  }

 private:
  Array normalized_;             // (a - mean) / std, per row
  Eigen::VectorXf inverse_std_;  // 1 / sqrt(variance + eps), per row
};

class InverseNode final : public Node {
 public:
  // d a = -a^{-T} g a^{-T}, with a^{-1} the value.
  void backward(BackwardContext& context) override {
    if (Matrix* slot = context.slot(input(0))) {
      Matrix left(value.cols(), grad.cols());
      left.noalias() = value.transpose() * grad;
      accumulate_product(*slot, -left, value.transpose());
    }
  }
};

template <class OpNode>
Var concat(const char* op, const std::vector<Var>& parts, bool side_by_side) {
  if (parts.empty()) shape_error(op, "no parts");
  const Matrix& first = value_of(op, parts.front());
  Eigen::Index total = 0;
  bool any_recorded = false;
  for (const Var& part : parts) {
    const Matrix& v = value_of(op, part);
    if (side_by_side ? v.rows() != first.rows() : v.cols() != first.cols())
      shape_error(op, std::string(side_by_side ? "rows" : "columns") + " differ: " + shape_of(first) +
                          " and " + shape_of(v));
    total += side_by_side ? v.cols() : v.rows();
    any_recorded = any_recorded || Access::node(part)->kind != NodeKind::constant;
  }
  Matrix out = side_by_side ? Matrix(first.rows(), total) : Matrix(total, first.cols());
  Eigen::Index offset = 0;
  for (const Var& part : parts) {
    const Matrix& v = part.value();
    if (side_by_side) {
      out.middleCols(offset, v.cols()) = v;
      offset += v.cols();
    } else {
      out.middleRows(offset, v.rows()) = v;
      offset += v.rows();
    }
  }
  if (!t_grad_enabled || !any_recorded) return constant_result(std::move(out));
  auto node = std::make_shared<OpNode>();
  node->kind = NodeKind::operation;
  node->value = std::move(out);
  node->many_inputs.reserve(parts.size());
  for (const Var& part : parts) node->many_inputs.push_back(Access::node(part));
  return Access::wrap(std::move(node));
}

void check_slice(const char* op, Eigen::Index start, Eigen::Index count, Eigen::Index extent,
                 const Matrix& a) {
  if (start < 0 || count < 0 || start + count > extent)
    shape_error(op, "start " + std::to_string(start) + ", count " + std::to_string(count) +
                        " out of range for " + shape_of(a));
}

std::vector<std::shared_ptr<Node>> topological_order(const std::shared_ptr<Node>& root) {
  struct Frame {
    const std::shared_ptr<Node>* node;
    std::size_t next_input;
  };
  std::vector<std::shared_ptr<Node>> order;  // parents before children
  std::vector<Frame> stack;
  root->visited = true;
  stack.push_back({&root, 0});
  try {
    while (!stack.empty()) {
      Frame& frame = stack.back();
      const auto inputs = (*frame.node)->inputs();
      if (frame.next_input < inputs.size()) {
        const std::shared_ptr<Node>& input = inputs[frame.next_input++];
        if (input->kind != NodeKind::operation) continue;
        if (input->released)
          throw UsageError("backward: the graph was already differentiated (and freed) by an earlier "
                           "backward(); sum the losses and call backward() once");
        if (input->visited) continue;
        input->visited = true;
        stack.push_back({&input, 0});
      } else {
        order.push_back(*frame.node);
        stack.pop_back();
      }
    }
  } catch (...) {
    for (const auto& node : order) node->visited = false;
    for (const auto& frame : stack) (*frame.node)->visited = false;
    throw;
  }
  return order;
}

void run_backward(const Var& loss, GradientBuffer* buffer) {
  if (!loss.defined()) throw UsageError("backward: the loss is an empty Var");
  const std::shared_ptr<Node>& root = Access::node(loss);
  if (root->value.rows() != 1 || root->value.cols() != 1)
    throw UsageError("backward: the loss must be 1 x 1, got " + shape_of(root->value));
  if (root->kind == NodeKind::constant)
    throw UsageError("backward: the loss does not depend on any parameter through recorded ops "
                     "(computed under NoGradGuard, or from constants only)");
  BackwardContext context{buffer};
  if (root->kind == NodeKind::parameter) {
    accumulate(*context.slot(root), Matrix::Ones(1, 1));
    return;
  }
  if (root->released)
    throw UsageError("backward: the graph was already differentiated (and freed) by an earlier "
                     "backward(); sum the losses and call backward() once");
  std::vector<std::shared_ptr<Node>> order = topological_order(root);
  root->grad = Matrix::Ones(1, 1);
  // Children before parents; each node is released (and freed unless held elsewhere) as soon
  // as its gradient has been pushed, so memory shrinks during the pass.
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    Node& node = **it;
    if (node.grad.size() != 0) node.backward(context);
    node.release();
    it->reset();
  }
}

}  // namespace

// -----------------------------------------------------------------------------------------
// Var, leaves, buffers, grad mode

const Matrix& Var::value() const {
  if (!node_) throw UsageError("Var::value: empty Var");
  return node_->value;
}

bool Var::requires_grad() const { return node_ && node_->kind != NodeKind::constant; }

bool Var::is_parameter() const { return node_ && node_->kind == NodeKind::parameter; }

Matrix& Var::grad() const {
  if (!is_parameter()) throw UsageError("Var::grad: only parameters keep a gradient");
  if (node_->grad.size() == 0) node_->grad.setZero(node_->value.rows(), node_->value.cols());
  return node_->grad;
}

void Var::zero_grad() const {
  if (!is_parameter()) throw UsageError("Var::zero_grad: only parameters keep a gradient");
  node_->grad.setZero();
}

Matrix& Var::mutable_value() const {
  if (!node_ || node_->kind == NodeKind::operation)
    throw UsageError("Var::mutable_value: only leaves (parameters, constants) can be changed");
  return node_->value;
}

Var constant(Matrix value) { return constant_result(std::move(value)); }

Var parameter(Matrix value) {
  return Access::wrap(std::make_shared<Node>(NodeKind::parameter, std::move(value)));
}

const Matrix* GradientBuffer::find(const Var& parameter) const {
  if (!parameter.defined()) return nullptr;
  const auto it = entries_.find(Access::node(parameter).get());
  if (it == entries_.end() || it->second.grad.size() == 0) return nullptr;
  return &it->second.grad;
}

void GradientBuffer::add_to_parameter_grads() const {
  for (const auto& [key, entry] : entries_)
    if (entry.grad.size() != 0) accumulate(entry.parameter->grad, entry.grad);
}

void GradientBuffer::add(const GradientBuffer& other) {
  for (const auto& [key, entry] : other.entries_)
    if (entry.grad.size() != 0) accumulate(Access::buffer_slot(*this, entry.parameter), entry.grad);
}

void backward(const Var& loss) { run_backward(loss, nullptr); }

void backward(const Var& loss, GradientBuffer& buffer) { run_backward(loss, &buffer); }

void keep_freed_memory() {
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_TOP_PAD, 256 << 20);
}

bool grad_enabled() { return t_grad_enabled; }

NoGradGuard::NoGradGuard() : previous_(t_grad_enabled) { t_grad_enabled = false; }

NoGradGuard::~NoGradGuard() { t_grad_enabled = previous_; }

std::size_t graph_size(const Var& var) {
  if (!var.defined()) return 0;
  std::unordered_set<const Node*> seen;
  std::vector<const Node*> stack{Access::node(var).get()};
  seen.insert(stack.back());
  while (!stack.empty()) {
    const Node* node = stack.back();
    stack.pop_back();
    for (const auto& input : node->inputs())
      if (seen.insert(input.get()).second) stack.push_back(input.get());
  }
  return seen.size();
}

// -----------------------------------------------------------------------------------------
// Ops

Var matmul(const Var& a, const Var& b) {
  const Matrix& av = value_of("matmul", a);
  const Matrix& bv = value_of("matmul", b);
  if (av.cols() != bv.rows()) shape_error("matmul", "cannot multiply " + shape_of(av) + " by " + shape_of(bv));
  Matrix out(av.rows(), bv.cols());
  out.noalias() = av * bv;
  return result<MatmulNode>(std::move(out), {&a, &b});
}

Var matmul_nt(const Var& a, const Var& b) {
  const Matrix& av = value_of("matmul_nt", a);
  const Matrix& bv = value_of("matmul_nt", b);
  if (av.cols() != bv.cols())
    shape_error("matmul_nt", "cannot multiply " + shape_of(av) + " by the transpose of " + shape_of(bv));
  Matrix out(av.rows(), bv.rows());
  out.noalias() = av * bv.transpose();
  return result<MatmulNtNode>(std::move(out), {&a, &b});
}

Var matmul_tn(const Var& a, const Var& b) {
  const Matrix& av = value_of("matmul_tn", a);
  const Matrix& bv = value_of("matmul_tn", b);
  if (av.rows() != bv.rows())
    shape_error("matmul_tn", "cannot multiply the transpose of " + shape_of(av) + " by " + shape_of(bv));
  Matrix out(av.cols(), bv.cols());
  out.noalias() = av.transpose() * bv;
  return result<MatmulTnNode>(std::move(out), {&a, &b});
}

Var transpose(const Var& a) {
  return result<TransposeNode>(value_of("transpose", a).transpose(), {&a});
}

Var add(const Var& a, const Var& b) {
  const Matrix& av = value_of("add", a);
  const Matrix& bv = value_of("add", b);
  require_same_shape("add", av, bv);
  return result<AddNode>(av + bv, {&a, &b});
}

Var sub(const Var& a, const Var& b) {
  const Matrix& av = value_of("sub", a);
  const Matrix& bv = value_of("sub", b);
  require_same_shape("sub", av, bv);
  return result<SubNode>(av - bv, {&a, &b});
}

Var mul(const Var& a, const Var& b) {
  const Matrix& av = value_of("mul", a);
  const Matrix& bv = value_of("mul", b);
  require_same_shape("mul", av, bv);
  return result<MulNode>(av.cwiseProduct(bv), {&a, &b});
}

Var div(const Var& a, const Var& b) {
  const Matrix& av = value_of("div", a);
  const Matrix& bv = value_of("div", b);
  require_same_shape("div", av, bv);
  return result<DivNode>(av.cwiseQuotient(bv), {&a, &b});
}

Var scale(const Var& a, float factor) {
  return result<ScaleNode>(value_of("scale", a) * factor, {&a}, factor);
}

Var add_scalar(const Var& a, float offset) {
  return result<PassThroughNode>(value_of("add_scalar", a).array() + offset, {&a});
}

namespace {

void require_row(const char* op, const Matrix& a, const Matrix& row) {
  if (row.rows() != 1 || row.cols() != a.cols())
    shape_error(op, "row must be [1 x " + std::to_string(a.cols()) + "] for " + shape_of(a) + ", got " +
                        shape_of(row));
}

void require_col(const char* op, const Matrix& a, const Matrix& col) {
  if (col.cols() != 1 || col.rows() != a.rows())
    shape_error(op, "col must be [" + std::to_string(a.rows()) + " x 1] for " + shape_of(a) + ", got " +
                        shape_of(col));
}

}  // namespace

Var add_row(const Var& a, const Var& row) {
  const Matrix& av = value_of("add_row", a);
  const Matrix& rv = value_of("add_row", row);
  require_row("add_row", av, rv);
  return result<AddRowNode>(av.rowwise() + rv.row(0), {&a, &row});
}

Var mul_row(const Var& a, const Var& row) {
  const Matrix& av = value_of("mul_row", a);
  const Matrix& rv = value_of("mul_row", row);
  require_row("mul_row", av, rv);
  return result<MulRowNode>(av.array().rowwise() * rv.row(0).array(), {&a, &row});
}

Var add_col(const Var& a, const Var& col) {
  const Matrix& av = value_of("add_col", a);
  const Matrix& cv = value_of("add_col", col);
  require_col("add_col", av, cv);
  return result<AddColNode>(av.colwise() + cv.col(0), {&a, &col});
}

Var mul_col(const Var& a, const Var& col) {
  const Matrix& av = value_of("mul_col", a);
  const Matrix& cv = value_of("mul_col", col);
  require_col("mul_col", av, cv);
  return result<MulColNode>(av.array().colwise() * cv.col(0).array(), {&a, &col});
}

Var sigmoid(const Var& a) { return result<SigmoidNode>(value_of("sigmoid", a).array().logistic(), {&a}); }

Var exp(const Var& a) { return result<ExpNode>(value_of("exp", a).array().exp(), {&a}); }

Var log(const Var& a) { return result<LogNode>(value_of("log", a).array().log(), {&a}); }

Var tanh(const Var& a) { return result<TanhNode>(value_of("tanh", a).array().tanh(), {&a}); }

Var relu(const Var& a) { return result<ReluNode>(value_of("relu", a).cwiseMax(0.0f), {&a}); }

Var gelu(const Var& a) {
  const auto x = value_of("gelu", a).array();
  Array tanh_inner = (kGeluScale * (x + kGeluCubic * x.cube())).tanh();
  Matrix out = 0.5f * x * (1.0f + tanh_inner);
  return result<GeluNode>(std::move(out), {&a}, std::move(tanh_inner));
}

Var square(const Var& a) { return result<SquareNode>(value_of("square", a).array().square(), {&a}); }

Var abs(const Var& a) { return result<AbsNode>(value_of("abs", a).cwiseAbs(), {&a}); }

Var softplus(const Var& a) {
  const auto x = value_of("softplus", a).array();
  return result<SoftplusNode>(x.max(0.0f) + (-x.abs()).exp().log1p(), {&a});
}

Var sum(const Var& a) {
  Matrix out(1, 1);
  out(0, 0) = value_of("sum", a).sum();
  return result<SumNode>(std::move(out), {&a}, 1.0f);
}

Var mean(const Var& a) {
  const Matrix& av = value_of("mean", a);
  if (av.size() == 0) shape_error("mean", "of an empty matrix " + shape_of(av));
  Matrix out(1, 1);
  out(0, 0) = av.mean();
  return result<SumNode>(std::move(out), {&a}, 1.0f / static_cast<float>(av.size()));
}

Var sum_rows(const Var& a) { return result<SumRowsNode>(value_of("sum_rows", a).colwise().sum(), {&a}); }

Var sum_cols(const Var& a) { return result<SumColsNode>(value_of("sum_cols", a).rowwise().sum(), {&a}); }

Var concat_cols(const std::vector<Var>& parts) { return concat<ConcatColsNode>("concat_cols", parts, true); }

Var concat_rows(const std::vector<Var>& parts) { return concat<ConcatRowsNode>("concat_rows", parts, false); }

Var slice_cols(const Var& a, Eigen::Index start, Eigen::Index count) {
  const Matrix& av = value_of("slice_cols", a);
  check_slice("slice_cols", start, count, av.cols(), av);
  return result<SliceColsNode>(av.middleCols(start, count), {&a}, start);
}

Var slice_rows(const Var& a, Eigen::Index start, Eigen::Index count) {
  const Matrix& av = value_of("slice_rows", a);
  check_slice("slice_rows", start, count, av.rows(), av);
  return result<SliceRowsNode>(av.middleRows(start, count), {&a}, start);
}

Var gather_rows(const Var& table, std::vector<Eigen::Index> indices) {
  const Matrix& tv = value_of("gather_rows", table);
  Matrix out(static_cast<Eigen::Index>(indices.size()), tv.cols());
  for (std::size_t i = 0; i < indices.size(); ++i) {
    const Eigen::Index index = indices[i];
    if (index < 0 || index >= tv.rows())
      shape_error("gather_rows", "indices[" + std::to_string(i) + "] = " + std::to_string(index) +
                                     " out of range for a table of " + std::to_string(tv.rows()) + " rows");
    out.row(static_cast<Eigen::Index>(i)) = tv.row(index);
  }
  return result<GatherRowsNode>(std::move(out), {&table}, std::move(indices));
}

Var softmax_rows(const Var& scores) {
  const Matrix& sv = value_of("softmax_rows", scores);
  if (sv.cols() == 0) shape_error("softmax_rows", "rows without entries: " + shape_of(sv));
  const Eigen::VectorXf row_max = sv.rowwise().maxCoeff();
  Matrix out = (sv.colwise() - row_max).array().exp();
  const Eigen::VectorXf inverse_sum = out.rowwise().sum().cwiseInverse();
  out.array().colwise() *= inverse_sum.array();
  return result<SoftmaxRowsNode>(std::move(out), {&scores});
}

Var softmax_rows(const Var& scores, const Matrix& mask) {
  const Matrix& sv = value_of("softmax_rows", scores);
  if (mask.rows() != sv.rows() || mask.cols() != sv.cols())
    shape_error("softmax_rows", "mask " + shape_of(mask) + " for scores " + shape_of(sv));
  constexpr float kMasked = -std::numeric_limits<float>::infinity();
  Eigen::VectorXf row_max(sv.rows());
  for (Eigen::Index r = 0; r < sv.rows(); ++r) {
    bool any_kept = false;
    float best = kMasked;
    for (Eigen::Index c = 0; c < sv.cols(); ++c) {
      const float m = mask(r, c);
      if (m == 0.0f) {
        any_kept = true;
        best = std::max(best, sv(r, c));
      } else if (m != kMasked) {
        shape_error("softmax_rows", "mask(" + std::to_string(r) + ", " + std::to_string(c) + ") = " +
                                        std::to_string(m) + ": a mask holds only 0 and -inf");
      }
    }
    if (!any_kept) shape_error("softmax_rows", "row " + std::to_string(r) + " is masked out entirely");
    row_max(r) = best;
  }
  // exp(-inf) is not exactly 0 in Eigen's vectorised exp: select it.
  Matrix out = (mask.array() == 0.0f).select((sv.colwise() - row_max).array().exp(), 0.0f);
  const Eigen::VectorXf inverse_sum = out.rowwise().sum().cwiseInverse();
  out.array().colwise() *= inverse_sum.array();
  return result<SoftmaxRowsNode>(std::move(out), {&scores});
}

Var local_attention(const Var& qkv, const Var& position_bias, int frames_per_sequence, int heads, int window) {
  const Matrix& x = value_of("local_attention", qkv);
  const Matrix& bias = value_of("local_attention", position_bias);
  const Eigen::Index rows = x.rows(), width = x.cols() / 3;
  if (heads < 1 || frames_per_sequence < 1 || window < 0 || x.cols() % 3 || width % heads ||
      rows % frames_per_sequence || bias.rows() != heads || bias.cols() < 1)
    shape_error("local_attention", "qkv " + shape_of(x) + " and position_bias " + shape_of(bias) + " do not fit " +
                                       std::to_string(heads) + " heads and sequences of " +
                                       std::to_string(frames_per_sequence) + " frames");
  const Eigen::Index hw = width / heads;
  const int offsets = std::min(window, frames_per_sequence - 1) + 1;
  const float inverse_sqrt = 1.0f / std::sqrt(static_cast<float>(hw));
  Matrix out = Matrix::Zero(rows, width);
  Matrix weights = Matrix::Zero(rows, heads * offsets);
  for (Eigen::Index r = 0; r < rows; ++r) {
    const int valid = std::min<int>(static_cast<int>(r % frames_per_sequence), offsets - 1) + 1;
    for (int h = 0; h < heads; ++h) {
      const Eigen::Index q0 = h * hw, k0 = width + h * hw, v0 = 2 * width + h * hw;
      float* a = weights.row(r).data() + h * offsets;
      float best = -std::numeric_limits<float>::infinity();
      for (int o = 0; o < valid; ++o) {
        a[o] = x.row(r).segment(q0, hw).dot(x.row(r - o).segment(k0, hw)) * inverse_sqrt +
               bias(h, std::min<Eigen::Index>(o, bias.cols() - 1));
        best = std::max(best, a[o]);
      }
      float total = 0.0f;
      for (int o = 0; o < valid; ++o) total += (a[o] = std::exp(a[o] - best));
      for (int o = 0; o < valid; ++o) {
        a[o] /= total;
        out.row(r).segment(q0, hw) += a[o] * x.row(r - o).segment(v0, hw);
      }
    }
  }
  return result<LocalAttentionNode>(std::move(out), {&qkv, &position_bias}, std::move(weights), frames_per_sequence,
                                    heads, offsets);
}

Var layer_norm_rows(const Var& a, const Var& gamma, const Var& beta, float eps) {
  const Matrix& av = value_of("layer_norm_rows", a);
  const Matrix& gv = value_of("layer_norm_rows", gamma);
  const Matrix& bv = value_of("layer_norm_rows", beta);
  require_row("layer_norm_rows (gamma)", av, gv);
  require_row("layer_norm_rows (beta)", av, bv);
  if (!(eps > 0.0f)) shape_error("layer_norm_rows", "eps must be > 0, got " + std::to_string(eps));
  if (av.cols() == 0) shape_error("layer_norm_rows", "rows without entries: " + shape_of(av));
  const Eigen::ArrayXf row_mean = av.rowwise().mean();
  Array normalized = av.array().colwise() - row_mean;
  Eigen::VectorXf inverse_std = (normalized.square().rowwise().mean() + eps).rsqrt();
  normalized.colwise() *= inverse_std.array();
  Matrix out = (normalized.rowwise() * gv.row(0).array()).rowwise() + bv.row(0).array();
  return result<LayerNormNode>(std::move(out), {&a, &gamma, &beta}, std::move(normalized),
                               std::move(inverse_std));
}

Var inverse(const Var& a) {
  const Matrix& av = value_of("inverse", a);
  if (av.rows() != av.cols()) shape_error("inverse", "of a non-square matrix " + shape_of(av));
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(av.cast<double>());
  if (!lu.isInvertible()) throw InputError("inverse: the " + shape_of(av) + " matrix is singular");
  const Eigen::MatrixXd inverse_value = lu.inverse();
  return result<InverseNode>(inverse_value.cast<float>(), {&a});
}

}  // namespace svr::ad
