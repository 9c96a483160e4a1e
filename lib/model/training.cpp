#include "model/training.h"

#include <cmath>
#include <optional>
#include <random>
#include <sstream>
#include <thread>

#include "core/error.h"
#include "kinematics/skeleton21.h"
#include "model/generation.h"
#include "model/latent.h"

namespace svr {

Trainer::Trainer(Flow& flow, const Dataset& dataset, const TrainOptions& options)
    : flow_(flow),
      dataset_(dataset),
      options_(options),
      normalisation_(normalisation_of(dataset)),
      optimizer_({}, ad::AdamOptions{options.learning_rate}),
      sampler_(options.seed) {
  std::vector<ad::Var> linear, others;
  for (const auto& [name, var] : flow.parameters().all())
    (name.rfind("linear_step.", 0) == 0 ? linear : others).push_back(var);
  // In parameter order (the flow creates the linear step's first), so that checkpoints list
  // the moments as the model lists its tensors.
  if (!linear.empty()) optimizer_.add_group(linear, options.linear_step_rate);
  optimizer_.add_group(others, 1.0f);
  train_windows_ = windows_of(dataset, false, flow.config().context_frames);
  test_windows_ = windows_of(dataset, true, flow.config().context_frames);
  if (train_windows_.empty()) throw InputError("the dataset has no training window longer than the context");
  if (options.content_balance != 0.0f) {
    const std::vector<double> weights = content_weights(dataset, train_windows_, options.content_balance);
    weighted_pick_.emplace(weights.begin(), weights.end());
  }
}

std::vector<double> content_weights(const Dataset& dataset, const std::vector<int>& windows, double balance) {
  auto content = [&](int w) { return size_t(dataset.clips[size_t(dataset.windows[size_t(w)].clip)].content); };
  std::vector<int> per_content(dataset.content_names.size(), 0);
  for (int w : windows) ++per_content[content(w)];
  std::vector<double> weights;
  for (int w : windows) weights.push_back(std::pow(double(per_content[content(w)]), -balance));
  return weights;
}

std::vector<int> windows_of(const Dataset& dataset, bool test, int context_frames) {
  std::vector<int> windows;
  for (int w = 0; w < static_cast<int>(dataset.windows.size()); ++w)
    if (dataset.windows[w].length > context_frames && dataset.clips[dataset.windows[w].clip].test == test)
      windows.push_back(w);
  return windows;
}

double mean_negative_log_likelihood(const Flow& flow, const Dataset& dataset, const Normalisation& normalisation,
                                    const std::vector<int>& windows, int window_length) {
  if (windows.empty()) return NAN;
  ad::NoGradGuard no_grad;
  double sum = 0, frames = 0;
  for (size_t begin = 0; begin < windows.size(); begin += 64) {
    const std::vector<int> chunk(windows.begin() + begin, windows.begin() + std::min(windows.size(), begin + 64));
    const Batch batch = make_batch(dataset, normalisation, chunk, window_length, flow.config());
    const ad::Matrix nll = flow.negative_log_likelihood(ad::constant(batch.x), batch.input).value();
    sum += batch.weight.dot(Eigen::Map<const Eigen::VectorXf>(nll.data(), nll.rows()));
    frames += batch.weight.sum();
  }
  return sum / std::max(frames, 1.0);
}

ad::Var sampled_poses(const Flow& flow, const Batch& batch, std::uint64_t noise_seed) {
  std::mt19937_64 noise(noise_seed);
  return flow.inverse(ad::constant(flow.latent().sample(batch.input.styles, 1.0f, noise)), batch.input);
}

ad::Var continuity_loss(const Flow& flow, const Batch& batch, std::uint64_t noise_seed) {
  if (!(batch.pair_weight.sum() > 0)) return {};
  return continuity_of(batch, sampled_poses(flow, batch, noise_seed));
}

ad::Var continuity_of(const Batch& batch, const ad::Var& generated) {
  const float pairs = batch.pair_weight.sum();
  if (!(pairs > 0)) return {};
  const Eigen::Index n = batch.x.rows();
  const ad::Matrix real_steps = batch.x.bottomRows(n - 1) - batch.x.topRows(n - 1);
  const ad::Var generated_steps = ad::sub(ad::slice_rows(generated, 1, n - 1), ad::slice_rows(generated, 0, n - 1));
  const ad::Var per_pair = ad::sum_cols(ad::abs(ad::sub(generated_steps, ad::constant(real_steps))));
  return ad::matmul(ad::constant(batch.pair_weight.transpose() / (pairs * static_cast<float>(batch.x.cols()))),
                    per_pair);
}

namespace {

// A column of normalised values of one pose channel, in metres.
ad::Var in_metres(const ad::Var& column, const Normalisation& n, int channel) {
  return ad::add_scalar(ad::scale(column, n.std(channel)), n.mean(channel));
}

}  // namespace

ad::Var foot_contact_loss(const FlowConfig& config, const Batch& batch, const Normalisation& n,
                          const ad::Var& sampled, double fps) {
  const Eigen::Index rows = batch.x.rows();
  if (rows < 2 || batch.contacts.rows() != rows) return {};
  const Eigen::Index pairs = rows - 1;
  // The second frame's displacement, in metres and radians: its root frame's move and turn.
  const int column = config.displacement_column(config.context_frames), pose = config.pose_size;
  const ad::Matrix& condition = batch.input.condition.value();
  Eigen::VectorXf dx(pairs), dz(pairs), cosine(pairs), sine(pairs);
  for (Eigen::Index i = 0; i < pairs; ++i) {
    dx(i) = condition(i + 1, column) * n.std(pose) + n.mean(pose);
    dz(i) = condition(i + 1, column + 1) * n.std(pose + 1) + n.mean(pose + 1);
    const float yaw = condition(i + 1, column + 2) * n.std(pose + 2) + n.mean(pose + 2);
    cosine(i) = std::cos(yaw);
    sine(i) = std::sin(yaw);
  }
  auto constant = [](const Eigen::VectorXf& v) { return ad::constant(ad::Matrix(v)); };
  // A channel of x' in metres, for the first (offset 0) or second (1) frame of every pair.
  auto metres = [&](int channel, Eigen::Index offset) {
    return in_metres(ad::slice_rows(ad::slice_cols(sampled, channel, 1), offset, pairs), n, channel);
  };
  ad::Var total;
  float count = 0;
  for (size_t k = 0; k < skeleton21::kFootJoints.size(); ++k) {
    const Eigen::VectorXf weight = batch.pair_weight.cwiseProduct(batch.contacts.col(Eigen::Index(k)).head(pairs))
                                       .cwiseProduct(batch.contacts.col(Eigen::Index(k)).tail(pairs));
    if (!(weight.sum() > 0)) continue;
    count += weight.sum();
    const int x = 3 * skeleton21::kFootJoints[k], z = x + 2;
    const ad::Var x0 = metres(x, 0), z0 = metres(z, 0), x1 = metres(x, 1), z1 = metres(z, 1);
    // In the axes of the first frame's root: R_y(dyaw) turns the second frame's x, z.
    const ad::Var step_x = ad::sub(ad::add(ad::add(ad::mul(x1, constant(cosine)), ad::mul(z1, constant(sine))),
                                           constant(dx)),
                                   x0);
    const ad::Var step_z = ad::sub(ad::add(ad::sub(ad::mul(z1, constant(cosine)), ad::mul(x1, constant(sine))),
                                           constant(dz)),
                                   z0);
    // Its length, sqrt(step_x^2 + step_z^2 + eps^2) with eps 0.1 mm (smooth at rest).
    const ad::Var length =
        ad::exp(ad::scale(ad::log(ad::add_scalar(ad::add(ad::square(step_x), ad::square(step_z)), 1e-8f)), 0.5f));
    const ad::Var sliding = ad::matmul(ad::constant(ad::Matrix(weight.transpose())), length);
    total = total.defined() ? ad::add(total, sliding) : sliding;
  }
  if (!total.defined()) return {};
  return ad::scale(total, static_cast<float>(fps) / count);
}

ad::Var bone_length_loss(const Batch& batch, const Normalisation& n, const ad::Var& sampled) {
  const float frames = batch.weight.sum();
  if (!(frames > 0) || batch.x.cols() != skeleton21::kPoseSize) return {};
  const Eigen::Index rows = batch.x.rows();
  // A joint's coordinate in metres: of x' (a Var) and of the data (a constant column).
  auto metres = [&](int channel) { return in_metres(ad::slice_cols(sampled, channel, 1), n, channel); };
  auto real_metres = [&](int channel) -> Eigen::VectorXf {
    return (batch.x.col(channel).array() * n.std(channel) + n.mean(channel)).matrix();
  };
  ad::Var total;
  for (int j = 1; j < skeleton21::kNumJoints; ++j) {
    const int parent = skeleton21::kParents[j];
    ad::Var squared;
    Eigen::VectorXf real_squared = Eigen::VectorXf::Zero(rows);
    for (int axis = 0; axis < 3; ++axis) {
      const ad::Var d = ad::sub(metres(3 * j + axis), metres(3 * parent + axis));
      squared = squared.defined() ? ad::add(squared, ad::square(d)) : ad::square(d);
      real_squared += (real_metres(3 * j + axis) - real_metres(3 * parent + axis)).cwiseAbs2();
    }
    // sqrt(|bone|^2 + eps^2), eps 0.1 mm: smooth where a bone has no length.
    const ad::Var length = ad::exp(ad::scale(ad::log(ad::add_scalar(squared, 1e-8f)), 0.5f));
    const Eigen::VectorXf real = (real_squared.array() + 1e-8f).sqrt().matrix();
    const ad::Var real_length = ad::constant(ad::Matrix(real));
    const ad::Var relative = ad::abs(ad::div(ad::sub(length, real_length), real_length));
    const ad::Var bone = ad::matmul(ad::constant(ad::Matrix(batch.weight.transpose())), relative);
    total = total.defined() ? ad::add(total, bone) : bone;
  }
  return ad::scale(total, 1.0f / (frames * (skeleton21::kNumJoints - 1)));
}

void roll_out_contexts(const Flow& flow, const Normalisation& n, Batch& batch, float noise,
                       std::uint64_t noise_seed, float free_share, float rest_share) {
  const FlowConfig& c = flow.config();
  const int tau = c.context_frames, pose = c.pose_size, disp = c.displacement_size;
  if (tau == 0) return;
  const int windows = batch.input.layout.num_sequences, modelled = batch.input.layout.frames_per_sequence;
  ad::NoGradGuard no_grad;
  ad::Matrix condition = batch.input.condition.value();
  const ad::Matrix z = flow.forward(ad::constant(batch.x), batch.input).z.value();
  Generator generator(flow, n, windows);
  FrameControl control{Eigen::MatrixXf(windows, disp), std::vector<Eigen::Index>(windows),
                       std::vector<Eigen::Index>(windows)};
  // Standstill windows: the mean pose (0 normalised), not moving (0 raw displacement and clock).
  std::mt19937_64 rest_noise(noise_seed + 2);
  std::bernoulli_distribution rest_draw(rest_share);
  std::vector<bool> rest(static_cast<size_t>(windows));
  for (int w = 0; w < windows; ++w) rest[static_cast<size_t>(w)] = rest_share > 0 && rest_draw(rest_noise);
  const Eigen::RowVectorXf still_move = normalised(Eigen::MatrixXf::Zero(1, disp), n, pose).row(0);
  for (int w = 0; w < windows; ++w) {
    const Eigen::RowVectorXf first = condition.row(static_cast<Eigen::Index>(w) * modelled);
    ad::Matrix poses = first.segment(c.pose_column(0), tau * pose).reshaped<Eigen::RowMajor>(tau, pose);
    ad::Matrix moves = first.segment(c.displacement_column(0), tau * disp).reshaped<Eigen::RowMajor>(tau, disp);
    if (rest[static_cast<size_t>(w)]) {
      poses.setZero();
      moves.rowwise() = still_move;
    }
    generator.start(w, denormalised(poses, n, 0), denormalised(moves, n, pose));
    control.styles[w] = batch.input.styles[static_cast<size_t>(w) * modelled];
    control.contents[w] = condition_content(c, condition, static_cast<Eigen::Index>(w) * modelled);
  }
  std::mt19937_64 generator_noise(noise_seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::bernoulli_distribution free_draw(free_share);
  std::vector<bool> free(static_cast<size_t>(windows));
  for (int w = 0; w < windows; ++w) free[static_cast<size_t>(w)] = free_share > 0 && free_draw(generator_noise);
  // Free windows draw their latents as flow-sample does (model/latent.h), at its default
  // temperature and with about the lag-one correlation of real motion's latents.
  constexpr double kFreeCorrelation = 0.85;
  std::vector<std::optional<LatentSequence>> drawn(static_cast<size_t>(windows));
  for (int w = 0; w < windows; ++w)
    if (free[static_cast<size_t>(w)])
      drawn[static_cast<size_t>(w)].emplace(flow.latent(), LatentProcess::correlation(kFreeCorrelation),
                                            std::mt19937_64(generator_noise()));
  ad::Matrix own(batch.x.rows(), pose);  // each row's generated frame, normalised
  for (int m = 0; m < modelled; ++m) {
    ad::Matrix latents(windows, pose), displacement(windows, disp);
    for (int w = 0; w < windows; ++w) {
      const Eigen::Index row = static_cast<Eigen::Index>(w) * modelled + m;
      if (free[static_cast<size_t>(w)]) {
        const Eigen::Index style = batch.input.styles[static_cast<size_t>(row)];
        latents.row(w) = drawn[static_cast<size_t>(w)]->next(style, kDefaultTemperature);
      } else {
        latents.row(w) = z.row(row);
        for (int i = 0; i < pose; ++i) latents(w, i) += noise * normal(generator_noise);
      }
      displacement.row(w) = condition.row(row).segment(c.displacement_column(tau), disp);
    }
    control.displacement = denormalised(displacement, n, pose);
    const ad::Matrix generated = normalised(generator.next(latents, control), n, 0);
    for (int w = 0; w < windows; ++w) own.row(static_cast<Eigen::Index>(w) * modelled + m) = generated.row(w);
  }
  // Row m's context frame k is the window's frame m + k: generated from frame tau on, and
  // before it, in a standstill window, standing still.
  for (int w = 0; w < windows; ++w)
    for (int m = 0; m < modelled; ++m) {
      auto row = condition.row(static_cast<Eigen::Index>(w) * modelled + m);
      for (int k = std::max(0, tau - m); k < tau; ++k)
        row.segment(c.pose_column(k), pose) = own.row(static_cast<Eigen::Index>(w) * modelled + m + k - tau);
      if (rest[static_cast<size_t>(w)])
        for (int k = 0; k < tau - m; ++k) {
          row.segment(c.pose_column(k), pose).setZero();
          row.segment(c.displacement_column(k), disp) = still_move;
        }
    }
  batch.input.condition = ad::constant(std::move(condition));
}

float free_rollout_share(const TrainOptions& options, int step) {
  if (options.steps <= 1) return options.free_rollout;
  const float progress = static_cast<float>(step) / static_cast<float>(options.steps - 1);
  return options.free_rollout * std::clamp(4.0f * progress - 1.0f, 0.0f, 1.0f);
}

bool DivergenceGuard::update(double loss) {
  if (!(margin_ > 0)) return false;
  best_ = std::min(best_, loss);
  above_ = loss > best_ + margin_ ? above_ + 1 : 0;
  return above_ >= patience_;
}

float Trainer::learning_rate() const {
  const float progress = options_.steps > 1 ? std::min(1.0f, static_cast<float>(step_) / (options_.steps - 1)) : 1.0f;
  return options_.learning_rate + progress * (options_.final_learning_rate - options_.learning_rate);
}

std::vector<int> Trainer::next_windows() {
  std::uniform_int_distribution<size_t> uniform(0, train_windows_.size() - 1);
  std::vector<int> windows(static_cast<size_t>(options_.batch_size));
  for (int& w : windows) w = train_windows_[weighted_pick_ ? (*weighted_pick_)(sampler_) : uniform(sampler_)];
  return windows;
}

void Trainer::initialize() {
  // Up to about 2,000 training windows, evenly spread: enough rows for the linear fit, with
  // their contexts corrupted as in the steps, which regularises the fit the same way.
  std::vector<int> windows;
  const size_t stride = std::max<size_t>(1, train_windows_.size() / 2000);
  for (size_t i = 0; i < train_windows_.size(); i += stride) windows.push_back(train_windows_[i]);
  const ContextCorruption fit_context =
      options_.rollout > 0 ? ContextCorruption{.dropout = 0.0f, .noise = options_.context.noise} : options_.context;
  const Batch batch =
      make_batch(dataset_, normalisation_, windows, options_.window_length, flow_.config(), fit_context, &sampler_);
  // Padding rows repeat real frames; leave them out of the fit.
  std::vector<Eigen::Index> real;
  for (Eigen::Index i = 0; i < batch.weight.size(); ++i)
    if (batch.weight(i) > 0) real.push_back(i);
  FlowInput input = batch.input;
  input.condition = ad::constant(batch.input.condition.value()(real, Eigen::all));
  input.styles.clear();
  for (Eigen::Index i : real) input.styles.push_back(batch.input.styles[static_cast<size_t>(i)]);
  // The couplings are identities at init, so the rows' sequences do not matter: one frame
  // each keeps the attention (global attention above all) from spanning every row.
  input.layout = {static_cast<int>(real.size()), 1};
  flow_.initialize(batch.x(real, Eigen::all), input);
}

StepLosses Trainer::losses(const Batch& batch, std::uint64_t noise_seed, ad::GradientBuffer* gradients,
                           float gradient_scale) const {
  const ad::Var x = ad::constant(batch.x);
  const float frames = batch.weight.sum();
  const ad::Var weights = ad::constant(batch.weight.transpose() / std::max(frames, 1.0f));
  const ad::Var nll = ad::matmul(weights, flow_.negative_log_likelihood(x, batch.input));
  ad::Var loss = nll;
  StepLosses out;
  out.nll = nll.value()(0, 0);
  if (options_.continuity_weight > 0 || options_.foot_contact_weight > 0 || options_.bone_length_weight > 0) {
    const ad::Var sampled = sampled_poses(flow_, batch, noise_seed);
    if (const ad::Var continuity = continuity_of(batch, sampled); continuity.defined()) {
      out.continuity = continuity.value()(0, 0);
      if (options_.continuity_weight > 0) loss = ad::add(loss, ad::scale(continuity, options_.continuity_weight));
    }
    if (options_.foot_contact_weight > 0)
      if (const ad::Var foot = foot_contact_loss(flow_.config(), batch, normalisation_, sampled, dataset_.fps);
          foot.defined()) {
        out.foot_contact = foot.value()(0, 0);
        loss = ad::add(loss, ad::scale(foot, options_.foot_contact_weight));
      }
    if (options_.bone_length_weight > 0)
      if (const ad::Var bones = bone_length_loss(batch, normalisation_, sampled); bones.defined()) {
        out.bone_length = bones.value()(0, 0);
        loss = ad::add(loss, ad::scale(bones, options_.bone_length_weight));
      }
  }
  out.loss = loss.value()(0, 0);
  if (gradients) ad::backward(ad::scale(loss, gradient_scale), *gradients);
  return out;
}

StepLosses Trainer::step() {
  const std::vector<int> windows = next_windows();
  const int threads = std::clamp(options_.threads, 1, static_cast<int>(windows.size()));
  std::vector<Batch> batches;
  std::vector<std::uint64_t> noise_seeds, rollout_seeds, style_seeds;
  const size_t per_thread = (windows.size() + threads - 1) / threads;
  for (int t = 0; t < threads; ++t) {
    const size_t begin = t * per_thread, end = std::min(windows.size(), begin + per_thread);
    const std::vector<int> part(windows.begin() + begin, windows.begin() + end);
    batches.push_back(make_batch(dataset_, normalisation_, part, options_.window_length, flow_.config(),
                                 options_.rollout > 0 ? ContextCorruption{} : options_.context, &sampler_));
    noise_seeds.push_back(sampler_());
    if (options_.rollout > 0) rollout_seeds.push_back(sampler_());
    // Drawn only when used, so that a recipe without style dropout draws as before.
    if (options_.style_dropout > 0) style_seeds.push_back(sampler_());
  }
  const float free_share = free_rollout_share(options_, step_);
  auto part_losses = [&](size_t t, ad::GradientBuffer* gradients, float share) {
    if (options_.rollout > 0) {
      roll_out_contexts(flow_, normalisation_, batches[t], options_.rollout, rollout_seeds[t], free_share,
                        options_.rest_start);
      drop_contexts(batches[t], flow_.config(), options_.context.dropout, rollout_seeds[t] + 1);
    }
    if (options_.style_dropout > 0) drop_styles(batches[t], flow_.config(), options_.style_dropout, style_seeds[t]);
    return losses(batches[t], noise_seeds[t], gradients, share);
  };
  // Each part's loss is a mean over its own frames: weight the parts by their frames.
  float all_frames = 0;
  for (const Batch& b : batches) all_frames += b.weight.sum();
  std::vector<float> shares;
  for (const Batch& b : batches) shares.push_back(b.weight.sum() / all_frames);
  std::vector<ad::GradientBuffer> gradients(batches.size());
  std::vector<StepLosses> results(batches.size());
  std::vector<std::exception_ptr> errors(batches.size());
  std::vector<std::thread> workers;
  for (size_t t = 1; t < batches.size(); ++t)
    workers.emplace_back([&, t] {
      try {
        results[t] = part_losses(t, &gradients[t], shares[t]);
      } catch (...) {
        errors[t] = std::current_exception();
      }
    });
  try {
    results[0] = part_losses(0, &gradients[0], shares[0]);
  } catch (...) {
    errors[0] = std::current_exception();
  }
  for (std::thread& worker : workers) worker.join();
  for (const std::exception_ptr& error : errors)
    if (error) std::rethrow_exception(error);

  StepLosses total;
  optimizer_.zero_grad();
  for (size_t t = 0; t < batches.size(); ++t) {
    total.nll += shares[t] * results[t].nll;
    total.continuity += shares[t] * results[t].continuity;
    total.foot_contact += shares[t] * results[t].foot_contact;
    total.bone_length += shares[t] * results[t].bone_length;
    total.loss += shares[t] * results[t].loss;
    gradients[t].add_to_parameter_grads();
  }
  if (!std::isfinite(total.loss))
    throw InputError("the loss is not finite at step " + std::to_string(step_ + 1) + " (NLL " +
                     std::to_string(total.nll) + ", continuity " + std::to_string(total.continuity) + ")");
  optimizer_.set_learning_rate(learning_rate());
  optimizer_.step();
  ++step_;
  return total;
}

double Trainer::evaluate_nll(bool train, int max_windows) const {
  const std::vector<int>& all = train ? train_windows_ : test_windows_;
  if (all.empty()) return NAN;
  const size_t count = max_windows < 0 ? all.size() : std::min(all.size(), static_cast<size_t>(max_windows));
  const size_t stride = std::max<size_t>(1, all.size() / std::max<size_t>(count, 1));
  std::vector<int> chosen;
  for (size_t i = 0; i < all.size() && chosen.size() < count; i += stride) chosen.push_back(all[i]);
  return mean_negative_log_likelihood(flow_, dataset_, normalisation_, chosen, options_.window_length);
}

std::string Trainer::sampler_state() const {
  std::ostringstream out;
  out << sampler_;
  return out.str();
}

void Trainer::restore(int steps_done, const std::string& sampler_state) {
  step_ = steps_done;
  std::istringstream in(sampler_state);
  in >> sampler_;
  if (!in) throw InputError("checkpoint has a malformed sampler state");
}

}  // namespace svr
