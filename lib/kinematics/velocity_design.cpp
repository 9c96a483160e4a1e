#include "kinematics/velocity_design.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "core/error.h"
#include "core/text.h"
#include "kinematics/path.h"

namespace svr {

namespace {

constexpr double kNodeSpacing = 0.02;    // m: the speed profile's largest step along the path
constexpr int kMaxFrames = 1'000'000;    // about 9 hours at 30 fps
constexpr double kInfinity = std::numeric_limits<double>::infinity();

std::string fixed(double value, int digits) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", digits, value);
  return text;
}

bool moving(Gait gait) { return gait != Gait::idle; }

// "segment 2 (run for 5 s)", for messages.
std::string segment_name(const PlanSegment& segment, size_t k) {
  std::string out = "plan segment " + std::to_string(k + 1) + " (" + std::string(gait_name(segment.gait));
  if (!segment.style.empty()) out += " " + segment.style;
  switch (segment.extent) {
    case PlanSegment::Extent::distance: out += " for " + fixed(segment.amount, 2) + " m"; break;
    case PlanSegment::Extent::duration: out += " for " + fixed(segment.amount, 2) + " s"; break;
    case PlanSegment::Extent::rest: out += " for the rest of the path"; break;
  }
  return out + ")";
}

// The path with duplicates merged: arc length, positions and the unwrapped heading at each
// point, and the curvature |dyaw / ds| of each step (point j to j + 1), 1/m.
struct ArcPath {
  std::vector<double> s, x, z, yaw, curvature;
  double length() const { return s.back(); }
};

ArcPath arc_path(const Poses& path) {
  if (path.cols() != 3)
    throw InputError("the path has " + std::to_string(path.cols()) + " values per point, expected 3 (x, z, yaw)",
                     "root");
  if (path.rows() < 2)
    throw InputError("the path has " + std::to_string(path.rows()) + " point" + (path.rows() == 1 ? "" : "s") +
                         "; it needs at least 2",
                     "root");
  ArcPath arc;
  for (Eigen::Index t = 0; t < path.rows(); ++t) {
    if (!path.row(t).allFinite())
      throw InputError("path point " + std::to_string(t) + " is not finite", "root[" + std::to_string(t) + "]");
    const double x = path(t, 0), z = path(t, 1), yaw = path(t, 2);
    if (t == 0) {
      arc.s.push_back(0.0), arc.x.push_back(x), arc.z.push_back(z), arc.yaw.push_back(yaw);
      continue;
    }
    const double step = std::hypot(x - arc.x.back(), z - arc.z.back());
    if (step < kCoincidentDistance) continue;
    const double turn = wrap_angle(yaw - wrap_angle(arc.yaw.back()));
    arc.curvature.push_back(std::abs(turn) / step);
    arc.s.push_back(arc.s.back() + step);
    arc.x.push_back(x);
    arc.z.push_back(z);
    arc.yaw.push_back(arc.yaw.back() + turn);
  }
  if (arc.s.size() < 2)
    throw InputError("the path has no length: its " + std::to_string(path.rows()) + " points are all at (" +
                         fixed(path(0, 0), 3) + ", " + fixed(path(0, 1), 3) + ")",
                     "root");
  return arc;
}

// A plan segment with what timing needs.
struct Span {
  PlanSegment plan;
  std::string style;
  const GaitStatistics* stats = nullptr;  // walk and run
  double speed = 0.0;                     // target, m/s
  double length = 0.0;                    // along the path, m (walk and run)
};

// The highest speed at curvature k (1/m) that keeps the measured turning bounds.
double turning_limit(const GaitStatistics& stats, double curvature) {
  if (curvature <= 1e-12) return kInfinity;
  return std::min(std::sqrt(stats.lateral_acceleration / curvature), stats.turning_rate / curvature);
}

// The timed speed profile: nodes along the path with their speed and the times at which
// the character arrives and leaves (they differ where it stands idle); between two nodes
// the speed changes at a constant rate (v^2 linear in s).
struct Profile {
  std::vector<double> s, v, arrive, leave;
  std::vector<int> interval_span;  // span of the step from node i to i + 1
  std::vector<double> span_start, span_end, span_start_time, span_end_time;
  double duration() const { return leave.back(); }
};

Profile time_profile(const ArcPath& path, const std::vector<Span>& spans) {
  Profile p;
  const double length = path.length();
  std::vector<double> dwell{0.0};
  std::vector<bool> rest{true};  // the motion starts at rest
  std::vector<int> span_node(spans.size());
  p.s.push_back(0.0);
  double at = 0.0;
  for (size_t k = 0; k < spans.size(); ++k) {
    const Span& span = spans[k];
    p.span_start.push_back(at);
    span_node[k] = static_cast<int>(p.s.size()) - 1;
    if (!span.stats) {
      rest.back() = true;
      dwell.back() += span.plan.amount;
      p.span_end.push_back(at);
      continue;
    }
    const double end = std::min(at + span.length, length);
    if (end > at) {
      // Breakpoints: the path's points inside the span, and its end.
      std::vector<double> breaks;
      for (auto it = std::upper_bound(path.s.begin(), path.s.end(), at); it != path.s.end() && *it < end; ++it)
        breaks.push_back(*it);
      breaks.push_back(end);
      for (double b : breaks) {
        const double from = p.s.back(), gap = b - from;
        // At least two steps per span, so that a span between two stops has a node in between.
        const int pieces = std::max(breaks.size() == 1 ? 2 : 1, static_cast<int>(std::ceil(gap / kNodeSpacing)));
        for (int i = 1; i <= pieces; ++i) {
          p.s.push_back(i == pieces ? b : from + gap * i / pieces);
          p.interval_span.push_back(static_cast<int>(k));
          dwell.push_back(0.0);
          rest.push_back(false);
        }
      }
      at = end;
    }
    p.span_end.push_back(at);
  }
  rest.back() = true;  // and ends at rest

  const size_t nodes = p.s.size();
  std::vector<double> limit(nodes, kInfinity);
  for (size_t i = 0; i + 1 < nodes; ++i) {
    const Span& span = spans[size_t(p.interval_span[i])];
    const double middle = 0.5 * (p.s[i] + p.s[i + 1]);
    const size_t step = std::min<size_t>(
        std::upper_bound(path.s.begin(), path.s.end(), middle) - path.s.begin() - 1, path.curvature.size() - 1);
    const double highest = std::min(span.speed, turning_limit(*span.stats, path.curvature[step]));
    limit[i] = std::min(limit[i], highest);
    limit[i + 1] = std::min(limit[i + 1], highest);
  }
  for (size_t i = 0; i < nodes; ++i)
    if (rest[i]) limit[i] = 0.0;
  // Constant acceleration forwards (speeding up) and backwards (slowing down).
  p.v = limit;
  p.v[0] = 0.0;
  auto reach = [&](size_t i, double from) {
    const double a = spans[size_t(p.interval_span[i])].stats->acceleration;
    return std::sqrt(from * from + 2.0 * a * (p.s[i + 1] - p.s[i]));
  };
  for (size_t i = 0; i + 1 < nodes; ++i) p.v[i + 1] = std::min(p.v[i + 1], reach(i, p.v[i]));
  for (size_t i = nodes - 1; i-- > 0;) p.v[i] = std::min(p.v[i], reach(i, p.v[i + 1]));

  p.arrive.assign(nodes, 0.0);
  p.leave.assign(nodes, 0.0);
  p.leave[0] = dwell[0];
  for (size_t i = 0; i + 1 < nodes; ++i) {
    // Exact for a constant acceleration: the time is the distance over the mean speed.
    p.arrive[i + 1] = p.leave[i] + 2.0 * (p.s[i + 1] - p.s[i]) / std::max(p.v[i] + p.v[i + 1], 1e-300);
    p.leave[i + 1] = p.arrive[i + 1] + dwell[i + 1];
  }
  double cursor = 0.0;
  for (size_t k = 0; k < spans.size(); ++k) {
    p.span_start_time.push_back(cursor);
    if (!spans[k].stats) {
      cursor += spans[k].plan.amount;
    } else if (p.span_end[k] > p.span_start[k]) {
      size_t last = size_t(span_node[k]);
      while (last + 1 < nodes && p.s[last] < p.span_end[k]) ++last;
      cursor = p.arrive[last];
    }
    p.span_end_time.push_back(cursor);
  }
  return p;
}

// Arc length at time t; `i` is the node search's start, advanced for increasing t.
double distance_at(const Profile& p, double t, size_t& i) {
  while (i + 1 < p.s.size() && t >= p.arrive[i + 1]) ++i;
  if (i + 1 == p.s.size() || t < p.leave[i]) return p.s[i];
  const double gap = p.s[i + 1] - p.s[i], tau = t - p.leave[i];
  const double a = (p.v[i + 1] * p.v[i + 1] - p.v[i] * p.v[i]) / (2.0 * gap);
  return std::clamp(p.s[i] + p.v[i] * tau + 0.5 * a * tau * tau, p.s[i], p.s[i + 1]);
}

// Root (x, z, yaw) at arc length s; `j` is the step search's start, advanced for increasing s.
Eigen::Vector3d root_at(const ArcPath& path, double s, size_t& j) {
  while (j + 2 < path.s.size() && s > path.s[j + 1]) ++j;
  const double u = std::clamp((s - path.s[j]) / (path.s[j + 1] - path.s[j]), 0.0, 1.0);
  auto lerp = [&](const std::vector<double>& v) { return v[j] + u * (v[j + 1] - v[j]); };
  return {lerp(path.x), lerp(path.z), wrap_angle(lerp(path.yaw))};
}

// A standard normal draw that is the same on every platform (Box-Muller on mt19937_64).
double normal_draw(std::uint64_t seed, size_t k) {
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(k)};
  std::mt19937_64 generator(seq);
  const double u1 = (static_cast<double>(generator() >> 11) + 1.0) * 0x1.0p-53;  // (0, 1]
  const double u2 = static_cast<double>(generator() >> 11) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

void check_options(const VelocityOptions& o) {
  if (!(o.fps > 0.0) || !std::isfinite(o.fps)) throw InputError("fps " + shortest(o.fps) + " is not positive");
  if (!(o.speed_scale > 0.0) || !std::isfinite(o.speed_scale))
    throw InputError("speed scale " + shortest(o.speed_scale) + " is not positive");
  if (!(o.speed_variation >= 0.0) || !std::isfinite(o.speed_variation))
    throw InputError("speed variation " + shortest(o.speed_variation) + " is negative");
  if (!(o.tolerance >= 0.0)) throw InputError("tolerance " + shortest(o.tolerance) + " is negative");
}

std::vector<Span> resolve_spans(const VelocityPlan& plan, const SpeedDictionary& dictionary,
                                const VelocityOptions& options) {
  check_plan_styles(plan, dictionary, options);
  std::vector<Span> spans;
  for (size_t k = 0; k < plan.size(); ++k) {
    Span span{plan[k], plan[k].style.empty() ? options.style : plan[k].style};
    if (moving(span.plan.gait)) {
      span.stats = dictionary.find(span.style, std::string(gait_content(span.plan.gait)));
      double speed = span.stats->speed;
      if (options.speed_variation > 0.0)
        speed = std::clamp(speed + options.speed_variation * span.stats->speed_spread * normal_draw(options.seed, k),
                           span.stats->speed_min, span.stats->speed_max);
      span.speed = speed * options.speed_scale;
    }
    spans.push_back(span);
  }
  return spans;
}

}  // namespace

std::string_view gait_name(Gait gait) {
  switch (gait) {
    case Gait::idle: return "idle";
    case Gait::walk: return "walk";
    case Gait::run: return "run";
  }
  return "walk";
}

std::optional<Gait> gait_from_name(std::string_view name) {
  for (Gait gait : {Gait::idle, Gait::walk, Gait::run})
    if (gait_name(gait) == name) return gait;
  return std::nullopt;
}

std::string_view gait_content(Gait gait) { return gait == Gait::run ? "run" : "walk"; }

void check_plan_styles(const VelocityPlan& plan, const SpeedDictionary& dictionary, const VelocityOptions& options) {
  const std::vector<std::string> styles = dictionary.styles();
  for (size_t k = 0; k < plan.size(); ++k) {
    const std::string& style = plan[k].style.empty() ? options.style : plan[k].style;
    if (std::find(styles.begin(), styles.end(), style) == styles.end())
      throw InputError("unknown style '" + style + "'" +
                       (plan[k].style.empty() ? std::string() : " in " + segment_name(plan[k], k)) +
                       "; the speed dictionary's styles are " + join(styles));
    if (!moving(plan[k].gait)) continue;
    const std::string content(gait_content(plan[k].gait));
    if (dictionary.find(style, content)) continue;
    std::vector<std::string> with;
    for (const GaitStatistics& e : dictionary.entries)
      if (e.content == content) with.push_back(e.style);
    throw InputError("the speed dictionary has no entry for (" + style + ", " + content + ") of " +
                     segment_name(plan[k], k) + "; its styles with " + content + " are " +
                     (with.empty() ? std::string("none") : join(with)));
  }
}

std::string plan_problem(const VelocityPlan& plan) {
  if (plan.empty()) return "the plan has no segments";
  int last_moving = -1;
  for (size_t k = 0; k < plan.size(); ++k)
    if (moving(plan[k].gait)) last_moving = static_cast<int>(k);
  if (last_moving < 0) return "the plan has no walk or run segment to cover the path";
  for (size_t k = 0; k < plan.size(); ++k) {
    const PlanSegment& segment = plan[k];
    if (segment.extent != PlanSegment::Extent::rest && (!std::isfinite(segment.amount) || !(segment.amount > 0.0)))
      return "segment " + std::to_string(k + 1) + " has the amount " + shortest(segment.amount) +
             "; expected a positive number";
    if (segment.gait == Gait::idle && segment.extent != PlanSegment::Extent::duration)
      return "segment " + std::to_string(k + 1) + " is idle for " +
             (segment.extent == PlanSegment::Extent::rest ? "the rest of the path" : "a distance") +
             "; idle stands still for a duration";
    if (segment.extent == PlanSegment::Extent::rest && static_cast<int>(k) != last_moving)
      return "segment " + std::to_string(k + 1) + " is for the rest of the path, but only the last walk or run "
             "segment may be";
  }
  return {};
}

VelocityDesign design_velocity(const Poses& path, const VelocityPlan& plan, const SpeedDictionary& dictionary,
                               const VelocityOptions& options) {
  check_options(options);
  if (const std::string problem = plan_problem(plan); !problem.empty()) throw InputError(problem);
  dictionary.validate();
  const ArcPath arc = arc_path(path);
  const double length = arc.length();
  std::vector<Span> spans = resolve_spans(plan, dictionary, options);

  size_t last_moving = 0;
  double fixed_length = 0.0;  // the distances the plan gives
  std::string fixed_parts;    // the first few of them, for the message
  int distances = 0;
  constexpr int kNamedDistances = 6;
  for (size_t k = 0; k < spans.size(); ++k) {
    if (!spans[k].stats) continue;
    last_moving = k;
    if (spans[k].plan.extent == PlanSegment::Extent::distance) {
      fixed_length += spans[k].plan.amount;
      if (++distances <= kNamedDistances)
        fixed_parts += (fixed_parts.empty() ? "" : ", ") + std::string(gait_name(spans[k].plan.gait)) + " " +
                       fixed(spans[k].plan.amount, 2) + " m";
    }
  }
  if (distances > kNamedDistances) fixed_parts += " and " + std::to_string(distances - kNamedDistances) + " more";
  if (fixed_length > length + options.tolerance)
    throw InputError("the plan covers " + fixed(fixed_length, 2) + " m (" + fixed_parts + ") but the path is " +
                     fixed(length, 2) + " m long");

  // Lengths: distances as given, durations solved for, the last moving segment to the end.
  std::vector<size_t> solved;
  for (size_t k = 0; k < spans.size(); ++k) {
    if (!spans[k].stats || k == last_moving) continue;
    if (spans[k].plan.extent == PlanSegment::Extent::distance) spans[k].length = spans[k].plan.amount;
    if (spans[k].plan.extent == PlanSegment::Extent::duration) solved.push_back(k);
  }
  const double available = std::max(0.0, length - fixed_length);
  for (size_t k : solved)
    spans[k].length = std::min(0.5 * spans[k].plan.amount * spans[k].speed, available / double(solved.size() + 1));
  auto others = [&](size_t except) {
    double sum = 0.0;
    for (size_t k = 0; k < spans.size(); ++k)
      if (spans[k].stats && k != except && k != last_moving) sum += spans[k].length;
    return sum;
  };
  // What the last moving segment keeps: its distance, when it has one.
  const double reserve =
      spans[last_moving].plan.extent == PlanSegment::Extent::distance ? spans[last_moving].plan.amount : 0.0;
  auto set_last = [&] { spans[last_moving].length = std::max(0.0, length - others(last_moving)); };
  set_last();
  auto span_time = [&](size_t k) {
    const Profile p = time_profile(arc, spans);
    return p.span_end_time[k] - p.span_start_time[k];
  };
  // Each duration's length by bisection (its time grows with its length), the others
  // held; repeated, since one segment's length moves the speed changes of its neighbours.
  for (int sweep = 0; sweep < 30 && !solved.empty(); ++sweep) {
    double change = 0.0;
    for (size_t k : solved) {
      const double before = spans[k].length;
      double low = 0.0, high = std::max(0.0, length - others(k) - reserve);
      for (int i = 0; i < 60 && high - low > 1e-9; ++i) {
        spans[k].length = 0.5 * (low + high);
        set_last();
        (span_time(k) < spans[k].plan.amount ? low : high) = spans[k].length;
      }
      spans[k].length = 0.5 * (low + high);
      set_last();
      change = std::max(change, std::abs(spans[k].length - before));
    }
    if (change < 1e-7) break;
  }

  const Profile profile = time_profile(arc, spans);
  const double frame_time = 1.0 / options.fps;
  for (size_t k : solved)
    if (std::abs(profile.span_end_time[k] - profile.span_start_time[k] - spans[k].plan.amount) > 1e-3)
      throw InputError(segment_name(plan[k], k) + " does not fit the path: the path is " + fixed(length, 2) +
                       " m long and ends " + fixed(profile.span_end_time[k] - profile.span_start_time[k], 2) +
                       " s into it");
  const Span& last = spans[last_moving];
  const double last_time = profile.span_end_time[last_moving] - profile.span_start_time[last_moving];
  if (last.plan.extent == PlanSegment::Extent::duration && last_time < last.plan.amount - frame_time)
    throw InputError(segment_name(plan[last_moving], last_moving) + " does not fit the path: the path is " +
                     fixed(length, 2) + " m long and ends " + fixed(last_time, 2) + " s into it");

  VelocityDesign design;
  design.fps = options.fps;
  design.length = length;
  design.duration = profile.duration();
  design.extended = (last.plan.extent == PlanSegment::Extent::distance && last.length > last.plan.amount + 1e-6) ||
                    (last.plan.extent == PlanSegment::Extent::duration && last_time > last.plan.amount + 1e-3);
  for (size_t k = 0; k < spans.size(); ++k)
    design.segments.push_back({spans[k].plan, spans[k].style, std::string(gait_content(spans[k].plan.gait)),
                               spans[k].speed, profile.span_start[k], profile.span_end[k],
                               profile.span_start_time[k], profile.span_end_time[k]});

  const double frames_needed = std::ceil(design.duration * options.fps - 1e-9) + 1.0;
  if (frames_needed > kMaxFrames)
    throw InputError("the timed path would last " + fixed(design.duration, 0) + " s (" + fixed(frames_needed, 0) +
                     " frames), more than the limit of " + std::to_string(kMaxFrames) + " frames");
  const int frames = static_cast<int>(frames_needed);
  design.root.resize(frames, 3);
  design.distance.resize(frames);
  size_t node = 0, step = 0, segment = 0;
  std::vector<int> style_of(spans.size()), content_of(spans.size());
  auto label = [](LabelTrack& track, const std::string& name) {
    const auto it = std::find(track.names.begin(), track.names.end(), name);
    if (it != track.names.end()) return static_cast<int>(it - track.names.begin());
    track.names.push_back(name);
    return static_cast<int>(track.names.size()) - 1;
  };
  for (int f = 0; f < frames; ++f) {
    const double t = std::min(f * frame_time, design.duration);
    const double s = distance_at(profile, t, node);
    design.distance[f] = s;
    design.root.row(f) = root_at(arc, s, step).transpose();
    while (segment + 1 < spans.size() && t >= profile.span_end_time[segment]) ++segment;
    design.style.index.push_back(label(design.style, design.segments[segment].style));
    design.content.index.push_back(label(design.content, design.segments[segment].content));
  }
  design.displacements = displacements_from_root(design.root);
  return design;
}

double run_pace_share(const VelocityDesign& design, const TimedSegment& segment, const SpeedDictionary& dictionary) {
  const GaitStatistics* walk = dictionary.find(segment.style, std::string(gait_content(Gait::walk)));
  const GaitStatistics* run = dictionary.find(segment.style, std::string(gait_content(Gait::run)));
  if (segment.plan.gait != Gait::run || !walk || !run) return NAN;
  const double pace = walk->speed + kRunPaceShare * (run->speed - walk->speed);
  int frames = 0, at_pace = 0;
  for (int k = 0; k < design.num_frames(); ++k) {
    const double t = k / design.fps;
    if (t < segment.start_time || t >= segment.end_time) continue;
    ++frames;
    at_pace += design.displacements.row(k).head<2>().norm() * design.fps >= pace;
  }
  return frames > 0 ? static_cast<double>(at_pace) / frames : NAN;
}

Poses path_from_stream(const Motion& stream) {
  if (stream.root.rows() == 0)
    throw InputError("input has no root: a path stream holds root rows (x, z, yaw) (traj-draw-import writes them)");
  if (stream.fps > 0.0)
    throw InputError("input has fps " + shortest(stream.fps) +
                     ": it is already timed, and a path stream has none (remove fps to time its root anew)");
  const std::pair<const char*, bool> others[] = {{"skeleton", stream.skeleton.has_value()},
                                                 {"positions", stream.positions.rows() > 0},
                                                 {"displacements", stream.displacements.rows() > 0},
                                                 {"labels.style", stream.style.has_value()},
                                                 {"labels.content", stream.content.has_value()},
                                                 {"contacts", stream.contacts.has_value()},
                                                 {"rotations", stream.rotations.rows() > 0},
                                                 {"root_translation", stream.root_translation.rows() > 0}};
  for (const auto& [name, present] : others)
    if (present)
      throw InputError(std::string("input has ") + name + ": a path stream holds root rows and metadata only", name);
  return stream.root.cast<double>();
}

Motion to_control_stream(const VelocityDesign& design, const nlohmann::ordered_json& metadata) {
  Motion motion;
  motion.fps = design.fps;
  motion.root = design.root.cast<float>();
  motion.displacements = design.displacements.cast<float>();
  motion.style = design.style;
  motion.content = design.content;
  motion.metadata = metadata;
  return motion;
}

nlohmann::ordered_json describe(const VelocityDesign& design) {
  auto rounded = [](double value) { return std::round(value * 1e4) / 1e4; };
  nlohmann::ordered_json segments = nlohmann::ordered_json::array();
  for (const TimedSegment& s : design.segments)
    segments.push_back({{"state", std::string(gait_name(s.plan.gait))},
                        {"style", s.style},
                        {"content", s.content},
                        {"speed", rounded(s.speed)},
                        {"start", rounded(s.start)},
                        {"end", rounded(s.end)},
                        {"start_time", rounded(s.start_time)},
                        {"end_time", rounded(s.end_time)}});
  return {{"fps", design.fps},
          {"length", rounded(design.length)},
          {"duration", rounded(design.duration)},
          {"frames", design.num_frames()},
          {"segments", segments}};
}

}  // namespace svr
