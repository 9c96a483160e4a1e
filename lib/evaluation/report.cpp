#include "evaluation/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "core/error.h"
#include "core/text.h"
#include "formats/motion_stream.h"

namespace svr {

using Json = nlohmann::ordered_json;

namespace {

// NAN and infinities are JSON null.
Json number(double value) { return std::isfinite(value) ? Json(value) : Json(nullptr); }

std::string format(const char* pattern, double value) {
  if (!std::isfinite(value)) return "-";
  char text[64];
  std::snprintf(text, sizeof text, pattern, value);
  return text;
}

std::string pad(const std::string& text, size_t width, bool left = false) {
  if (text.size() >= width) return text;
  const std::string space(width - text.size(), ' ');
  return left ? text + space : space + text;
}

Json quality_json(const MotionQuality& q, double reference_jitter) {
  return {{"frames", q.frames},
          {"foot_sliding_cm_s", number(q.foot_sliding)},
          {"sliding_pairs", q.sliding_pairs},
          {"bone_deviation_percent", number(q.bone_deviation)},
          {"jitter_m_s3", number(q.jitter)},
          {"jitter_ratio", number(q.jitter / reference_jitter)},
          {"floor_penetration_cm", number(q.floor_penetration)},
          {"planted_share", number(q.planted_share)}};
}

Json recognition_json(const Recognition& r) {
  Json confusion = Json::array();
  for (Eigen::Index i = 0; i < r.confusion.rows(); ++i) {
    Json row = Json::array();
    for (Eigen::Index j = 0; j < r.confusion.cols(); ++j) row.push_back(r.confusion(i, j));
    confusion.push_back(row);
  }
  return {{"rate", number(r.rate())}, {"right", r.right()}, {"total", r.total()}, {"labels", r.labels},
          {"confusion", confusion}};
}

std::string percent(double share) { return format("%.0f%%", 100 * share); }

// The quality columns shared by both tables.
const char* kQualityHeader =
    "  sliding  bones  jitter  x real  below  planted";
const char* kQualityUnits =
    "     cm/s      %   m/s^3          floor     feet";

std::string quality_cells(const MotionQuality& q, double reference_jitter) {
  return pad(format("%.1f", q.foot_sliding), 9) + pad(format("%.1f", q.bone_deviation), 7) +
         pad(format("%.1f", q.jitter), 8) + pad(format("%.2f", q.jitter / reference_jitter), 8) +
         pad(format("%.1f", q.floor_penetration), 7) + pad(percent(q.planted_share), 9);
}

std::string most_frequent(const LabelTrack& track) {
  std::map<int, long> counts;
  for (int i : track.index) counts[i] += 1;
  int best = track.index.empty() ? 0 : track.index[0];
  for (const auto& [index, count] : counts)
    if (count > counts[best]) best = index;
  return track.names.empty() ? std::string() : track.names[size_t(best)];
}

MotionItem measure(const Motion& motion, const std::string& name, const std::vector<double>& bones,
                   const std::vector<Classifier>& classifiers, const QualityOptions& options) {
  stream::require(motion, {stream::Field::fps, stream::Field::positions}, name);
  if (motion.positions.cols() != 63)
    throw InputError("the motion has " + std::to_string(motion.positions.cols() / 3) + " joints, not the 21 of the model",
                     name);
  MotionItem item;
  item.name = name;
  try {
    item.quality = motion_quality(motion.positions.cast<double>(), motion.fps, bones, options);
    for (const Classifier& c : classifiers) {
      const LocalMotion local = local_motion(motion);
      const Eigen::RowVectorXf log_p = c.clip_log_probabilities(local.local, local.displacements, motion.fps);
      Eigen::Index best = 0;
      log_p.maxCoeff(&best);
      const std::optional<LabelTrack>& track = c.target == "style" ? motion.style : motion.content;
      const std::string intended = track ? most_frequent(*track) : std::string();
      if (!intended.empty() && std::find(c.label_names.begin(), c.label_names.end(), intended) == c.label_names.end())
        throw InputError("the " + c.target + " classifier does not know " + c.target + " '" + intended + "'; it knows " +
                         join(c.label_names), name);
      // The windows' mean log-probabilities, normalised over the labels.
      const double share = 1.0 / (log_p.array() - log_p(best)).exp().sum();
      item.recognised.push_back({c.target, intended, c.label_names[size_t(best)], share});
    }
  } catch (const InputError& e) {
    throw e.where().empty() ? e.located(name) : e;
  }
  return item;
}

// For each recognition target, how many of the motions with an intended label were
// recognised as it, and how many have one.
std::map<std::string, std::pair<long, long>> recognition_counts(const MotionReport& report) {
  std::map<std::string, std::pair<long, long>> counts;
  for (const MotionItem& item : report.items)
    for (const auto& r : item.recognised)
      if (!r.intended.empty()) {
        counts[r.target].first += r.intended == r.recognised;
        counts[r.target].second += 1;
      }
  return counts;
}

}  // namespace

MotionReport evaluate_motions(const std::vector<Motion>& motions, const std::vector<std::string>& names,
                              const Motion* reference, const std::vector<Classifier>& classifiers, bool takes,
                              const QualityOptions& options) {
  MotionReport report;
  std::vector<double> bones;
  if (reference) {
    stream::require(*reference, {stream::Field::fps, stream::Field::positions}, "the reference");
    bones = median_bone_lengths(reference->positions.cast<double>());
    report.reference = measure(*reference, "reference", {}, classifiers, options);
  }
  report.bone_reference = reference ? "reference" : "median";
  std::vector<MotionQuality> parts;
  for (size_t i = 0; i < motions.size(); ++i) {
    report.items.push_back(measure(motions[i], names[i], bones, classifiers, options));
    parts.push_back(report.items.back().quality);
  }
  report.all.name = "all";
  report.all.quality = combine(parts);
  if (takes) {
    std::vector<Poses> local;
    for (size_t i = 0; i < motions.size(); ++i) {
      if (motions[i].num_frames() != motions.front().num_frames())
        throw InputError("takes of one control need the same frame count: " + std::to_string(motions[i].num_frames()) +
                         " frames, the first has " + std::to_string(motions.front().num_frames()), names[i]);
      local.push_back(local_motion(motions[i]).local);
    }
    report.diversity = pose_diversity(local);
    report.shifted_diversity = pose_diversity(local, kDiversityShiftFrames);
  }
  return report;
}

Json report_json(const MotionReport& report) {
  const double reference_jitter = report.reference ? report.reference->quality.jitter : NAN;
  auto item_json = [&](const MotionItem& item) {
    Json j = {{"name", item.name}};
    j.update(quality_json(item.quality, reference_jitter));
    if (!item.recognised.empty()) {
      Json recognised = Json::object();
      for (const auto& r : item.recognised)
        recognised[r.target] = {{"intended", r.intended.empty() ? Json(nullptr) : Json(r.intended)},
                                {"recognised", r.recognised}, {"probability", number(r.probability)}};
      j["recognition"] = recognised;
    }
    return j;
  };
  Json out = {{"format", kReportFormat}, {"version", kReportVersion}, {"kind", "motions"},
              {"bone_reference", report.bone_reference}};
  Json items = Json::array();
  for (const MotionItem& item : report.items) items.push_back(item_json(item));
  out["motions"] = items;
  Json all = quality_json(report.all.quality, reference_jitter);
  all["motions"] = report.items.size();
  for (const auto& [target, counts] : recognition_counts(report))
    all[target + "_recognition"] = {{"rate", number(double(counts.first) / double(counts.second))},
                                    {"right", counts.first}, {"total", counts.second}};
  if (std::isfinite(report.diversity)) all["diversity_cm"] = report.diversity;
  if (std::isfinite(report.shifted_diversity)) all["shifted_diversity_cm"] = report.shifted_diversity;
  out["all"] = all;
  if (report.reference) out["reference"] = item_json(*report.reference);
  return out;
}

std::string report_table(const MotionReport& report) {
  const double reference_jitter = report.reference ? report.reference->quality.jitter : NAN;
  size_t width = 9;
  for (const MotionItem& item : report.items) width = std::max(width, item.name.size() + 2);
  std::string out = pad("motion", width, true) + pad("frames", 7) + kQualityHeader + "  recognised\n";
  out += pad("", width + 7) + kQualityUnits + "\n";
  auto row = [&](const MotionItem& item, const std::string& recognition = "") {
    std::string line = pad(item.name, width, true) + pad(std::to_string(item.quality.frames), 7) +
                       quality_cells(item.quality, reference_jitter) + " " + recognition;
    for (const auto& r : item.recognised)
      line += " " + r.target + " " + r.recognised + format(" %.0f%%", 100 * r.probability) +
              (r.intended.empty() ? "" : r.intended == r.recognised ? " (right)" : " (wanted " + r.intended + ")");
    return line + "\n";
  };
  for (const MotionItem& item : report.items) out += row(item);
  if (report.items.size() > 1) {
    // The all row's recognition: right of intended, per target in the rows' order.
    const auto counts = recognition_counts(report);
    std::string recognition;
    for (const auto& r : report.items.front().recognised)
      if (const auto it = counts.find(r.target); it != counts.end())
        recognition += " " + r.target + " " + std::to_string(it->second.first) + " of " +
                       std::to_string(it->second.second) + " right";
    out += row(report.all, recognition);
  }
  if (report.reference) out += row(*report.reference);
  out += "bones against " +
         std::string(report.bone_reference == "reference" ? "the reference's median lengths" : "each motion's own median lengths");
  if (std::isfinite(report.diversity))
    out += format("; diversity between the takes %.2f cm", report.diversity) +
           format(" (%.2f at their best match in time)", report.shifted_diversity);
  return out + "\n";
}

Json report_json(const BenchmarkResult& r, const Json& about) {
  Json out = {{"format", kReportFormat}, {"version", kReportVersion}, {"kind", "benchmark"}};
  if (about.is_object()) out.update(about);
  out["test"] = {{"clips", r.test_clips}, {"frames", r.test_frames}};
  auto spread = [](const Spread& s) { return Json{{"mean", number(s.mean)}, {"std", number(s.std)}, {"count", s.count}}; };
  Json sc = spread(r.sc);
  sc["frames"] = r.sc_frames;
  sc["reference"] = spread(r.sc_reference);
  sc["self"] = spread(r.sc_self);
  out["table"] = {{"scoeff", {{"model", number(r.scoeff)}, {"reference", number(r.scoeff_reference)}}},
                  {"sc_cm", sc},
                  {"continuity", {{"test", number(r.continuity_test)}, {"long", number(r.continuity_long)}}},
                  {"nll", {{"test", number(r.nll)}, {"windows", r.nll_windows}}}};
  const double reference_jitter = r.lines.empty() ? NAN : r.lines.front().quality.jitter;
  Json lines = Json::array();
  for (const Line& line : r.lines) {
    Json j = {{"name", line.name}, {"motions", line.motions}};
    j.update(quality_json(line.quality, reference_jitter));
    j["diversity_cm"] = number(line.diversity);
    j["shifted_diversity_cm"] = number(line.shifted_diversity);
    if (line.style) j["style_recognition"] = recognition_json(*line.style);
    if (line.content) j["content_recognition"] = recognition_json(*line.content);
    lines.push_back(j);
  }
  out["lines"] = lines;
  Json clips = Json::array();
  for (size_t i = 0; i < r.codes.clips.size(); ++i)
    clips.push_back({{"name", r.codes.clips[i]}, {"style", r.style_names[size_t(r.codes.styles[i])]},
                     {"pca", {r.codes.projection(long(i), 0), r.codes.projection(long(i), 1)}}});
  out["style_codes"] = {{"styles", r.style_names}, {"clips", clips}};
  return out;
}

std::string report_table(const BenchmarkResult& r) {
  std::string out = "Table I, on the " + std::to_string(r.test_clips) + " test clips (" + std::to_string(r.test_frames) +
                    " frames)                model           real data\n";
  auto line = [&](const std::string& what, const std::string& model, const std::string& real) {
    out += pad(what, 62, true) + pad(model, 16, true) + real + "\n";
  };
  line("SCoeff of the style codes (higher is better)", format("%.3f", r.scoeff),
       format("%.3f", r.scoeff_reference) + " (of the poses)");
  line("SC, transfer to the style input, cm (lower is better)",
       format("%.2f", r.sc.mean) + format(" +- %.2f", r.sc.std),
       format("%.2f", r.sc_reference.mean) + format(" +- %.2f", r.sc_reference.std) + " (two takes)");
  line("  over (pairs of test clips)", std::to_string(r.sc.count), std::to_string(r.sc_reference.count));
  line("SC of a test clip restyled with itself, cm", format("%.2f", r.sc_self.mean) + format(" +- %.2f", r.sc_self.std),
       "");
  line("continuity L_con, teacher-forced test windows (eq. 17)", format("%.4f", r.continuity_test), "");
  line("continuity L_con, long generated trajectories", format("%.4f", r.continuity_long), "");
  line("test NLL per frame, nats (" + std::to_string(r.nll_windows) + " windows)", format("%.2f", r.nll), "");
  out += "\n" + pad("motion", 12, true) + pad("motions", 8) + kQualityHeader + "  diversity  style  content\n";
  out += pad("", 20) + kQualityUnits + "         cm\n";
  const double reference_jitter = r.lines.empty() ? NAN : r.lines.front().quality.jitter;
  for (const Line& l : r.lines)
    out += pad(l.name, 12, true) + pad(std::to_string(l.motions), 8) + quality_cells(l.quality, reference_jitter) +
           pad(format("%.2f", l.diversity), 11) + pad(l.style ? percent(l.style->rate()) : "-", 7) +
           pad(l.content ? percent(l.content->rate()) : "-", 9) + "\n";
  return out;
}

}  // namespace svr
