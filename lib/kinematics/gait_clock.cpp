#include "kinematics/gait_clock.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace svr {

namespace {

// Whether the foot of `side` (0 left, 1 right), its ankle or its toe, is in contact at frame
// t of `contacts` (frames x 4, skeleton21::kFootJoints).
template <typename Flags>
bool foot_down(const Flags& contacts, int t, int side) {
  return contacts(t, 2 * side) || contacts(t, 2 * side + 1);
}

}  // namespace

Poses gait_clock(const FrameFlags& contacts, double fps, const GaitClockOptions& options) {
  const int n = static_cast<int>(contacts.rows());
  Poses out = Poses::Zero(n, 2);
  struct Event {
    int t;     // frame (after merging: the midpoint)
    int side;  // 0: the left foot takes over; 1: the right
    int last;  // the last frame merged into it
  };
  const double merge = options.merge_seconds * fps;
  std::vector<Event> events;
  // A left touchdown and a right lift-off are the cycle's 0 (they coincide where one foot
  // takes over from the other); a right touchdown and a left lift-off are its pi.
  for (int t = 1; t < n; ++t)
    for (int side = 0; side < 2; ++side) {
      const bool now = foot_down(contacts, t, side), before = foot_down(contacts, t - 1, side);
      if (now == before) continue;
      const int half = now ? side : 1 - side;
      // The same half close after: the other foot's touchdown after a flight (or the end of
      // a double support); the event is their midpoint.
      if (!events.empty() && events.back().side == half && t - events.back().last < merge) {
        events.back().last = t;
        continue;
      }
      events.push_back({t, half, t});
    }
  std::vector<Event> kept;
  for (Event e : events) {
    e.t = (e.t + e.last) / 2;
    if (kept.empty() || e.t > kept.back().t) kept.push_back(e);
  }
  events = kept;
  const double max_gap = options.max_step_seconds * fps;
  size_t a = 0;
  while (a < events.size()) {
    std::vector<double> times{double(events[a].t)}, phases{events[a].side == 0 ? 0.0 : M_PI};
    size_t b = a + 1;
    for (; b < events.size(); ++b) {
      const bool alternate = events[b].side != events[b - 1].side;
      const double gap = events[b].t - events[b - 1].t;
      if (gap > (alternate ? max_gap : 2 * max_gap)) break;
      times.push_back(events[b].t);
      phases.push_back(phases.back() + (alternate ? M_PI : 2 * M_PI));
    }
    if (times.size() >= 2) {
      const size_t k = times.size();
      const double first_rate = (phases[1] - phases[0]) / (times[1] - times[0]);
      const double last_rate = (phases[k - 1] - phases[k - 2]) / (times[k - 1] - times[k - 2]);
      const int from = std::max(0, int(std::ceil(times[0] - max_gap)));
      const int to = std::min(n - 1, int(std::floor(times[k - 1] + max_gap)));
      size_t j = 0;
      for (int t = from; t <= to; ++t) {
        double phi;
        if (t <= times[0]) phi = phases[0] + (t - times[0]) * first_rate;
        else if (t >= times[k - 1]) phi = phases[k - 1] + (t - times[k - 1]) * last_rate;
        else {
          while (times[j + 1] < t) ++j;
          phi = phases[j] + (t - times[j]) / (times[j + 1] - times[j]) * (phases[j + 1] - phases[j]);
        }
        out(t, 0) = std::sin(phi);
        out(t, 1) = std::cos(phi);
      }
    }
    a = b;
  }
  return out;
}

Poses clock_features(const Poses& clock) {
  Poses out(clock.rows(), kClockFeatures);
  for (Eigen::Index t = 0; t < clock.rows(); ++t) {
    const double a = clock.row(t).norm(), phi = std::atan2(clock(t, 0), clock(t, 1));
    for (int k = 1; k <= kClockHarmonics; ++k) {
      out(t, 2 * k - 2) = a * std::sin(k * phi);
      out(t, 2 * k - 1) = a * std::cos(k * phi);
    }
  }
  return out;
}

double clock_phase(const Eigen::Ref<const Eigen::RowVectorXd>& clock) { return std::atan2(clock(0), clock(1)); }

bool clock_runs(const Eigen::Ref<const Eigen::RowVectorXd>& clock) { return clock.squaredNorm() > 0.25; }

Poses dataset_gait_clock(const Dataset& dataset, const GaitClockOptions& options) {
  Poses clock = Poses::Zero(dataset.contacts.rows(), 2);
  for (const DatasetClip& clip : dataset.clips)
    clock.middleRows(clip.first_frame, clip.num_frames) =
        gait_clock(dataset.contacts.middleRows(clip.first_frame, clip.num_frames), dataset.fps, options);
  return clock;
}

GaitCadence measure_cadence(const Dataset& dataset, const GaitClockOptions& options, int min_frames) {
  const Eigen::Index styles = Eigen::Index(dataset.style_names.size()), contents = Eigen::Index(dataset.content_names.size());
  const double max_gap = options.max_step_seconds * dataset.fps, min_gap = options.min_step_seconds * dataset.fps;
  std::map<std::pair<int, int>, std::vector<double>> rates, speeds;
  for (const DatasetClip& clip : dataset.clips) {
    if (clip.test) continue;
    // Each foot's touchdowns and lift-offs, in frame order, kind by kind.
    std::vector<std::pair<int, int>> changes[2];  // {frame, side}: [0] touchdowns, [1] lift-offs
    const auto contacts = dataset.contacts.middleRows(clip.first_frame, clip.num_frames);
    for (int t = 1; t < clip.num_frames; ++t)
      for (int side = 0; side < 2; ++side) {
        const bool now = foot_down(contacts, t, side), before = foot_down(contacts, t - 1, side);
        if (now != before) changes[now ? 0 : 1].push_back({t, side});
      }
    int half_cycles = 0, frames = 0, first = clip.num_frames, last = 0;
    for (const auto& kind : changes)
      for (size_t k = 1; k < kind.size(); ++k) {
        const int gap = kind[k].first - kind[k - 1].first;
        if (kind[k].second == kind[k - 1].second || gap > max_gap || gap < min_gap) continue;
        ++half_cycles, frames += gap;
        first = std::min(first, kind[k - 1].first), last = std::max(last, kind[k].first);
      }
    if (frames < min_frames) continue;
    double speed = 0;
    for (int t = first + 1; t <= last; ++t)
      speed += dataset.displacements.row(clip.first_frame + t).head<2>().norm() * dataset.fps;
    rates[{clip.style, clip.content}].push_back(M_PI * half_cycles / frames);
    speeds[{clip.style, clip.content}].push_back(speed / (last - first));
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  };
  GaitCadence cadence{Eigen::MatrixXd::Zero(styles, contents), Eigen::MatrixXd::Zero(styles, contents)};
  for (const auto& [pair, values] : rates) {
    cadence.rate(pair.first, pair.second) = median(values);
    cadence.speed(pair.first, pair.second) = median(speeds[pair]);
  }
  return cadence;
}

Poses designed_clock(const GaitCadence& cadence, const Poses& displacements, const std::vector<Eigen::Index>& styles,
                     const std::vector<Eigen::Index>& contents, double fps, double start_phase) {
  const Eigen::Index frames = displacements.rows();
  Poses clock = Poses::Zero(frames, 2);
  double phase = start_phase;
  for (Eigen::Index t = 0; t < frames; ++t) {
    const Eigen::Index style = styles[size_t(t)], content = contents[size_t(t)];
    const double rate = cadence.rate(style, content), speed = cadence.speed(style, content);
    if (rate <= 0 || speed <= 0) continue;
    const double v = displacements.row(t).head<2>().norm() * fps;
    phase += rate * std::clamp(v / speed, 0.6, 1.2);
    const double size = std::clamp(v / (0.4 * speed), 0.0, 1.0);
    clock.row(t) << size * std::sin(phase), size * std::cos(phase);
  }
  return clock;
}

}  // namespace svr
