// Reverse-mode automatic differentiation over row-major float matrices: the layer the flow
// model is written in and trained with.
//
// Contract
// - Every value is a Matrix (float32, row-major). A Var is a shared handle to one node of
//   the graph; copying a Var never copies its matrix, and const applies to the handle, as
//   with std::shared_ptr.
// - Leaves: constant() has no gradient; parameter() is trainable and its grad() accumulates
//   over backward() calls until zero_grad(). Every op below is differentiable in each of its
//   Var arguments (abs at 0 and relu at 0 take the subgradient 0); its Matrix, float and
//   index arguments are constants.
// - No implicit broadcasting. Elementwise ops need equal shapes; a broadcast is spelled out
//   in the op's name: *_row takes a 1 x cols row applied to every row, *_col a rows x 1
//   column applied to every column.
// - Shapes and indices are checked when an op is called (svr::UsageError naming the op and
//   the shapes); backward() never fails for shape reasons. Numeric domains are not checked:
//   log(0) is -inf, as in IEEE arithmetic.
// - backward(loss) takes a 1 x 1 loss and then frees the intermediate nodes it went through,
//   so a graph is differentiated once: backward through it again is a UsageError (sum the
//   losses first). The values of Vars you still hold stay readable.
// - Grad mode is per thread. Under NoGradGuard, and whenever no input of an op needs a
//   gradient, an op computes its value only and records no parents.
// - Threading: a graph (the nodes built by ops) belongs to one thread at a time. Parameters
//   and constants may be read by graphs on several threads at once provided each thread
//   calls backward(loss, its own GradientBuffer) rather than backward(loss); the buffers are
//   then added into the parameters' grads on one thread (see GradientBuffer). Do not change
//   a parameter's value while a graph that uses it is alive on any thread.
#pragma once

#include <cstddef>
#include <memory>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

namespace svr::ad {

using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

namespace detail {
class Node;
struct Access;
}  // namespace detail

class Var {
 public:
  // An empty handle: only assignable and testable with defined().
  Var() = default;

  bool defined() const { return node_ != nullptr; }
  const Matrix& value() const;
  Eigen::Index rows() const { return value().rows(); }
  Eigen::Index cols() const { return value().cols(); }
  // False for constants and for results computed without recording (NoGradGuard).
  bool requires_grad() const;
  bool is_parameter() const;

  // Parameters only (UsageError otherwise): the accumulated gradient, zeros until the first
  // backward() reaches the parameter.
  Matrix& grad() const;
  void zero_grad() const;
  // Leaves only (parameters and constants): for optimisers, initialisation and loading.
  // Changing it invalidates the graphs built from it that are still alive.
  Matrix& mutable_value() const;

 private:
  friend struct detail::Access;
  explicit Var(std::shared_ptr<detail::Node> node) : node_(std::move(node)) {}
  std::shared_ptr<detail::Node> node_;
};

Var constant(Matrix value);
Var parameter(Matrix value);

// Gradients of parameters collected by one thread's backward(loss, buffer), instead of in the
// parameters themselves, so that several threads can differentiate graphs over the same
// parameters at once. Data-parallel training on two threads:
//
//   GradientBuffer first, second;
//   std::thread worker([&] { backward(loss_of(batch_half(0)), first); });
//   backward(loss_of(batch_half(1)), second);
//   worker.join();
//   first.add_to_parameter_grads();   // on one thread, after the join
//   second.add_to_parameter_grads();
//   optimizer.step();
//
// A buffer is used by one thread at a time; it keeps its parameters alive.
class GradientBuffer {
 public:
  // The gradient collected for `parameter`, or nullptr when no backward() reached it.
  const Matrix* find(const Var& parameter) const;
  // Adds every collected gradient into its parameter's grad().
  void add_to_parameter_grads() const;
  // Adds another buffer's gradients into this one.
  void add(const GradientBuffer& other);
  void clear() { entries_.clear(); }
  std::size_t size() const { return entries_.size(); }

 private:
  friend struct detail::Access;
  struct Entry {
    std::shared_ptr<detail::Node> parameter;
    Matrix grad;  // empty: nothing accumulated yet
  };
  std::unordered_map<const detail::Node*, Entry> entries_;
};

// d loss / d p for every parameter p the loss depends on, added into p.grad(). `loss` must
// be 1 x 1 and require grad. Linear in the size of the graph.
void backward(const Var& loss);
// The same, with the parameters' gradients added into `buffer` instead; parameters are
// then only read, never written.
void backward(const Var& loss, GradientBuffer& buffer);

// Every op allocates its result and backward frees it: with glibc's defaults each large
// matrix is a fresh mmap and munmap, which made training four times slower (measured). A
// tool that trains or samples calls this once at start to keep freed memory for reuse.
void keep_freed_memory();

// Grad mode of the calling thread; NoGradGuard turns it off for its lifetime (nestable).
bool grad_enabled();
class NoGradGuard {
 public:
  NoGradGuard();
  ~NoGradGuard();
  NoGradGuard(const NoGradGuard&) = delete;
  NoGradGuard& operator=(const NoGradGuard&) = delete;

 private:
  bool previous_;
};

// Number of distinct nodes reachable from `var` through recorded parents, itself and leaves
// included (1 for a leaf or an unrecorded result). For tests and debugging.
std::size_t graph_size(const Var& var);

// Products.
Var matmul(const Var& a, const Var& b);     // a * b
Var matmul_nt(const Var& a, const Var& b);  // a * b^T
Var matmul_tn(const Var& a, const Var& b);  // a^T * b
Var transpose(const Var& a);

// Elementwise, equal shapes.
Var add(const Var& a, const Var& b);
Var sub(const Var& a, const Var& b);
Var mul(const Var& a, const Var& b);
Var div(const Var& a, const Var& b);
Var scale(const Var& a, float factor);
Var add_scalar(const Var& a, float offset);

// Broadcasts: `row` is 1 x a.cols(), `col` is a.rows() x 1.
Var add_row(const Var& a, const Var& row);
Var mul_row(const Var& a, const Var& row);
Var add_col(const Var& a, const Var& col);
Var mul_col(const Var& a, const Var& col);

// Elementwise functions.
Var sigmoid(const Var& a);
Var exp(const Var& a);
Var log(const Var& a);
Var tanh(const Var& a);
Var relu(const Var& a);
Var gelu(const Var& a);  // 0.5 x (1 + tanh(sqrt(2/pi) (x + 0.044715 x^3)))
Var square(const Var& a);
Var abs(const Var& a);
Var softplus(const Var& a);  // log(1 + e^x), without overflow

// Reductions.
Var sum(const Var& a);       // 1 x 1
Var mean(const Var& a);      // 1 x 1; a must not be empty
Var sum_rows(const Var& a);  // sums over the rows: 1 x cols
Var sum_cols(const Var& a);  // sums over the columns: rows x 1

// Structure. Concatenations need at least one part; slices need start, count >= 0 and
// start + count within the matrix.
Var concat_cols(const std::vector<Var>& parts);  // side by side: equal rows
Var concat_rows(const std::vector<Var>& parts);  // stacked: equal cols
Var slice_cols(const Var& a, Eigen::Index start, Eigen::Index count);
Var slice_rows(const Var& a, Eigen::Index start, Eigen::Index count);
// Row i of the result is table.row(indices[i]); repeated indices add up in the gradient.
Var gather_rows(const Var& table, std::vector<Eigen::Index> indices);

// Softmax of each row, shifted by its maximum. The mask, if given, has the shape of
// `scores`, holds only 0 (kept) and -inf (masked out) and is added to the scores; a masked
// entry of the result is exactly 0. A row masked out entirely is a UsageError.
Var softmax_rows(const Var& scores);
Var softmax_rows(const Var& scores, const Matrix& mask);

// Multi-head causal local self-attention over the frames of each sequence, as one op (a
// composition of the ops above builds hundreds of nodes a layer and was most of the
// training time). qkv: (sequences x frames_per_sequence) x (3 x heads x head_width),
// sequence-major rows, the queries, keys and values side by side; position_bias: heads x
// (number of offsets it has biases for). Frame t of a sequence attends frames t - window ..
// t of the same sequence (window >= 0; frames_per_sequence - 1 or more is causal attention
// over the whole sequence) with the scores q_t . k_j / sqrt(head_width) + position_bias[h,
// min(t - j, last column)], softmax over j. Result: rows x (heads x head_width). Cost is
// O(rows x (window + 1) x width), not O(rows^2).
Var local_attention(const Var& qkv, const Var& position_bias, int frames_per_sequence, int heads, int window);

// Per row: (a - mean) / sqrt(variance + eps) * gamma + beta, the biased variance over the
// columns; gamma and beta are 1 x cols, eps > 0.
Var layer_norm_rows(const Var& a, const Var& gamma, const Var& beta, float eps = 1e-5f);

// Inverse of a square matrix, computed in double and rounded to float. A singular matrix
// is an svr::InputError.
Var inverse(const Var& a);

}  // namespace svr::ad
