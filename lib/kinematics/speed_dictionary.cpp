#include "kinematics/speed_dictionary.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "core/error.h"
#include "core/text.h"
#include "kinematics/root_frame.h"
#include "kinematics/skeleton21.h"

namespace svr {

namespace {

// Linear interpolation between order statistics (numpy.percentile's default); q in [0, 1].
double percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double at = q * static_cast<double>(values.size() - 1);
  const size_t below = static_cast<size_t>(std::floor(at));
  const size_t above = std::min(below + 1, values.size() - 1);
  return values[below] + (at - static_cast<double>(below)) * (values[above] - values[below]);
}

struct Samples {
  std::vector<double> clip_speeds, accelerations, lateral, turning;
  int frames = 0;
};

using Bound = double GaitStatistics::*;
constexpr std::pair<const char*, Bound> kBounds[] = {{"acceleration", &GaitStatistics::acceleration},
                                                     {"lateral_acceleration", &GaitStatistics::lateral_acceleration},
                                                     {"turning_rate", &GaitStatistics::turning_rate}};

// Each bound under kMinimumRate becomes the median of the same content's entries that
// measured it, and is named in `borrowed`; one that no style of the content measured stays.
void borrow_unmeasured_bounds(std::vector<GaitStatistics>& entries) {
  for (const auto& [name, bound] : kBounds) {
    std::map<std::string, std::vector<double>> measured;
    for (const GaitStatistics& e : entries)
      if (e.*bound >= kMinimumRate) measured[e.content].push_back(e.*bound);
    for (GaitStatistics& e : entries) {
      const auto others = measured.find(e.content);
      if (e.*bound >= kMinimumRate || others == measured.end()) continue;
      e.*bound = percentile(others->second, 0.5);
      e.borrowed.push_back(name);
    }
  }
}

}  // namespace

const GaitStatistics* SpeedDictionary::find(const std::string& style, const std::string& content) const {
  for (const GaitStatistics& e : entries)
    if (e.style == style && e.content == content) return &e;
  return nullptr;
}

std::vector<std::string> SpeedDictionary::styles() const {
  std::set<std::string> names;
  for (const GaitStatistics& e : entries) names.insert(e.style);
  return {names.begin(), names.end()};
}

std::vector<std::string> SpeedDictionary::contents() const {
  std::set<std::string> names;
  for (const GaitStatistics& e : entries) names.insert(e.content);
  return {names.begin(), names.end()};
}

void SpeedDictionary::validate() const {
  if (entries.empty()) throw InputError("the speed dictionary has no entries", "entries");
  std::set<std::pair<std::string, std::string>> seen;
  for (size_t i = 0; i < entries.size(); ++i) {
    const GaitStatistics& e = entries[i];
    const std::string where = "entries[" + std::to_string(i) + "]";
    if (e.style.empty() || e.content.empty()) throw InputError("entry has an empty style or content", where);
    if (!seen.insert({e.style, e.content}).second)
      throw InputError("(" + e.style + ", " + e.content + ") has more than one entry", where);
    if (!std::isfinite(e.speed) || !(e.speed > 0.0))
      throw InputError("speed of (" + e.style + ", " + e.content + ") is " + shortest(e.speed) +
                           "; expected a positive number",
                       where + ".speed");
    for (const auto& [name, bound] : kBounds)
      if (!std::isfinite(e.*bound) || !(e.*bound >= kMinimumRate))
        throw InputError(std::string(name) + " of (" + e.style + ", " + e.content + ") is " + shortest(e.*bound) +
                             "; expected " + shortest(kMinimumRate) +
                             " or more (clips that never change speed or never turn cannot time a path)",
                         where + "." + name);
    for (auto name = e.borrowed.begin(); name != e.borrowed.end(); ++name) {
      if (std::none_of(std::begin(kBounds), std::end(kBounds), [&](const auto& b) { return *name == b.first; }))
        throw InputError("borrowed names '" + *name + "', not a bound (acceleration, lateral_acceleration, turning_rate)",
                         where + ".borrowed");
      if (std::find(e.borrowed.begin(), name, *name) != name)
        throw InputError("borrowed names '" + *name + "' twice", where + ".borrowed");
    }
    if (!std::isfinite(e.speed_spread) || e.speed_spread < 0.0)
      throw InputError("speed_spread of (" + e.style + ", " + e.content + ") is " + shortest(e.speed_spread) +
                           "; expected a number of 0 or more",
                       where + ".speed_spread");
    if (!std::isfinite(e.speed_min) || !std::isfinite(e.speed_max) || !(e.speed_min <= e.speed) ||
        !(e.speed <= e.speed_max))
      throw InputError("speed_min " + shortest(e.speed_min) + ", speed " + shortest(e.speed) +
                           " and speed_max " + shortest(e.speed_max) + " of (" + e.style + ", " +
                           e.content + ") are not in increasing order",
                       where);
  }
}

SpeedDictionary measure_speed_dictionary(const Dataset& dataset, const SpeedDictionaryOptions& options) {
  if (!(dataset.fps > 0.0)) throw InputError("the dataset has no frame rate");
  const double fps = dataset.fps;
  std::map<std::pair<std::string, std::string>, Samples> pairs;
  for (const DatasetClip& clip : dataset.clips) {
    const std::string& content = dataset.content_names.at(size_t(clip.content));
    if (std::find(options.contents.begin(), options.contents.end(), content) == options.contents.end()) continue;
    if (clip.test && !options.include_test) continue;
    if (clip.augmentation != Augmentation::none && !options.include_augmented) continue;
    // Interior frames t in [first, last]; d_0 has no predecessor, so t >= 1.
    const int first = std::max(1, options.edge_frames), last = clip.num_frames - 1 - options.edge_frames;
    if (last - first + 1 < std::max(2, options.min_interior_frames)) continue;
    Samples& s = pairs[{dataset.style_names.at(size_t(clip.style)), content}];
    // The hips' floor projection in the clip's own world frame, for the speed changes.
    const Poses root = root_from_displacements(dataset.displacements.middleRows(clip.first_frame, clip.num_frames),
                                               Eigen::Vector3d::Zero());
    const Poses world = to_world_poses(dataset.poses.middleRows(clip.first_frame, clip.num_frames), root);
    Poses hips(clip.num_frames, 2);
    hips << world.col(3 * skeleton21::kHips), world.col(3 * skeleton21::kHips + 2);
    hips = gaussian_smooth(hips, options.acceleration_sigma_seconds * fps);
    auto hips_speed = [&](int t) { return (hips.row(t) - hips.row(t - 1)).norm() * fps; };
    double sum = 0.0;
    for (int t = first; t <= last; ++t) {
      const Eigen::Index row = clip.first_frame + t;
      const double speed = std::hypot(dataset.displacements(row, 0), dataset.displacements(row, 1)) * fps;
      const double turning = std::abs(dataset.displacements(row, 2)) * fps;
      sum += speed;
      if (t > first) s.accelerations.push_back(std::abs(hips_speed(t) - hips_speed(t - 1)) * fps);
      s.lateral.push_back(speed * turning);
      s.turning.push_back(turning);
    }
    s.clip_speeds.push_back(sum / (last - first + 1));
    s.frames += last - first + 1;
  }
  if (pairs.empty())
    throw InputError("the dataset has no " + std::string(options.include_test ? "" : "training ") + "clips of " +
                     join(options.contents) + " long enough to measure (its contents are " +
                     join(dataset.content_names) + ")");
  SpeedDictionary dictionary;
  dictionary.fps = fps;
  dictionary.options = options;
  for (const auto& [key, s] : pairs) {
    GaitStatistics e;
    e.style = key.first;
    e.content = key.second;
    e.num_clips = static_cast<int>(s.clip_speeds.size());
    e.num_frames = s.frames;
    e.speed = percentile(s.clip_speeds, 0.5);
    e.speed_spread = (percentile(s.clip_speeds, 0.75) - percentile(s.clip_speeds, 0.25)) / 1.349;
    e.speed_min = *std::min_element(s.clip_speeds.begin(), s.clip_speeds.end());
    e.speed_max = *std::max_element(s.clip_speeds.begin(), s.clip_speeds.end());
    e.acceleration = percentile(s.accelerations, 0.5);
    e.lateral_acceleration = percentile(s.lateral, options.turning_percentile);
    e.turning_rate = percentile(s.turning, options.turning_percentile);
    dictionary.entries.push_back(e);
  }
  borrow_unmeasured_bounds(dictionary.entries);
  return dictionary;
}

std::string summarize(const SpeedDictionary& dictionary) {
  std::string out = "style        content clips frames speed m/s (spread)  accel m/s2  lateral m/s2  turning rad/s\n";
  char line[160];
  for (const GaitStatistics& e : dictionary.entries) {
    std::snprintf(line, sizeof line, "%-12s %-7s %5d %6d %9.3f (%.3f) %11.2f %13.2f %14.2f\n", e.style.c_str(),
                  e.content.c_str(), e.num_clips, e.num_frames, e.speed, e.speed_spread, e.acceleration,
                  e.lateral_acceleration, e.turning_rate);
    out += line;
    if (!e.borrowed.empty())
      out += "  (" + e.style + ", " + e.content + ") " + join(e.borrowed) + ": the other styles' median, under " +
             shortest(kMinimumRate) + " in its own clips\n";
  }
  return out;
}

}  // namespace svr
