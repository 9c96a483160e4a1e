#include "synthesis/synthesis.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "core/conventions.h"
#include "core/error.h"
#include "core/text.h"
#include "kinematics/clip.h"
#include "kinematics/contacts.h"
#include "kinematics/gait_clock.h"
#include "kinematics/low_pass.h"
#include "kinematics/skeleton21.h"
#include "kinematics/velocity_design.h"
#include "model/generation.h"

namespace svr {

namespace {

void check_fps(const Motion& motion, const std::string& what) {
  if (std::abs(motion.fps - kModelFps) > 1e-6 * kModelFps)
    throw InputError(what + " is at " + std::to_string(motion.fps) + " fps; the model works at " +
                     std::to_string(static_cast<int>(kModelFps)) + " fps");
}

// World motion from generated root-local poses along a root trajectory.
Motion to_world_motion(const Poses& local, const Poses& root, double fps) {
  Clip clip;
  clip.fps = fps;
  clip.root = root;
  clip.local = local;
  clip.world = to_world_poses(local, root);
  clip.displacements = displacements_from_root(root);
  clip.contacts = detect_contacts(clip.world, fps, kGeneratedContacts);
  return to_motion(clip);
}

// The model's start context for a style and content: the pair's own, else one of the same
// content, else none (the mean pose).
const StartContext* find_start(const ModelInfo& info, Eigen::Index style, Eigen::Index content) {
  const StartContext* fallback = nullptr;
  for (const StartContext& s : info.starts) {
    if (s.content != content) continue;
    if (s.style == style) return &s;
    if (!fallback) fallback = &s;
  }
  return fallback;
}

void start_from_model(Generator& generator, const ModelInfo& info, int sequences, Eigen::Index style,
                      Eigen::Index content) {
  if (const StartContext* s = find_start(info, style, content))
    for (int k = 0; k < sequences; ++k)
      generator.start(k, s->poses.cast<float>(), s->displacements.cast<float>());
}

int warmup_frames(int option, const FlowConfig& config) { return option < 0 ? config.context_frames : option; }

// The control rows of a model: the displacements (frames x 3), then for a gait clock model
// the features of `clock` (frames x 2, kinematics/gait_clock.h).
Eigen::MatrixXf model_control(const FlowConfig& config, const Poses& displacements, const Poses& clock) {
  if (!config.gait_clock) return displacements.cast<float>();
  Eigen::MatrixXf rows(displacements.rows(), config.displacement_size);
  rows << displacements.cast<float>(), clock_features(clock).cast<float>();
  return rows;
}

// A recorded motion's clock, from its stream's foot contacts (bvh-import's, as in the
// training data), else from those detected on its world positions.
Poses recorded_clock(const Motion& motion) {
  bool own = motion.contacts && motion.contacts->flags.rows() == motion.num_frames() &&
             motion.contacts->joints.size() == skeleton21::kFootJoints.size();
  for (size_t k = 0; own && k < skeleton21::kFootJoints.size(); ++k)
    own = motion.contacts->joints[k] == skeleton21::kJointNames[size_t(skeleton21::kFootJoints[k])];
  return gait_clock(own ? motion.contacts->flags : detect_contacts(motion.positions.cast<double>(), motion.fps),
                    motion.fps);
}

// Where the start context leaves the clock: the phase of its last frame (0 when it has no
// running clock, or there is no start context).
// The clock's first harmonic (clock_features) is the clock itself.
double start_phase(const ModelInfo& info, Eigen::Index style, Eigen::Index content) {
  const StartContext* s = find_start(info, style, content);
  if (!s || s->displacements.cols() < 3 + kClockFeatures) return 0.0;
  const Eigen::RowVectorXd last = s->displacements.bottomRows(1).middleCols(3, 2);
  return clock_runs(last) ? clock_phase(last) : 0.0;
}

// Take k's own start phase of the gait clock (SampleOptions::out_of_step): uniform in
// [0, 2 pi), from a generator seeded by (seed, k) apart from the take's latents'.
double take_phase(std::uint64_t seed, int take) {
  constexpr std::uint32_t kPhaseStream = 1;  // the latents' seed sequence has no fourth value
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(take), kPhaseStream};
  std::mt19937_64 generator(seq);
  return std::uniform_real_distribution<double>(0.0, 2.0 * M_PI)(generator);
}

// The value of a frame's content one-hot (LabelStrengths): its strength, faded toward 1
// where a content faster than the style's walk (content `walk` of the model, -1 for none;
// by the model's cadence) goes slower than its pace.
float content_strength_at(const LabelStrength& strength, const ModelInfo& info, Eigen::Index walk,
                          Eigen::Index style, Eigen::Index content, double speed) {
  const float value = strength.content(content);
  if (walk < 0 || info.cadence.speed.rows() <= style) return value;
  const double walking = info.cadence.speed(style, walk), own = info.cadence.speed(style, content);
  if (!(walking > 0.0) || !(own > walking)) return value;
  const double full = walking + kRunPaceShare * (own - walking);
  return 1.0f + (value - 1.0f) * static_cast<float>(std::clamp((speed - walking) / (full - walking), 0.0, 1.0));
}

LabelTrack track_of(const std::vector<Eigen::Index>& indices, const std::vector<std::string>& names) {
  LabelTrack track;
  track.names = names;
  for (Eigen::Index i : indices) track.index.push_back(static_cast<int>(i));
  return track;
}

}  // namespace

std::vector<Eigen::Index> label_indices(const LabelTrack& track, const std::vector<std::string>& model_names,
                                        const std::string& kind, const std::string& override_name) {
  auto find = [&](const std::string& name) -> Eigen::Index {
    const auto it = std::find(model_names.begin(), model_names.end(), name);
    if (it == model_names.end())
      throw InputError("unknown " + kind + " '" + name + "'; the model's are " + join(model_names));
    return it - model_names.begin();
  };
  if (!override_name.empty()) return std::vector<Eigen::Index>(track.index.size(), find(override_name));
  std::vector<Eigen::Index> mapped(track.names.size(), -1);
  std::vector<Eigen::Index> out;
  out.reserve(track.index.size());
  for (int i : track.index) {
    if (mapped[size_t(i)] < 0) mapped[size_t(i)] = find(track.names[size_t(i)]);
    out.push_back(mapped[size_t(i)]);
  }
  return out;
}

std::vector<Motion> sample_motions(const LoadedModel& model, const Motion& control, const SampleOptions& options) {
  const Flow& flow = *model.flow;
  const FlowConfig& config = flow.config();
  check_fps(control, "the control stream");
  const int frames = control.num_frames();
  if (frames < 1 || control.displacements.rows() != frames) throw InputError("the control stream has no displacements");
  if (!control.content) throw InputError("the control stream has no content labels");
  if (!control.style && options.style.empty()) throw InputError("the control stream has no style labels");
  if (options.takes < 1) throw UsageError("the number of takes must be at least 1");
  const LabelTrack style_track = control.style ? *control.style : LabelTrack::constant(options.style, frames);
  const std::vector<Eigen::Index> styles =
      label_indices(style_track, model.info.style_names, "style", options.style);
  const std::vector<Eigen::Index> contents = label_indices(*control.content, model.info.content_names, "content");

  const int takes = options.takes;
  const LatentProcess process = options.latent_correlation ? LatentProcess::correlation(*options.latent_correlation)
                                                             : model.info.latent_process;
  std::vector<LatentSequence> latents;
  for (int k = 0; k < takes; ++k) {
    std::seed_seq seq{static_cast<std::uint32_t>(options.seed), static_cast<std::uint32_t>(options.seed >> 32),
                      static_cast<std::uint32_t>(k)};
    latents.emplace_back(flow.latent(), process, std::mt19937_64(seq));
  }
  const LabelStrength strength = resolve(options.label_strength, model.info.content_names);
  const auto walk_name = std::find(model.info.content_names.begin(), model.info.content_names.end(),
                                   gait_content(Gait::walk));
  const Eigen::Index walk =
      walk_name == model.info.content_names.end() ? -1 : walk_name - model.info.content_names.begin();
  Generator generator(flow, model.info.normalisation, takes, strength);
  start_from_model(generator, model.info, takes, styles[0], contents[0]);
  // The warm-up frames repeat the control of frame 1 (or 0), then the control's own frames.
  const int warmup = warmup_frames(options.warmup_frames, config);
  const int steps = warmup + frames;
  auto source = [&](int i) { return i < warmup ? std::min(1, frames - 1) : i - warmup; };
  Poses displacements(steps, 3);
  std::vector<Eigen::Index> step_styles, step_contents;
  for (int i = 0; i < steps; ++i) {
    displacements.row(i) = control.displacements.row(source(i)).head<3>().cast<double>();
    step_styles.push_back(styles[size_t(source(i))]);
    step_contents.push_back(contents[size_t(source(i))]);
  }
  // The model's control rows: one set for every take, or one a take when they step apart.
  auto control_rows_from = [&](double phase) {
    return model_control(config, displacements,
                         config.gait_clock ? designed_clock(model.info.cadence, displacements, step_styles,
                                                            step_contents, control.fps, phase)
                                           : Poses());
  };
  const double context_phase = start_phase(model.info, styles[0], contents[0]);
  std::vector<Eigen::MatrixXf> control_rows;
  for (int k = 0; k < (options.out_of_step ? takes : 1); ++k)
    control_rows.push_back(control_rows_from(options.out_of_step ? take_phase(options.seed, k) : context_phase));
  FrameControl frame{Eigen::MatrixXf(takes, config.displacement_size), {}, {}};
  ad::Matrix z(takes, config.pose_size);
  auto step = [&](int i) {
    const int t = source(i);
    for (int k = 0; k < takes; ++k)
      frame.displacement.row(k) = control_rows[options.out_of_step ? size_t(k) : 0].row(i);
    frame.styles.assign(size_t(takes), styles[size_t(t)]);
    frame.contents.assign(size_t(takes), contents[size_t(t)]);
    frame.content_strengths.assign(
        size_t(takes), content_strength_at(strength, model.info, walk, styles[size_t(t)], contents[size_t(t)],
                                           displacements.row(i).head<2>().norm() * control.fps));
    for (int k = 0; k < takes; ++k)
      z.row(k) = latents[size_t(k)].next(styles[size_t(t)], options.temperature);
    return generator.next(z, frame);
  };
  // The output is low-passed (kinematics/low_pass.h), the model's context is not: the
  // filter reads the last warm-up frames before the first, and a frame is out once the
  // filter has the frames after it.
  std::vector<FrameLowPass> filters(size_t(takes), FrameLowPass(options.smoothing_hz, control.fps));
  for (int w = 0; w < warmup; ++w) {
    const Eigen::MatrixXf poses = step(w);
    if (w + low_pass_radius(control.fps) >= warmup && poses.allFinite())
      for (int k = 0; k < takes; ++k) filters[size_t(k)].history(poses.row(k).cast<double>());
  }

  const Poses root = control.root.rows() == frames
                         ? Poses(control.root.cast<double>())
                         : root_from_displacements(control.displacements.cast<double>(), Eigen::Vector3d::Zero());
  std::vector<Poses> local(options.on_frame ? 0 : size_t(takes), Poses(frames, config.pose_size));
  auto emit = [&](int t, int k, const Eigen::RowVectorXd& pose) {
    if (!options.on_frame) {
      local[size_t(k)].row(t) = pose;
      return;
    }
    Motion one;
    one.fps = control.fps;
    one.root = root.row(t).cast<float>();
    one.positions = to_world_poses(pose, root.row(t)).cast<float>();
    one.displacements = control.displacements.row(t);
    one.style = track_of({styles[size_t(t)]}, model.info.style_names);
    one.content = track_of({contents[size_t(t)]}, model.info.content_names);
    one.metadata = control.metadata;
    options.on_frame(t, k, one);
  };
  std::vector<int> emitted(size_t(takes), 0);
  auto emit_all = [&](int k, const std::vector<Eigen::RowVectorXd>& ready) {
    for (const Eigen::RowVectorXd& pose : ready) emit(emitted[size_t(k)]++, k, pose);
  };
  for (int t = 0; t < frames; ++t) {
    const Eigen::MatrixXf poses = step(warmup + t);
    if (!poses.allFinite()) throw InputError("generation failed: non-finite pose at frame " + std::to_string(t));
    for (int k = 0; k < takes; ++k) emit_all(k, filters[size_t(k)].push(poses.row(k).cast<double>()));
  }
  // The filters' last frames, frame by frame, each in take order as before.
  std::vector<std::vector<Eigen::RowVectorXd>> rest;
  for (FrameLowPass& filter : filters) rest.push_back(filter.finish());
  for (size_t i = 0; i < rest.front().size(); ++i)
    for (int k = 0; k < takes; ++k) emit(emitted[size_t(k)]++, k, rest[size_t(k)][i]);
  std::vector<Motion> out;
  for (size_t k = 0; k < local.size(); ++k) {
    Motion motion = to_world_motion(local[k], root, control.fps);
    motion.style = track_of(styles, model.info.style_names);
    motion.content = track_of(contents, model.info.content_names);
    motion.metadata = control.metadata;
    out.push_back(std::move(motion));
  }
  return out;
}

Motion transfer_style(const LoadedModel& model, const Motion& content, const Motion& style, double smoothing_hz) {
  const Flow& flow = *model.flow;
  const FlowConfig& config = flow.config();
  check_fps(content, "the content clip");
  check_fps(style, "the style clip");
  for (const Motion* clip : {&content, &style}) {
    const char* which = clip == &content ? "the content clip" : "the style clip";
    if (clip->num_frames() < 1 || clip->positions.rows() != clip->num_frames() || clip->root.rows() != clip->num_frames())
      throw InputError(std::string(which) + " needs positions and a root trajectory");
    if (clip->positions.cols() != config.pose_size)
      throw InputError(std::string(which) + " does not have the model's 21 joints");
    if (!clip->style || !clip->content) throw InputError(std::string(which) + " has no style and content labels");
  }
  // Encode the style clip under its own context.
  const Poses style_root = style.root.cast<double>();
  const Eigen::MatrixXf style_local = to_local_poses(style.positions.cast<double>(), style_root).cast<float>();
  const Eigen::MatrixXf style_displacements =
      model_control(config, displacements_from_root(style_root), config.gait_clock ? recorded_clock(style) : Poses());
  const std::vector<Eigen::Index> style_labels = label_indices(*style.style, model.info.style_names, "style");
  const ad::Matrix latents =
      encode_clip(flow, model.info.normalisation, style_local, style_displacements, style_labels,
                  label_indices(*style.content, model.info.content_names, "content"));
  // Decode along the content clip.
  const int frames = content.num_frames();
  const Poses root = content.root.cast<double>();
  const Eigen::MatrixXf displacements =
      model_control(config, displacements_from_root(root), config.gait_clock ? recorded_clock(content) : Poses());
  const std::vector<Eigen::Index> contents = label_indices(*content.content, model.info.content_names, "content");
  std::vector<Eigen::Index> styles;
  Generator generator(flow, model.info.normalisation, 1);
  generator.start_standing(0, to_local_poses(content.positions.topRows(1).cast<double>(), root.topRows(1))
                                  .cast<float>());
  FrameControl frame{Eigen::MatrixXf(1, config.displacement_size), {0}, {0}};
  auto step = [&](int t, Eigen::Index latent_frame) {
    frame.displacement = displacements.row(t);
    frame.styles[0] = style_labels[size_t(latent_frame)];
    frame.contents[0] = contents[size_t(t)];
    return generator.next(latents.row(latent_frame), frame);
  };
  Poses local(frames, config.pose_size);
  for (int t = 0; t < frames; ++t) {
    const Eigen::Index latent_frame = t % latents.rows();
    const Eigen::MatrixXf pose = step(t, latent_frame);
    if (!pose.allFinite()) throw InputError("transfer failed: non-finite pose at frame " + std::to_string(t));
    local.row(t) = pose.row(0).cast<double>();
    styles.push_back(style_labels[size_t(latent_frame)]);
  }
  Motion motion = to_world_motion(low_pass(local, smoothing_hz, content.fps), root, content.fps);
  motion.style = track_of(styles, model.info.style_names);
  motion.content = track_of(contents, model.info.content_names);
  motion.metadata = content.metadata;
  return motion;
}

}  // namespace svr
