#include "kinematics/dataset.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <map>
#include <set>

#include "core/error.h"
#include "core/text.h"
#include "kinematics/augment.h"
#include "kinematics/skeleton21.h"

namespace svr {

namespace {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::uint64_t hash_name(const std::string& name, std::uint64_t seed) {
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a
  for (unsigned char c : name) h = (h ^ c) * 1099511628211ULL;
  return splitmix64(h ^ splitmix64(seed));
}

// A seeded order of names, independent of the order they come in.
bool seeded_before(const std::string& a, const std::string& b, std::uint64_t seed) {
  const std::uint64_t ha = hash_name(a, seed), hb = hash_name(b, seed);
  return ha != hb ? ha < hb : a < b;
}

std::vector<std::string> sorted_unique(std::vector<std::string> names) {
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  return names;
}

int index_of(const std::vector<std::string>& names, const std::string& name) {
  return static_cast<int>(std::lower_bound(names.begin(), names.end(), name) - names.begin());
}

void add_windows(Dataset& dataset, int clip_index) {
  const int length = dataset.clips[clip_index].num_frames;
  const int window = dataset.options.window;
  if (length <= window) {
    dataset.windows.push_back({clip_index, 0, length});
    return;
  }
  int start = 0;
  for (; start + window <= length; start += dataset.options.stride)
    dataset.windows.push_back({clip_index, start, window});
  if (start - dataset.options.stride + window < length)
    dataset.windows.push_back({clip_index, length - window, window});
}

}  // namespace

std::vector<bool> split_by_style(const std::vector<std::string>& names,
                                 const std::vector<std::string>& styles, double fraction,
                                 std::uint64_t seed) {
  std::map<std::string, std::vector<size_t>> by_style;
  for (size_t i = 0; i < names.size(); ++i) by_style[styles[i]].push_back(i);
  std::vector<bool> test(names.size(), false);
  for (auto& [style, members] : by_style) {
    std::sort(members.begin(), members.end(),
              [&](size_t a, size_t b) { return seeded_before(names[a], names[b], seed); });
    size_t count = static_cast<size_t>(std::ceil(fraction * static_cast<double>(members.size())));
    if (fraction <= 0.0 || members.size() < 2) count = 0;
    else count = std::clamp<size_t>(count, 1, members.size() - 1);
    for (size_t k = 0; k < count; ++k) test[members[k]] = true;
  }
  return test;
}

Dataset build_dataset(const std::vector<LabelledClip>& clips, const DatasetOptions& options,
                      const ClipOptions& clip_options) {
  Dataset dataset;
  dataset.options = options;
  std::vector<std::string> styles, contents;
  for (const LabelledClip& c : clips) {
    styles.push_back(c.clip.style);
    contents.push_back(c.clip.content);
    if (dataset.fps == 0.0) dataset.fps = c.clip.fps;
  }
  dataset.style_names = sorted_unique(styles);
  dataset.content_names = sorted_unique(contents);

  for (const std::string& content : options.stitch_contents)
    if (std::find(dataset.content_names.begin(), dataset.content_names.end(), content) == dataset.content_names.end())
      throw InputError("no clips of content '" + content + "' to stitch (contents: " +
                       join(dataset.content_names, ", ") + ")");

  std::vector<std::pair<const Clip*, DatasetClip>> kept;
  std::deque<Clip> augmented;  // owns the augmented copies; `kept` points into it
  auto entry_of = [&](const Clip& clip, bool test, std::uint8_t made) {
    return DatasetClip{clip.name, index_of(dataset.style_names, clip.style),
                       index_of(dataset.content_names, clip.content), test, static_cast<Augmentation>(made), 0,
                       static_cast<int>(clip.num_frames())};
  };
  // A training clip and its mirrored and reversed copies; `made` is 0 for a source clip and
  // Augmentation::stitched for a stitched one.
  auto keep_with_copies = [&](const Clip& clip, std::uint8_t made) {
    DatasetClip entry = entry_of(clip, false, made);
    kept.emplace_back(&clip, entry);
    auto add = [&](Clip copy, Augmentation how) {
      augmented.push_back(std::move(copy));
      entry.augmentation = static_cast<Augmentation>(made | static_cast<std::uint8_t>(how));
      kept.emplace_back(&augmented.back(), entry);
    };
    if (options.mirror) add(mirror(clip), Augmentation::mirrored);
    if (options.reverse) {
      add(reverse_time(clip, clip_options), Augmentation::reversed);
      if (options.mirror) add(mirror(augmented.back()), Augmentation::mirrored_reversed);
    }
  };
  std::map<std::pair<std::string, std::string>, std::vector<const Clip*>> to_stitch;  // by (content, style)
  for (const LabelledClip& c : clips) {
    const int frames = static_cast<int>(c.clip.num_frames());
    if (frames < options.min_frames) {
      dataset.dropped_clips.push_back(c.clip.name);
      dataset.dropped_frames += frames;
      continue;
    }
    if (c.test) {
      kept.emplace_back(&c.clip, entry_of(c.clip, true, 0));
      continue;
    }
    keep_with_copies(c.clip, 0);
    if (std::find(options.stitch_contents.begin(), options.stitch_contents.end(), c.clip.content) !=
        options.stitch_contents.end())
      to_stitch[{c.clip.content, c.clip.style}].push_back(&c.clip);
  }
  for (auto& [labels, sources] : to_stitch) {
    if (sources.size() < 2) continue;
    for (int copy = 0; copy < options.stitch_copies; ++copy) {
      std::vector<const Clip*> order = sources;
      const std::uint64_t seed = options.seed + 1 + std::uint64_t(copy);
      std::sort(order.begin(), order.end(),
                [&](const Clip* x, const Clip* y) { return seeded_before(x->name, y->name, seed); });
      Clip chain = *order[0];
      std::string name = "stitched " + std::to_string(copy + 1) + ": " + order[0]->name;
      for (size_t k = 1; k < order.size(); ++k) {
        const int search = static_cast<int>(std::min(order[k - 1]->num_frames(), order[k]->num_frames()) / 2);
        chain = stitch(chain, *order[k], options.stitch_blend, search, clip_options);
        name += "+" + order[k]->name;
      }
      chain.name = name;
      augmented.push_back(std::move(chain));
      keep_with_copies(augmented.back(), static_cast<std::uint8_t>(Augmentation::stitched));
    }
  }

  long total = 0;
  for (const auto& [clip, entry] : kept) total += entry.num_frames;
  dataset.poses.resize(total, skeleton21::kPoseSize);
  dataset.displacements.resize(total, 3);
  dataset.contacts.resize(total, static_cast<Eigen::Index>(skeleton21::kFootJoints.size()));
  int row = 0;
  for (auto& [clip, entry] : kept) {
    entry.first_frame = row;
    dataset.poses.middleRows(row, entry.num_frames) = clip->local;
    dataset.displacements.middleRows(row, entry.num_frames) = clip->displacements;
    dataset.contacts.middleRows(row, entry.num_frames) = clip->contacts;
    row += entry.num_frames;
    dataset.clips.push_back(entry);
    add_windows(dataset, static_cast<int>(dataset.clips.size()) - 1);
  }

  // Statistics over training frames only; d_0 (always zero) is left out of dx, dz, dyaw.
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(kNumChannels);
  Eigen::VectorXd sum_squares = Eigen::VectorXd::Zero(kNumChannels);
  Eigen::VectorXd count = Eigen::VectorXd::Zero(kNumChannels);
  for (const DatasetClip& entry : dataset.clips) {
    if (entry.test) continue;
    for (int t = 0; t < entry.num_frames; ++t) {
      Eigen::VectorXd channels(kNumChannels);
      channels << dataset.poses.row(entry.first_frame + t).transpose(),
          dataset.displacements.row(entry.first_frame + t).transpose();
      const int used = t == 0 ? skeleton21::kPoseSize : kNumChannels;
      sum.head(used) += channels.head(used);
      sum_squares.head(used) += channels.head(used).cwiseAbs2();
      count.head(used).array() += 1.0;
    }
  }
  dataset.mean = sum.cwiseQuotient(count.cwiseMax(1.0));
  dataset.std = (sum_squares.cwiseQuotient(count.cwiseMax(1.0)) - dataset.mean.cwiseAbs2())
                    .cwiseMax(0.0)
                    .cwiseSqrt();
  for (int c = 0; c < kNumChannels; ++c)
    if (!(dataset.std(c) > 1e-6)) {
      dataset.std(c) = 1.0;
      dataset.constant_channels.push_back(c);
    }
  return dataset;
}

std::vector<StartContext> start_contexts(const Dataset& dataset, int frames) {
  std::map<std::pair<int, int>, const DatasetClip*> first;
  for (const DatasetClip& clip : dataset.clips) {
    if (clip.test || clip.augmentation != Augmentation::none || clip.num_frames < frames) continue;
    const DatasetClip*& chosen = first[{clip.style, clip.content}];
    if (!chosen || clip.name < chosen->name) chosen = &clip;
  }
  std::vector<StartContext> out;
  for (const auto& [labels, clip] : first)
    out.push_back({labels.first, labels.second, dataset.poses.middleRows(clip->first_frame, frames),
                   dataset.displacements.middleRows(clip->first_frame, frames)});
  return out;
}

std::string summarize(const Dataset& dataset) {
  struct Counts {
    int train_clips = 0, test_clips = 0;
    long train_frames = 0, test_frames = 0, augmented_frames = 0;
    int train_windows = 0, test_windows = 0;
  };
  std::vector<Counts> per_style(dataset.style_names.size());
  Counts all;
  for (const DatasetClip& c : dataset.clips) {
    for (Counts* counts : {&per_style[c.style], &all}) {
      if (c.augmentation != Augmentation::none) counts->augmented_frames += c.num_frames;
      else if (c.test) ++counts->test_clips, counts->test_frames += c.num_frames;
      else ++counts->train_clips, counts->train_frames += c.num_frames;
    }
  }
  for (const DatasetWindow& w : dataset.windows) {
    const DatasetClip& c = dataset.clips[w.clip];
    for (Counts* counts : {&per_style[c.style], &all})
      (c.test ? counts->test_windows : counts->train_windows) += 1;
  }
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line,
                "clips: %d train, %d test, %zu dropped (shorter than %d frames, %ld frames)\n",
                all.train_clips, all.test_clips, dataset.dropped_clips.size(),
                dataset.options.min_frames, dataset.dropped_frames);
  out += line;
  std::snprintf(line, sizeof line,
                "frames at %g fps: %ld train, %ld test, %ld more in augmented copies\n",
                dataset.fps, all.train_frames, all.test_frames, all.augmented_frames);
  out += line;
  std::snprintf(line, sizeof line,
                "windows: %d train, %d test (%d frames, a new one every %d; shorter clips "
                "one window)\n",
                all.train_windows, all.test_windows, dataset.options.window,
                dataset.options.stride);
  out += line;
  std::snprintf(line, sizeof line, "%-14s %11s %12s %10s %11s %13s %12s\n", "style",
                "train clips", "train frames", "test clips", "test frames", "train windows",
                "test windows");
  out += line;
  for (size_t s = 0; s < per_style.size(); ++s) {
    const Counts& c = per_style[s];
    std::snprintf(line, sizeof line, "%-14s %11d %12ld %10d %11ld %13d %12d\n",
                  dataset.style_names[s].c_str(), c.train_clips, c.train_frames, c.test_clips,
                  c.test_frames, c.train_windows, c.test_windows);
    out += line;
  }
  if (!dataset.dropped_clips.empty()) {
    out += "dropped:";
    for (const std::string& name : dataset.dropped_clips) out += " " + name;
    out += "\n";
  }
  return out;
}

}  // namespace svr
