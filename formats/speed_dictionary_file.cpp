#include "formats/speed_dictionary_file.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "core/error.h"

namespace svr::speed_dictionary_file {

namespace {

using Json = nlohmann::ordered_json;

[[noreturn]] void bad(const std::string& what, const std::string& field, const std::string& where) {
  throw InputError(what, where + ": " + field);
}

std::string member(const std::string& field, const char* key) { return field.empty() ? key : field + "." + key; }

double number_of(const Json& object, const char* key, const std::string& field, const std::string& where) {
  const Json& value = object[key];
  if (!value.is_number() || !std::isfinite(value.get<double>()))
    bad("must be a number, not " + value.dump(), member(field, key), where);
  return value.get<double>();
}

int count_of(const Json& object, const char* key, const std::string& field, const std::string& where) {
  const Json& value = object[key];
  if (!value.is_number_integer() || value.get<long>() < 0 || value.get<long>() > 1'000'000'000)
    bad("must be a count, not " + value.dump(), member(field, key), where);
  return value.get<int>();
}

std::string name_of(const Json& object, const char* key, const std::string& field, const std::string& where) {
  const Json& value = object[key];
  if (!value.is_string() || value.get<std::string>().empty())
    bad("must be a name, not " + value.dump(), member(field, key), where);
  return value.get<std::string>();
}

void check_keys(const Json& object, const std::set<std::string>& known, const std::string& field,
                const std::string& where) {
  for (const auto& [key, value] : object.items())
    if (!known.count(key))
      bad("unknown key \"" + key + "\" (see velocity-design(1))", field.empty() ? key : field, where);
}

SpeedDictionaryOptions read_measured(const Json& m, const std::string& where) {
  if (!m.is_object()) bad("must be an object", "measured", where);
  check_keys(m, {"contents", "edge_frames", "min_interior_frames", "turning_percentile",
                 "acceleration_sigma_seconds", "include_test", "include_augmented"},
             "measured", where);
  SpeedDictionaryOptions o;
  if (m.contains("contents")) {
    if (!m["contents"].is_array()) bad("must be an array of names", "measured.contents", where);
    o.contents.clear();
    for (const Json& name : m["contents"]) {
      if (!name.is_string()) bad("not a name: " + name.dump(), "measured.contents", where);
      o.contents.push_back(name.get<std::string>());
    }
  }
  if (m.contains("edge_frames")) o.edge_frames = count_of(m, "edge_frames", "measured", where);
  if (m.contains("min_interior_frames")) o.min_interior_frames = count_of(m, "min_interior_frames", "measured", where);
  if (m.contains("turning_percentile")) o.turning_percentile = number_of(m, "turning_percentile", "measured", where);
  if (m.contains("acceleration_sigma_seconds"))
    o.acceleration_sigma_seconds = number_of(m, "acceleration_sigma_seconds", "measured", where);
  for (const char* key : {"include_test", "include_augmented"})
    if (m.contains(key)) {
      if (!m[key].is_boolean())
        bad("must be true or false, not " + m[key].dump(), std::string("measured.") + key, where);
      (std::string(key) == "include_test" ? o.include_test : o.include_augmented) = m[key].get<bool>();
    }
  return o;
}

}  // namespace

std::string encode(const SpeedDictionary& dictionary) {
  const SpeedDictionaryOptions& o = dictionary.options;
  const Json measured = {{"contents", o.contents},
                         {"edge_frames", o.edge_frames},
                         {"min_interior_frames", o.min_interior_frames},
                         {"turning_percentile", o.turning_percentile},
                         {"acceleration_sigma_seconds", o.acceleration_sigma_seconds},
                         {"include_test", o.include_test},
                         {"include_augmented", o.include_augmented}};
  std::string out = "{\"format\": " + Json(kFormatName).dump() + ", \"version\": " + std::to_string(kVersion) +
                    ",\n\"fps\": " + Json(dictionary.fps).dump() + ",\n\"source\": " + Json(dictionary.source).dump() +
                    ",\n\"measured\": " + measured.dump() + ",\n\"entries\": [";
  for (size_t i = 0; i < dictionary.entries.size(); ++i) {
    const GaitStatistics& e = dictionary.entries[i];
    Json entry = {{"style", e.style},
                  {"content", e.content},
                  {"clips", e.num_clips},
                  {"frames", e.num_frames},
                  {"speed", e.speed},
                  {"speed_spread", e.speed_spread},
                  {"speed_min", e.speed_min},
                  {"speed_max", e.speed_max},
                  {"acceleration", e.acceleration},
                  {"lateral_acceleration", e.lateral_acceleration},
                  {"turning_rate", e.turning_rate}};
    if (!e.borrowed.empty()) entry["borrowed"] = e.borrowed;
    out += (i ? ",\n  " : "\n  ") + entry.dump();
  }
  return out + "\n]}\n";
}

SpeedDictionary decode(std::string_view text, const std::string& where) {
  Json doc;
  try {
    doc = Json::parse(text);
  } catch (const Json::exception& e) {
    std::string what = e.what();
    if (const size_t at = what.find("] "); at != std::string::npos) what = what.substr(at + 2);
    throw InputError("malformed JSON in speed dictionary: " + what, where);
  }
  if (!doc.is_object()) throw InputError("a speed dictionary must be a JSON object", where);
  if (!doc.contains("format") || doc["format"] != kFormatName)
    bad("is " + (doc.contains("format") ? doc["format"].dump() : std::string("missing")) + ", expected \"" +
            std::string(kFormatName) + "\": not a speed dictionary (velocity-design --build-dictionary writes them)",
        "format", where);
  if (!doc.contains("version") || !doc["version"].is_number_integer())
    bad("missing or not an integer: every speed dictionary states its version", "version", where);
  if (const long version = doc["version"].get<long>(); version < 1 || version > kVersion)
    throw InputError("speed dictionary version " + std::to_string(version) + " is not one this tool reads (1 to " +
                         std::to_string(kVersion) + "); a newer toolkit wrote it",
                     where);
  check_keys(doc, {"format", "version", "fps", "source", "measured", "entries"}, "", where);
  SpeedDictionary d;
  if (doc.contains("fps")) {
    d.fps = number_of(doc, "fps", "", where);
    if (!(d.fps > 0.0)) bad("must be a positive number, not " + doc["fps"].dump(), "fps", where);
  }
  if (doc.contains("source")) {
    if (!doc["source"].is_string()) bad("must be a string, not " + doc["source"].dump(), "source", where);
    d.source = doc["source"].get<std::string>();
  }
  if (doc.contains("measured")) d.options = read_measured(doc["measured"], where);
  if (!doc.contains("entries") || !doc["entries"].is_array()) bad("missing or not an array", "entries", where);
  const Json& entries = doc["entries"];
  for (size_t i = 0; i < entries.size(); ++i) {
    const std::string field = "entries[" + std::to_string(i) + "]";
    const Json& item = entries[i];
    if (!item.is_object()) bad("must be an object", field, where);
    check_keys(item, {"style", "content", "clips", "frames", "speed", "speed_spread", "speed_min", "speed_max",
                      "acceleration", "lateral_acceleration", "turning_rate", "borrowed"},
               field, where);
    for (const char* key : {"style", "content", "speed", "acceleration", "lateral_acceleration", "turning_rate"})
      if (!item.contains(key)) bad("has no " + std::string(key), field, where);
    GaitStatistics e;
    e.style = name_of(item, "style", field, where);
    e.content = name_of(item, "content", field, where);
    e.speed = number_of(item, "speed", field, where);
    e.speed_spread = item.contains("speed_spread") ? number_of(item, "speed_spread", field, where) : 0.0;
    e.speed_min = item.contains("speed_min") ? number_of(item, "speed_min", field, where) : e.speed;
    e.speed_max = item.contains("speed_max") ? number_of(item, "speed_max", field, where) : e.speed;
    e.acceleration = number_of(item, "acceleration", field, where);
    e.lateral_acceleration = number_of(item, "lateral_acceleration", field, where);
    e.turning_rate = number_of(item, "turning_rate", field, where);
    if (item.contains("clips")) e.num_clips = count_of(item, "clips", field, where);
    if (item.contains("frames")) e.num_frames = count_of(item, "frames", field, where);
    if (item.contains("borrowed")) {
      const Json& names = item["borrowed"];
      if (!names.is_array() || !std::all_of(names.begin(), names.end(), [](const Json& n) { return n.is_string(); }))
        bad("must be an array of bound names, not " + names.dump(), field + ".borrowed", where);
      e.borrowed = names.get<std::vector<std::string>>();
    }
    d.entries.push_back(e);
  }
  try {
    d.validate();
  } catch (const InputError& e) {
    throw e.located(where);
  }
  return d;
}

}  // namespace svr::speed_dictionary_file
