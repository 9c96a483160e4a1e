// motion-eval's reports: the measures of motion streams and of the benchmark
// (evaluation/benchmark.h) as JSON, and as a table for people. The JSON is the record;
// the table says the same numbers, rounded, with their units. motion-eval(1) lists the keys.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "evaluation/benchmark.h"

namespace svr {

inline constexpr std::string_view kReportFormat = "stylevr-eval";
inline constexpr int kReportVersion = 1;

// The measures of given motion streams.
struct MotionItem {
  std::string name;  // where it came from
  MotionQuality quality;
  // Per classifier target: the intended label (the stream's most frequent one; empty when
  // the stream has none), the recognised one and its probability (the softmax of the
  // windows' mean log-probabilities).
  struct Recognised {
    std::string target, intended, recognised;
    double probability = NAN;
  };
  std::vector<Recognised> recognised;
};

struct MotionReport {
  std::vector<MotionItem> items;
  MotionItem all;                      // the motions as one (combine)
  std::optional<MotionItem> reference; // --reference
  double diversity = NAN;              // --takes: between the motions, cm
  double shifted_diversity = NAN;      // the same, each pair at its best match in time
  std::string bone_reference;          // "median" or "reference"
};

// Measures motions (21 joints, positions and fps; labels for recognition). With a reference
// motion, bone lengths are the reference's medians and the report has its line; with
// takes = true the motions are takes of one control and their diversity is measured.
MotionReport evaluate_motions(const std::vector<Motion>& motions, const std::vector<std::string>& names,
                              const Motion* reference, const std::vector<Classifier>& classifiers, bool takes,
                              const QualityOptions& options);

nlohmann::ordered_json report_json(const MotionReport& report);
std::string report_table(const MotionReport& report);

// `about` is merged in first: what was measured (files, model, options).
nlohmann::ordered_json report_json(const BenchmarkResult& result, const nlohmann::ordered_json& about);
std::string report_table(const BenchmarkResult& result);

}  // namespace svr
