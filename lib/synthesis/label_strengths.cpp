#include "synthesis/label_strengths.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>

#include "core/error.h"
#include "core/text.h"

namespace svr {

namespace {

// The whole of `text` as a finite number.
bool number_of(const std::string& text, double& value) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text.front()))) return false;
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && std::isfinite(value);
}

}  // namespace

std::string parse_content_strengths(const std::string& text, LabelStrengths* strengths) {
  const std::string problem = "'" + text + "' is not C, NAME=C or both, comma-separated (e.g. 1.2,run=2), each C "
                              "above 0 and at most " + shortest(kMaxLabelStrength);
  std::optional<float> rest;
  std::vector<std::pair<std::string, float>> named;
  size_t begin = 0;
  while (begin <= text.size()) {
    const size_t end = std::min(text.find(',', begin), text.size());
    const std::string item = text.substr(begin, end - begin);
    begin = end + 1;
    const size_t eq = item.find('=');
    const std::string name = eq == std::string::npos ? std::string() : item.substr(0, eq);
    double value = 0.0;
    if (!number_of(eq == std::string::npos ? item : item.substr(eq + 1), value) || !(value > 0.0) ||
        !(value <= kMaxLabelStrength))
      return problem;
    if (eq == std::string::npos) {
      if (rest) return problem;
      rest = static_cast<float>(value);
    } else {
      if (name.empty() || std::any_of(named.begin(), named.end(), [&](const auto& n) { return n.first == name; }))
        return problem;
      named.emplace_back(name, static_cast<float>(value));
    }
  }
  if (strengths) {
    strengths->content = rest.value_or(1.0f);
    strengths->named = std::move(named);
    strengths->names_required = true;
  }
  return {};
}

std::string content_strengths_text(const LabelStrengths& strengths) {
  std::string text = strengths.content == 1.0f && !strengths.named.empty() ? "" : shortest(strengths.content);
  for (const auto& [name, value] : strengths.named) text += (text.empty() ? "" : ",") + name + "=" + shortest(value);
  return text;
}

LabelStrength resolve(const LabelStrengths& strengths, const std::vector<std::string>& content_names) {
  LabelStrength out{strengths.style, std::vector<float>(content_names.size(), strengths.content)};
  for (const auto& [name, value] : strengths.named) {
    const auto it = std::find(content_names.begin(), content_names.end(), name);
    if (it != content_names.end())
      out.contents[size_t(it - content_names.begin())] = value;
    else if (strengths.names_required)
      throw InputError("the content strength names '" + name + "', which the model does not have (its contents: " +
                       join(content_names) + ")");
  }
  return out;
}

nlohmann::ordered_json content_strengths_json(const LabelStrengths& strengths,
                                              const std::vector<std::string>& content_names) {
  const LabelStrength resolved = resolve(strengths, content_names);
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  for (size_t k = 0; k < content_names.size(); ++k) out[content_names[k]] = resolved.content(Eigen::Index(k));
  return out;
}

}  // namespace svr
