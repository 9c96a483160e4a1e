#include "formats/plan.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>

#include "core/error.h"

namespace svr::plan {

namespace {

using nlohmann::json;

constexpr std::string_view kExpected =
    "expected STATE[@STYLE][:AMOUNT] segments separated by commas, STATE idle, walk or run, AMOUNT a "
    "distance (4m), a duration (2.5s) or rest, e.g. 'walk:4m,run@proud:6m,walk:rest,idle:1s'";

std::string_view trimmed(std::string_view text) {
  const size_t first = text.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  return text.substr(first, text.find_last_not_of(" \t") - first + 1);
}

bool is_name(std::string_view text) {
  if (text.empty()) return false;
  for (char c : text)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  return true;
}

std::string number(double value) {
  char text[64];
  const auto result = std::to_chars(text, text + sizeof text, value);
  return std::string(text, result.ptr);
}

// "4m" -> 4 (distance), "2.5s" -> 2.5 (duration), "rest"; nullopt when it is none of them.
std::optional<std::pair<PlanSegment::Extent, double>> amount_of(std::string_view text) {
  if (text == "rest") return std::pair{PlanSegment::Extent::rest, 0.0};
  if (text.size() < 2) return std::nullopt;
  const char unit = text.back();
  if (unit != 'm' && unit != 's') return std::nullopt;
  const std::string_view digits = text.substr(0, text.size() - 1);
  double value = 0.0;
  const auto result = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (result.ec != std::errc() || result.ptr != digits.data() + digits.size() || !std::isfinite(value))
    return std::nullopt;
  return std::pair{unit == 'm' ? PlanSegment::Extent::distance : PlanSegment::Extent::duration, value};
}

}  // namespace

VelocityPlan parse(std::string_view text) {
  auto fail = [&](const std::string& problem) {
    return UsageError("bad plan '" + std::string(text) + "': " + problem + "; " + std::string(kExpected));
  };
  VelocityPlan plan;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    const std::string_view item =
        trimmed(text.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (item.empty()) throw fail(text.find_first_not_of(" \t") == std::string_view::npos ? "it is empty"
                                                                                          : "a segment is empty");
    const size_t colon = item.find(':');
    const std::string_view head = trimmed(item.substr(0, colon));
    const size_t at = head.find('@');
    const std::string_view state = trimmed(head.substr(0, at));
    PlanSegment segment;
    const std::optional<Gait> gait = gait_from_name(state);
    if (!gait) throw fail("unknown state '" + std::string(state) + "' in '" + std::string(item) + "'");
    segment.gait = *gait;
    if (at != std::string_view::npos) {
      segment.style = std::string(trimmed(head.substr(at + 1)));
      if (!is_name(segment.style))
        throw fail("'" + std::string(item) + "' has the style '" + segment.style +
                   "'; a style is a name of letters, digits, - and _");
    }
    if (colon != std::string_view::npos) {
      const std::string_view amount_text = trimmed(item.substr(colon + 1));
      const auto amount = amount_of(amount_text);
      if (!amount) throw fail("'" + std::string(item) + "' has the amount '" + std::string(amount_text) + "'");
      segment.extent = amount->first;
      segment.amount = amount->second;
    }
    plan.push_back(segment);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (const std::string problem = plan_problem(plan); !problem.empty()) throw fail(problem);
  return plan;
}

VelocityPlan parse_json(std::string_view text, const std::string& where) {
  json document;
  try {
    document = json::parse(text);
  } catch (const json::exception& e) {
    throw InputError(std::string("malformed JSON in plan: ") + e.what(), where);
  }
  if (!document.is_object() || !document.contains("segments") || !document["segments"].is_array())
    throw InputError("a plan is an object with a \"segments\" array", where);
  for (const auto& [key, value] : document.items())
    if (key != "segments") throw InputError("unknown key \"" + key + "\" in plan", where);
  VelocityPlan plan;
  const json& segments = document["segments"];
  for (size_t k = 0; k < segments.size(); ++k) {
    const std::string place = where + ": segments[" + std::to_string(k) + "]";
    const json& item = segments[k];
    if (!item.is_object())
      throw InputError("a plan segment is an object such as {\"state\": \"walk\", \"distance\": 4}", place);
    PlanSegment segment;
    for (const auto& [key, value] : item.items()) {
      if (key == "state") {
        const std::optional<Gait> gait = value.is_string() ? gait_from_name(value.get<std::string>()) : std::nullopt;
        if (!gait)
          throw InputError("unknown state " + value.dump() + "; the states are idle, walk and run", place + ".state");
        segment.gait = *gait;
      } else if (key == "style") {
        if (!value.is_string() || value.get<std::string>().empty())
          throw InputError("style must be a name, not " + value.dump(), place + ".style");
        segment.style = value.get<std::string>();
      } else if (key == "distance" || key == "duration") {
        if (segment.extent != PlanSegment::Extent::rest)
          throw InputError("a segment has a distance or a duration, not both", place);
        if (!value.is_number() || !(value.get<double>() > 0.0) || !std::isfinite(value.get<double>()))
          throw InputError(key + " must be a positive number, not " + value.dump(), place + "." + key);
        segment.extent = key == "distance" ? PlanSegment::Extent::distance : PlanSegment::Extent::duration;
        segment.amount = value.get<double>();
      } else {
        throw InputError("unknown key \"" + key + "\" in plan segment (state, style, distance, duration)", place);
      }
    }
    if (!item.contains("state")) throw InputError("plan segment has no \"state\"", place);
    plan.push_back(segment);
  }
  if (const std::string problem = plan_problem(plan); !problem.empty()) throw InputError(problem, where);
  return plan;
}

std::string format(const VelocityPlan& plan) {
  std::string out;
  for (const PlanSegment& segment : plan) {
    if (!out.empty()) out += ",";
    out += gait_name(segment.gait);
    if (!segment.style.empty()) out += "@" + segment.style;
    switch (segment.extent) {
      case PlanSegment::Extent::distance: out += ":" + number(segment.amount) + "m"; break;
      case PlanSegment::Extent::duration: out += ":" + number(segment.amount) + "s"; break;
      case PlanSegment::Extent::rest: out += ":rest"; break;
    }
  }
  return out;
}

}  // namespace svr::plan
