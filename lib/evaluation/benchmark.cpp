#include "evaluation/benchmark.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "character/footfix.h"
#include "core/error.h"
#include "core/text.h"
#include "evaluation/clustering.h"
#include "kinematics/velocity_design.h"
#include "model/generation.h"
#include "model/training.h"
#include "synthesis/synthesis.h"

namespace svr {

namespace {

// Generation as flow-sample does it with the benchmark's options.
SampleOptions generation_options(const BenchmarkOptions& options) {
  SampleOptions sample;
  sample.temperature = options.temperature;
  sample.label_strength = options.label_strength;
  sample.latent_correlation = options.latent_correlation;
  sample.smoothing_hz = options.smoothing_hz;
  sample.out_of_step = options.out_of_step;
  return sample;
}

Poses clip_rows(const Poses& all, const DatasetClip& clip) { return all.middleRows(clip.first_frame, clip.num_frames); }

// The first `frames` frames of a motion's per-frame fields (labels and root included).
Motion first_frames(const Motion& motion, int frames) {
  if (motion.num_frames() <= frames) return motion;
  Motion out = motion;
  out.positions = motion.positions.topRows(frames);
  out.root = motion.root.topRows(frames);
  out.displacements = motion.displacements.topRows(frames);
  out.style->index.resize(size_t(frames));
  out.content->index.resize(size_t(frames));
  return out;
}

// The control a user's straight path gets from velocity design (kinematics/velocity_design.h):
// `frames` frames of a walk or run from rest along +z, in `style`, at the dictionary's typical
// speed; the path is long enough that the motion never reaches its end.
Motion designed_control(const SpeedDictionary& speeds, const GaitStatistics& gait, int frames, double fps) {
  VelocityOptions velocity;
  velocity.style = gait.style;
  velocity.fps = fps;
  const double seconds = frames / fps;
  Poses path(2, 3);
  path << 0, 0, 0, 0, gait.speed * seconds + 1.0, 0;
  PlanSegment segment;
  segment.gait = *gait_from_name(gait.content);
  const VelocityDesign design = design_velocity(path, {segment}, speeds, velocity);
  Motion control;
  control.fps = fps;
  control.displacements = design.displacements.topRows(frames).cast<float>();
  control.style = LabelTrack::constant(gait.style, frames);
  control.content = LabelTrack::constant(gait.content, frames);
  return control;
}

std::string label_of(const LabelTrack& track) { return track.names[size_t(track.index[0])]; }

Line quality_line(const std::string& name, const std::vector<Motion>& motions,
                  const std::vector<std::vector<double>>& reference_bones, const QualityOptions& options) {
  Line line;
  line.name = name;
  line.motions = static_cast<long>(motions.size());
  std::vector<MotionQuality> parts;
  for (size_t i = 0; i < motions.size(); ++i)
    parts.push_back(motion_quality(motions[i].positions.cast<double>(), motions[i].fps, reference_bones[i], options));
  line.quality = combine(parts);
  return line;
}

void add_recognition(Line& line, const std::vector<Classifier>& classifiers, const std::vector<Motion>& motions,
                     const std::vector<std::string>& styles, const std::vector<std::string>& contents) {
  for (const Classifier& c : classifiers) {
    if (c.target == "style") line.style = recognise(c, motions, styles);
    if (c.target == "content") line.content = recognise(c, motions, contents);
  }
}

// L_con over batches of `windows` of a dataset, in chunks, weighted by their frame pairs.
double mean_continuity(const Flow& flow, const Dataset& dataset, const Normalisation& normalisation,
                       const std::vector<int>& windows, int window_length, std::uint64_t seed, size_t chunk_size) {
  ad::NoGradGuard no_grad;
  double sum = 0, pairs = 0;
  for (size_t begin = 0; begin < windows.size(); begin += chunk_size) {
    const std::vector<int> chunk(windows.begin() + long(begin),
                                 windows.begin() + long(std::min(windows.size(), begin + chunk_size)));
    const Batch batch = make_batch(dataset, normalisation, chunk, window_length, flow.config());
    const ad::Var loss = continuity_loss(flow, batch, seed + begin);
    if (!loss.defined()) continue;
    sum += loss.value()(0, 0) * batch.pair_weight.sum();
    pairs += batch.pair_weight.sum();
  }
  return pairs > 0 ? sum / pairs : NAN;
}

}  // namespace

Spread spread_of(const std::vector<double>& values) {
  Spread s;
  s.count = static_cast<long>(values.size());
  if (values.empty()) return s;
  double sum = 0;
  for (double v : values) sum += v;
  s.mean = sum / double(values.size());
  if (values.size() > 1) {
    double squares = 0;
    for (double v : values) squares += (v - s.mean) * (v - s.mean);
    s.std = std::sqrt(squares / double(values.size() - 1));
  }
  return s;
}

Motion dataset_motion(const Dataset& dataset, int index) {
  const DatasetClip& clip = dataset.clips.at(size_t(index));
  const Poses local = clip_rows(dataset.poses, clip), displacements = clip_rows(dataset.displacements, clip);
  const Poses root = root_from_displacements(displacements, Eigen::Vector3d::Zero());
  Motion motion;
  motion.fps = dataset.fps;
  motion.positions = to_world_poses(local, root).cast<float>();
  motion.root = root.cast<float>();
  motion.displacements = displacements.cast<float>();
  motion.style = LabelTrack::constant(dataset.style_names[size_t(clip.style)], clip.num_frames);
  motion.content = LabelTrack::constant(dataset.content_names[size_t(clip.content)], clip.num_frames);
  motion.metadata["source"] = clip.name;
  return motion;
}

LocalMotion local_motion(const Motion& motion) {
  const Poses world = motion.positions.cast<double>();
  const Poses root = motion.root.rows() == world.rows() ? Poses(motion.root.cast<double>())
                                                        : root_trajectory(world, motion.fps);
  return {to_local_poses(world, root), displacements_from_root(root)};
}

Recognition recognise(const Classifier& classifier, const std::vector<Motion>& motions,
                      const std::vector<std::string>& intended) {
  Recognition r;
  r.target = classifier.target;
  r.labels = classifier.label_names;
  r.confusion = Eigen::MatrixXi::Zero(classifier.num_labels(), classifier.num_labels());
  for (size_t i = 0; i < motions.size(); ++i) {
    const auto known = std::find(r.labels.begin(), r.labels.end(), intended[i]);
    if (known == r.labels.end())
      throw InputError("the " + r.target + " classifier does not know " + r.target + " '" + intended[i] +
                       "'; it knows " + join(r.labels));
    const LocalMotion m = local_motion(motions[i]);
    r.confusion(known - r.labels.begin(), classifier.classify(m.local, m.displacements, motions[i].fps)) += 1;
  }
  return r;
}

BenchmarkResult run_benchmark(const LoadedModel& model, const Dataset& dataset,
                              const std::vector<Classifier>& classifiers, const SpeedDictionary& speeds,
                              const BenchmarkOptions& options, const std::function<void(const std::string&)>& progress) {
  auto say = [&](const std::string& message) {
    if (progress) progress(message);
  };
  const Flow& flow = *model.flow;
  const int tau = flow.config().context_frames;
  if (dataset.style_names != model.info.style_names || dataset.content_names != model.info.content_names)
    throw InputError("the dataset's labels are not the model's (styles " + join(dataset.style_names) + " against " +
                     join(model.info.style_names) + "; contents " + join(dataset.content_names) + " against " +
                     join(model.info.content_names) + ")");
  if (options.takes < 1 || options.sc_frames < 2 || options.long_frames <= tau + 1)
    throw UsageError("benchmark options out of range");
  BenchmarkResult result;
  result.style_names = dataset.style_names;
  result.content_names = dataset.content_names;
  for (const std::string& name : options.leave_out)
    if (std::none_of(dataset.clips.begin(), dataset.clips.end(),
                     [&](const DatasetClip& clip) { return clip.test && clip.name == name; }))
      throw InputError("'" + name + "' is not a test clip of the dataset, so it cannot be left out");
  auto left_out = [&](const DatasetClip& clip) {
    return std::find(options.leave_out.begin(), options.leave_out.end(), clip.name) != options.leave_out.end();
  };
  std::vector<int> test;
  for (int c = 0; c < static_cast<int>(dataset.clips.size()); ++c)
    if (dataset.clips[size_t(c)].test && dataset.clips[size_t(c)].num_frames > tau && !left_out(dataset.clips[size_t(c)]))
      test.push_back(c);
  if (test.size() < 2) throw InputError("the dataset has fewer than two test clips longer than the model's context");
  std::vector<Motion> real;
  std::vector<std::vector<double>> bones;
  std::vector<std::string> styles, contents;
  for (int c : test) {
    real.push_back(dataset_motion(dataset, c));
    bones.push_back(median_bone_lengths(real.back().positions.cast<double>()));
    styles.push_back(label_of(*real.back().style));
    contents.push_back(label_of(*real.back().content));
    result.test_frames += real.back().num_frames();
  }
  result.test_clips = static_cast<long>(test.size());
  // The long trajectories' test clips, checked before the measures take their time.
  std::vector<size_t> long_sources;
  std::vector<const GaitStatistics*> long_gaits;
  for (size_t i = 0; i < real.size(); ++i)
    if (std::find(options.long_contents.begin(), options.long_contents.end(), contents[i]) != options.long_contents.end())
      if (const GaitStatistics* gait = speeds.find(styles[i], contents[i]); gait && gait_from_name(contents[i])) {
        long_sources.push_back(i);
        long_gaits.push_back(gait);
      }
  if (long_sources.empty())
    throw InputError("no walk or run test clip has its style in the speed dictionary (styles " + join(speeds.styles()) +
                     "), so no path can be timed for the long trajectories");
  const Normalisation& normalisation = model.info.normalisation;
  // The test clips' control as the model sees it (with the gait clock of their contacts).
  const Dataset controlled = control_dataset(dataset, flow.config());

  say("style codes of " + std::to_string(test.size()) + " test clips");
  result.codes.codes.resize(long(test.size()), flow.config().pose_size);
  Eigen::MatrixXd pose_codes(long(test.size()), flow.config().pose_size);
  for (size_t i = 0; i < test.size(); ++i) {
    const DatasetClip& clip = dataset.clips[size_t(test[i])];
    const Eigen::MatrixXf local = clip_rows(dataset.poses, clip).cast<float>();
    const Eigen::MatrixXf displacements = clip_rows(controlled.displacements, clip).cast<float>();
    const ad::Matrix z = encode_clip(flow, normalisation, local, displacements,
                                     std::vector<Eigen::Index>(size_t(clip.num_frames), clip.style),
                                     std::vector<Eigen::Index>(size_t(clip.num_frames), clip.content));
    result.codes.codes.row(long(i)) = z.bottomRows(clip.num_frames - tau).colwise().mean().cast<double>();
    pose_codes.row(long(i)) =
        normalised(local, normalisation, 0).bottomRows(clip.num_frames - tau).colwise().mean().cast<double>();
    result.codes.clips.push_back(clip.name);
    result.codes.styles.push_back(clip.style);
  }
  // The silhouette needs two labels or more and fewer labels than clips.
  const std::set<int> labelled(result.codes.styles.begin(), result.codes.styles.end());
  if (labelled.size() >= 2 && labelled.size() < test.size()) {
    result.scoeff = silhouette_score(result.codes.codes, result.codes.styles);
    result.scoeff_reference = silhouette_score(pose_codes, result.codes.styles);
  }
  result.codes.projection = principal_components(result.codes.codes, 2);

  say("test NLL and teacher-forced continuity");
  std::vector<int> windows;
  for (int w : windows_of(dataset, true, tau))
    if (!left_out(dataset.clips[size_t(dataset.windows[size_t(w)].clip)])) windows.push_back(w);
  result.nll_windows = static_cast<long>(windows.size());
  result.nll = mean_negative_log_likelihood(flow, controlled, normalisation, windows, dataset.options.window);
  result.continuity_test =
      mean_continuity(flow, controlled, normalisation, windows, dataset.options.window, options.seed, 64);

  // The real line: the test clips themselves.
  Line real_line = quality_line("real", real, bones, options.quality);
  {
    std::vector<double> distances, shifted_distances;
    std::vector<double> sc_distances;
    std::vector<Poses> real_local;
    for (const Motion& clip : real) real_local.push_back(local_motion(clip).local);
    for (size_t a = 0; a < real.size(); ++a)
      for (size_t b = 0; b < real.size(); ++b) {
        if (a == b || styles[a] != styles[b] || contents[a] != contents[b]) continue;
        const Poses first = local_motion(first_frames(real[a], options.sc_frames)).local;
        sc_distances.push_back(pose_distance(first, real_local[b]));
        if (a < b) {
          distances.push_back(pose_diversity({real_local[a], real_local[b]}));
          shifted_distances.push_back(pose_diversity({real_local[a], real_local[b]}, kDiversityShiftFrames));
        }
      }
    result.sc_reference = spread_of(sc_distances);
    real_line.diversity = spread_of(distances).mean;
    real_line.shifted_diversity = spread_of(shifted_distances).mean;
  }
  add_recognition(real_line, classifiers, real, styles, contents);

  say("generation along " + std::to_string(test.size()) + " test controls, " + std::to_string(options.takes) +
      " takes each");
  std::vector<Motion> generated;
  std::vector<std::vector<double>> generated_bones;
  std::vector<std::string> generated_styles, generated_contents;
  std::vector<double> diversities, shifted_diversities;
  for (size_t i = 0; i < real.size(); ++i) {
    SampleOptions sample = generation_options(options);
    sample.takes = options.takes;
    sample.seed = options.seed * 1000003u + i;
    std::vector<Motion> takes = sample_motions(model, real[i], sample);
    std::vector<Poses> local_takes;
    for (Motion& take : takes) {
      local_takes.push_back(local_motion(take).local);
      generated.push_back(std::move(take));
      generated_bones.push_back(bones[i]);
      generated_styles.push_back(styles[i]);
      generated_contents.push_back(contents[i]);
    }
    if (local_takes.size() > 1) {
      diversities.push_back(pose_diversity(local_takes));
      shifted_diversities.push_back(pose_diversity(local_takes, kDiversityShiftFrames));
    }
  }
  Line generated_line = quality_line("generated", generated, generated_bones, options.quality);
  generated_line.diversity = spread_of(diversities).mean;
  generated_line.shifted_diversity = spread_of(shifted_diversities).mean;
  add_recognition(generated_line, classifiers, generated, generated_styles, generated_contents);

  std::vector<std::pair<size_t, size_t>> pairs;
  for (size_t a = 0; a < real.size(); ++a)
    for (size_t b = 0; b < real.size(); ++b)
      if (contents[a] == contents[b] && styles[a] != styles[b]) pairs.emplace_back(a, b);
  say("style transfer of " + std::to_string(pairs.size()) + " test pairs");
  std::vector<Motion> transferred;
  std::vector<std::vector<double>> transferred_bones;
  std::vector<std::string> transferred_styles, transferred_contents;
  std::vector<double> sc;
  for (const auto& [content, style] : pairs) {
    Motion out =
        transfer_style(model, first_frames(real[content], options.sc_frames), real[style], options.smoothing_hz);
    sc.push_back(pose_distance(local_motion(out).local, local_motion(real[style]).local));
    result.sc_frames += out.num_frames();
    transferred.push_back(std::move(out));
    transferred_bones.push_back(bones[content]);
    transferred_styles.push_back(styles[style]);
    transferred_contents.push_back(contents[content]);
  }
  result.sc = spread_of(sc);
  std::vector<double> self;
  for (const Motion& clip : real) {
    const Motion restyled = first_frames(clip, options.sc_frames);
    self.push_back(pose_distance(local_motion(transfer_style(model, restyled, clip, options.smoothing_hz)).local,
                                 local_motion(clip).local));
  }
  result.sc_self = spread_of(self);
  Line transferred_line = quality_line("transferred", transferred, transferred_bones, options.quality);
  add_recognition(transferred_line, classifiers, transferred, transferred_styles, transferred_contents);

  say(std::to_string(long_sources.size()) + " designed trajectories of " + std::to_string(options.long_frames) +
      " frames");
  std::vector<Motion> long_motions;
  std::vector<std::vector<double>> long_bones;
  std::vector<std::string> long_styles, long_contents;
  Dataset trajectories;  // the long trajectories as data, for L_con
  trajectories.fps = dataset.fps;
  trajectories.style_names = dataset.style_names;
  trajectories.content_names = dataset.content_names;
  trajectories.poses.resize(long(long_sources.size()) * options.long_frames, flow.config().pose_size);
  trajectories.displacements.resize(long(long_sources.size()) * options.long_frames, 3);
  trajectories.contacts.resize(long(long_sources.size()) * options.long_frames, 4);
  for (size_t k = 0; k < long_sources.size(); ++k) {
    const size_t i = long_sources[k];
    SampleOptions sample = generation_options(options);
    sample.seed = options.seed * 1000003u + 500000u + i;
    Motion motion = std::move(
        sample_motions(model, designed_control(speeds, *long_gaits[k], options.long_frames, dataset.fps), sample)
            .front());
    const LocalMotion local = local_motion(motion);
    const DatasetClip& source = dataset.clips[size_t(test[i])];
    const int first = static_cast<int>(k) * options.long_frames;
    trajectories.clips.push_back({source.name, source.style, source.content, true, Augmentation::none, first,
                                  options.long_frames});
    trajectories.windows.push_back({static_cast<int>(k), 0, options.long_frames});
    trajectories.poses.middleRows(first, options.long_frames) = local.local;
    trajectories.displacements.middleRows(first, options.long_frames) = local.displacements;
    // Their clock read as a real clip's is, from contacts detected as bvh-import detects them.
    trajectories.contacts.middleRows(first, options.long_frames) =
        detect_contacts(motion.positions.cast<double>(), motion.fps, options.quality.contacts);
    long_motions.push_back(std::move(motion));
    long_bones.push_back(bones[i]);
    long_styles.push_back(styles[i]);
    long_contents.push_back(contents[i]);
  }
  std::vector<int> all_trajectories;
  for (int k = 0; k < static_cast<int>(long_sources.size()); ++k) all_trajectories.push_back(k);
  result.continuity_long = mean_continuity(flow, control_dataset(trajectories, flow.config()), normalisation, all_trajectories, options.long_frames,
                                           options.seed + 7, 4);
  Line long_line = quality_line("long", long_motions, long_bones, options.quality);
  add_recognition(long_line, classifiers, long_motions, long_styles, long_contents);
  std::vector<Motion> footfixed;
  for (const Motion& motion : long_motions) {
    FootfixReport report;
    footfixed.push_back(footfix(motion, nullptr, FootfixOptions{}, report));
  }
  Line footfixed_line = quality_line("long-footfixed", footfixed, long_bones, options.quality);
  add_recognition(footfixed_line, classifiers, footfixed, long_styles, long_contents);

  result.lines = {std::move(real_line), std::move(generated_line), std::move(transferred_line), std::move(long_line),
                  std::move(footfixed_line)};
  return result;
}

}  // namespace svr
