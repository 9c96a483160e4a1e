#include "model/classifier.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "core/error.h"
#include "model/adam.h"

namespace svr {

namespace {

constexpr int kPose = 63;

// Mean and population standard deviation of rows [begin, end) of `values`, into `out`.
void pool(const Poses& values, Eigen::Index begin, Eigen::Index end, double scale, float* out) {
  const Eigen::Index n = end - begin, width = values.cols();
  for (Eigen::Index c = 0; c < width; ++c) {
    double sum = 0, squares = 0;
    for (Eigen::Index t = begin; t < end; ++t) sum += scale * values(t, c);
    const double mean = sum / static_cast<double>(n);
    for (Eigen::Index t = begin; t < end; ++t) squares += (scale * values(t, c) - mean) * (scale * values(t, c) - mean);
    out[c] = static_cast<float>(mean);
    out[width + c] = static_cast<float>(std::sqrt(squares / static_cast<double>(n)));
  }
}

const std::vector<std::string>& names_of(const Dataset& dataset, const std::string& target) {
  if (target == "style") return dataset.style_names;
  if (target == "content") return dataset.content_names;
  throw UsageError("a classifier recognises 'style' or 'content', not '" + target + "'");
}

int label_of(const DatasetClip& clip, const std::string& target) { return target == "style" ? clip.style : clip.content; }

Poses rows_of(const Poses& all, const DatasetClip& clip) { return all.middleRows(clip.first_frame, clip.num_frames); }

ad::Matrix glorot(Eigen::Index rows, Eigen::Index cols, std::mt19937_64& generator) {
  const float limit = std::sqrt(6.0f / static_cast<float>(rows + cols));
  std::uniform_real_distribution<float> draw(-limit, limit);
  ad::Matrix m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = draw(generator);
  return m;
}

// The logits of standardised features through the given parameters (Vars, so that training
// and inference share the one definition).
ad::Var logits(const ad::Var& standardised, const ad::Var& w1, const ad::Var& b1, const ad::Var& w2,
               const ad::Var& b2) {
  const ad::Var hidden = ad::relu(ad::add_row(ad::matmul(standardised, w1), b1));
  return ad::add_row(ad::matmul(hidden, w2), b2);
}

ad::Matrix log_softmax(const ad::Matrix& logits) {
  ad::Matrix out = logits;
  for (Eigen::Index r = 0; r < out.rows(); ++r) {
    const float top = out.row(r).maxCoeff();
    const float total = (out.row(r).array() - top).exp().sum();
    out.row(r).array() -= top + std::log(total);
  }
  return out;
}

}  // namespace

ad::Matrix window_features(const Poses& local, const Poses& displacements, double fps, int window, int stride,
                           bool root_rates) {
  const Eigen::Index frames = local.rows();
  if (frames < 3) throw InputError("a clip of " + std::to_string(frames) + " frames is too short to classify (3 or more)");
  if (local.cols() != kPose || displacements.rows() != frames || displacements.cols() != 3)
    throw InputError("classifier features need frames x 63 poses and frames x 3 displacements");
  if (window < 3 || stride < 1) throw UsageError("a classifier window needs at least 3 frames and a stride of 1 or more");
  const Eigen::Index length = std::min<Eigen::Index>(window, frames);
  std::vector<Eigen::Index> starts;
  for (Eigen::Index s = 0; s + length <= frames; s += stride) starts.push_back(s);
  if (starts.back() + length < frames) starts.push_back(frames - length);
  Poses velocities(frames, kPose);
  velocities.row(0).setZero();
  velocities.bottomRows(frames - 1) = local.bottomRows(frames - 1) - local.topRows(frames - 1);
  ad::Matrix features = ad::Matrix::Zero(static_cast<Eigen::Index>(starts.size()), kClassifierFeatures);
  for (size_t w = 0; w < starts.size(); ++w) {
    float* row = features.row(static_cast<Eigen::Index>(w)).data();
    const Eigen::Index s = starts[w];
    pool(local, s, s + length, 1.0, row);
    pool(velocities, s + 1, s + length, fps, row + 2 * kPose);
    if (root_rates) pool(displacements, s + 1, s + length, fps, row + 4 * kPose);
  }
  return features;
}

void Classifier::validate(const std::string& where) const {
  auto fail = [&](const std::string& what) { throw InputError("classifier '" + target + "': " + what, where); };
  if (target != "style" && target != "content") fail("recognises neither style nor content");
  if (label_names.size() < 2) fail("has fewer than two labels");
  if (window < 3 || stride < 1) fail("window " + std::to_string(window) + " / stride " + std::to_string(stride) + " out of range");
  const Eigen::Index features = kClassifierFeatures, hidden = hidden_weight.cols(), labels = num_labels();
  auto shape = [&](const char* name, const ad::Matrix& m, Eigen::Index rows, Eigen::Index cols) {
    if (m.rows() != rows || m.cols() != cols)
      fail(std::string(name) + " is [" + std::to_string(m.rows()) + "," + std::to_string(m.cols()) + "], expected [" +
           std::to_string(rows) + "," + std::to_string(cols) + "]");
    if (!m.allFinite()) fail(std::string(name) + " has a value that is not finite");
  };
  if (feature_mean.size() != features || feature_std.size() != features)
    fail("feature statistics have " + std::to_string(feature_mean.size()) + " and " + std::to_string(feature_std.size()) +
         " values, expected " + std::to_string(features));
  if (!(feature_std.array() > 0).all() || !feature_mean.allFinite()) fail("feature statistics are not finite and positive");
  if (hidden < 1) fail("has no hidden unit");
  shape("hidden_weight", hidden_weight, features, hidden);
  shape("hidden_bias", hidden_bias, 1, hidden);
  shape("output_weight", output_weight, hidden, labels);
  shape("output_bias", output_bias, 1, labels);
}

ad::Matrix Classifier::log_probabilities(const ad::Matrix& features) const {
  ad::NoGradGuard no_grad;
  const ad::Matrix standardised =
      (features.rowwise() - feature_mean).array().rowwise() / feature_std.array();
  return log_softmax(logits(ad::constant(standardised), ad::constant(hidden_weight), ad::constant(hidden_bias),
                            ad::constant(output_weight), ad::constant(output_bias))
                         .value());
}

Eigen::RowVectorXf Classifier::clip_log_probabilities(const Poses& local, const Poses& displacements, double fps) const {
  return log_probabilities(window_features(local, displacements, fps, window, stride, root_rates)).colwise().mean();
}

int Classifier::classify(const Poses& local, const Poses& displacements, double fps) const {
  Eigen::Index best = 0;
  clip_log_probabilities(local, displacements, fps).maxCoeff(&best);
  return static_cast<int>(best);
}

Classifier train_classifier(const Dataset& dataset, const std::string& target, const ClassifierOptions& options) {
  const std::vector<std::string>& names = names_of(dataset, target);
  if (names.size() < 2) throw InputError("the dataset has fewer than two " + target + " labels to tell apart");
  if (options.hidden < 1 || options.steps < 1 || options.batch_size < 1 || !(options.learning_rate > 0) ||
      !(options.weight_decay >= 0) || !(options.validation_fraction >= 0 && options.validation_fraction < 1))
    throw UsageError("classifier options out of range");

  // Held-out source clips, by name: a clip and its mirrored copy go to the same side.
  std::vector<std::string> source_names, source_labels;
  for (const DatasetClip& clip : dataset.clips)
    if (!clip.test && clip.augmentation == Augmentation::none) {
      source_names.push_back(clip.name);
      source_labels.push_back(names[size_t(label_of(clip, target))]);
    }
  const std::vector<bool> held_out =
      split_by_style(source_names, source_labels, options.validation_fraction, options.seed);
  std::vector<std::string> validation_names;
  for (size_t i = 0; i < source_names.size(); ++i)
    if (held_out[i]) validation_names.push_back(source_names[i]);
  auto is_validation = [&](const DatasetClip& clip) {
    return std::find(validation_names.begin(), validation_names.end(), clip.name) != validation_names.end();
  };

  std::vector<ad::Matrix> parts;
  std::vector<int> window_labels;
  int training_clips = 0;
  for (const DatasetClip& clip : dataset.clips) {
    const bool used = clip.augmentation == Augmentation::none ||
                      (options.mirrored && clip.augmentation == Augmentation::mirrored);
    if (clip.test || !used || is_validation(clip) || clip.num_frames < 3) continue;
    parts.push_back(window_features(rows_of(dataset.poses, clip), rows_of(dataset.displacements, clip), dataset.fps,
                                    options.window, options.stride, options.root_rates));
    window_labels.insert(window_labels.end(), size_t(parts.back().rows()), label_of(clip, target));
    ++training_clips;
  }
  if (window_labels.empty()) throw InputError("the dataset has no training clip to train a classifier on");
  ad::Matrix features(static_cast<Eigen::Index>(window_labels.size()), kClassifierFeatures);
  for (Eigen::Index row = 0; const ad::Matrix& part : parts) {
    features.middleRows(row, part.rows()) = part;
    row += part.rows();
  }

  Classifier classifier;
  classifier.target = target;
  classifier.label_names = names;
  classifier.window = options.window;
  classifier.stride = options.stride;
  classifier.root_rates = options.root_rates;
  classifier.feature_mean = features.colwise().mean();
  const Eigen::RowVectorXf spread =
      ((features.rowwise() - classifier.feature_mean).array().square().colwise().mean()).sqrt();
  classifier.feature_std = (spread.array() > 1e-6f).select(spread, 1.0f);
  const ad::Matrix standardised =
      (features.rowwise() - classifier.feature_mean).array().rowwise() / classifier.feature_std.array();

  // Each label weighs the same: a window's weight is 1 / (labels * windows of its label).
  const int labels = static_cast<int>(names.size());
  std::vector<double> counts(size_t(labels), 0.0);
  for (int label : window_labels) counts[size_t(label)] += 1;
  std::vector<float> weights;
  for (int label : window_labels) weights.push_back(static_cast<float>(1.0 / (labels * counts[size_t(label)])));
  int present = 0;
  for (double c : counts) present += c > 0;

  std::mt19937_64 generator(options.seed);
  const ad::Var w1 = ad::parameter(glorot(kClassifierFeatures, options.hidden, generator));
  const ad::Var b1 = ad::parameter(ad::Matrix::Zero(1, options.hidden));
  const ad::Var w2 = ad::parameter(glorot(options.hidden, labels, generator));
  const ad::Var b2 = ad::parameter(ad::Matrix::Zero(1, labels));
  ad::Adam adam({w1, b1, w2, b2}, {.learning_rate = options.learning_rate});
  // Windows are drawn with probability proportional to their weight, so every batch is
  // balanced over the labels in expectation and the loss is a plain mean.
  std::discrete_distribution<size_t> pick(weights.begin(), weights.end());
  const Eigen::Index batch = options.batch_size;
  double last_loss = 0;
  for (int step = 0; step < options.steps; ++step) {
    std::vector<Eigen::Index> rows;
    ad::Matrix one_hot = ad::Matrix::Zero(batch, labels);
    for (Eigen::Index i = 0; i < batch; ++i) {
      rows.push_back(static_cast<Eigen::Index>(pick(generator)));
      one_hot(i, window_labels[size_t(rows.back())]) = 1.0f;
    }
    const ad::Var scores = logits(ad::constant(standardised(rows, Eigen::all)), w1, b1, w2, b2);
    // Cross-entropy: log-sum-exp of the scores (shifted by each row's maximum, a constant
    // that does not change the gradient) minus the score of the true label.
    Eigen::VectorXf top = scores.value().rowwise().maxCoeff();
    const ad::Var shifted = ad::add_col(scores, ad::constant(-top));
    const ad::Var log_sum = ad::log(ad::sum_cols(ad::exp(shifted)));
    const ad::Var true_score = ad::sum_cols(ad::mul(shifted, ad::constant(one_hot)));
    ad::Var loss = ad::mean(ad::sub(log_sum, true_score));
    const ad::Var decay = ad::add(ad::sum(ad::square(w1)), ad::sum(ad::square(w2)));
    loss = ad::add(loss, ad::scale(decay, options.weight_decay));
    last_loss = loss.value()(0, 0);
    adam.zero_grad();
    ad::backward(loss);
    adam.step();
  }
  classifier.hidden_weight = w1.value();
  classifier.hidden_bias = b1.value();
  classifier.output_weight = w2.value();
  classifier.output_bias = b2.value();

  // Per-clip accuracies over the source clips trained on and over the held-out ones.
  int right[2] = {0, 0}, total[2] = {0, 0};
  for (const DatasetClip& clip : dataset.clips) {
    if (clip.test || clip.augmentation != Augmentation::none || clip.num_frames < 3) continue;
    const int side = is_validation(clip) ? 1 : 0;
    right[side] += classifier.classify(rows_of(dataset.poses, clip), rows_of(dataset.displacements, clip),
                                       dataset.fps) == label_of(clip, target);
    ++total[side];
  }
  classifier.training = {
      {"options",
       {{"window", options.window}, {"stride", options.stride}, {"hidden", options.hidden}, {"steps", options.steps},
        {"batch_size", options.batch_size}, {"learning_rate", options.learning_rate},
        {"weight_decay", options.weight_decay}, {"validation_fraction", options.validation_fraction},
        {"mirrored", options.mirrored}, {"root_rates", options.root_rates}, {"seed", options.seed}}},
      {"training_clips", training_clips},
      {"training_windows", window_labels.size()},
      {"labels_with_windows", present},
      {"final_loss", last_loss},
      {"training_accuracy", total[0] ? double(right[0]) / total[0] : NAN},
      {"validation_clips", total[1]},
      {"validation_accuracy", total[1] ? double(right[1]) / total[1] : NAN},
      {"test_accuracy", clip_accuracy(classifier, dataset, true)}};
  return classifier;
}

double clip_accuracy(const Classifier& classifier, const Dataset& dataset, bool test) {
  int right = 0, total = 0;
  for (const DatasetClip& clip : dataset.clips) {
    if (clip.test != test || clip.augmentation != Augmentation::none || clip.num_frames < 3) continue;
    right += classifier.classify(rows_of(dataset.poses, clip), rows_of(dataset.displacements, clip), dataset.fps) ==
             label_of(clip, classifier.target);
    ++total;
  }
  return total ? double(right) / total : NAN;
}

}  // namespace svr
