#include "formats/speed_dictionary_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "core/error.h"

namespace svr {
namespace {

SpeedDictionary example() {
  SpeedDictionary d;
  d.fps = 30;
  d.source = "xia-dataset.npz";
  d.options.edge_frames = 5;
  d.options.include_test = true;
  for (auto [style, content, speed] : {std::tuple{"old", "run", 1.1181234567891234}, std::tuple{"old", "walk", 0.9},
                                       std::tuple{"proud", "walk", 1.0 / 3.0}}) {
    GaitStatistics e;
    e.style = style;
    e.content = content;
    e.num_clips = 7;
    e.num_frames = 321;
    e.speed = speed;
    e.speed_spread = 0.1;
    e.speed_min = speed * 0.5;
    e.speed_max = speed * 2;
    e.acceleration = 0.7;
    e.lateral_acceleration = 1.6;
    e.turning_rate = 1.25;
    d.entries.push_back(e);
  }
  d.entries[2].borrowed = {"lateral_acceleration", "turning_rate"};
  return d;
}

std::string error_of(const std::string& text) {
  try {
    speed_dictionary_file::decode(text, "speeds.json");
  } catch (const InputError& e) {
    return e.message();
  }
  return "no error";
}

// The example's text with `from` replaced by `to` (once).
std::string edited(const std::string& from, const std::string& to) {
  std::string text = speed_dictionary_file::encode(example());
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(SpeedDictionaryFile, RoundTripIsExact) {
  const SpeedDictionary d = example();
  const std::string text = speed_dictionary_file::encode(d);
  const SpeedDictionary back = speed_dictionary_file::decode(text, "speeds.json");
  EXPECT_EQ(back.fps, d.fps);
  EXPECT_EQ(back.source, d.source);
  EXPECT_EQ(back.options.edge_frames, 5);
  EXPECT_TRUE(back.options.include_test);
  EXPECT_EQ(back.options.contents, d.options.contents);
  ASSERT_EQ(back.entries.size(), d.entries.size());
  for (size_t i = 0; i < d.entries.size(); ++i) {
    const GaitStatistics &a = d.entries[i], &b = back.entries[i];
    EXPECT_EQ(a.style, b.style);
    EXPECT_EQ(a.content, b.content);
    EXPECT_EQ(a.num_clips, b.num_clips);
    EXPECT_EQ(a.num_frames, b.num_frames);
    EXPECT_EQ(a.speed, b.speed);
    EXPECT_EQ(a.speed_spread, b.speed_spread);
    EXPECT_EQ(a.speed_min, b.speed_min);
    EXPECT_EQ(a.speed_max, b.speed_max);
    EXPECT_EQ(a.acceleration, b.acceleration);
    EXPECT_EQ(a.lateral_acceleration, b.lateral_acceleration);
    EXPECT_EQ(a.turning_rate, b.turning_rate);
    EXPECT_EQ(a.borrowed, b.borrowed);
  }
  EXPECT_EQ(speed_dictionary_file::encode(back), text);
  // Only an entry with borrowed bounds says so.
  EXPECT_EQ(text.find("borrowed"), text.rfind("borrowed"));
  EXPECT_NE(text.find(R"("borrowed":["lateral_acceleration","turning_rate"])"), std::string::npos);
  // One entry a line.
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 5 + 3 + 1);
}

TEST(SpeedDictionaryFile, OptionalValuesHaveDefaults) {
  const SpeedDictionary d = speed_dictionary_file::decode(
      R"({"format": "stylevr-speeds", "version": 1, "entries": [{"style": "old", "content": "walk",
          "speed": 1, "acceleration": 0.5, "lateral_acceleration": 1.5, "turning_rate": 1.5}]})",
      "speeds.json");
  ASSERT_EQ(d.entries.size(), 1u);
  EXPECT_EQ(d.entries[0].speed_min, 1.0);
  EXPECT_EQ(d.entries[0].speed_max, 1.0);
  EXPECT_EQ(d.entries[0].speed_spread, 0.0);
  EXPECT_TRUE(d.entries[0].borrowed.empty());
}

TEST(SpeedDictionaryFile, BadFilesNameThePlace) {
  EXPECT_NE(error_of("{").find("malformed JSON in speed dictionary"), std::string::npos);
  EXPECT_EQ(error_of("[]"), "a speed dictionary must be a JSON object (speeds.json)");
  EXPECT_NE(error_of(R"({"format": "stylevr-motion", "version": 1})")
                .find("not a speed dictionary (velocity-design --build-dictionary writes them) (speeds.json: format)"),
            std::string::npos);
  EXPECT_EQ(error_of(edited("\"version\": 1", "\"version\": 2")),
            "speed dictionary version 2 is not one this tool reads (1 to 1); a newer toolkit wrote it (speeds.json)");
  EXPECT_EQ(error_of(edited("\"source\"", "\"origin\"")),
            "unknown key \"origin\" (see velocity-design(1)) (speeds.json: origin)");
  EXPECT_EQ(error_of(R"({"format": "stylevr-speeds", "version": 1, "entries": []})"),
            "the speed dictionary has no entries (speeds.json: entries)");
  EXPECT_EQ(error_of(R"({"format": "stylevr-speeds", "version": 1})"),
            "missing or not an array (speeds.json: entries)");
  EXPECT_EQ(error_of(edited("\"speed\":0.9,", "\"speed\":-0.9,")),
            "speed of (old, walk) is -0.9; expected a positive number (speeds.json: entries[1].speed)");
  EXPECT_EQ(error_of(edited("\"acceleration\":0.7,", "\"acceleration\":1e-6,")),
            "acceleration of (old, run) is 1e-06; expected 0.01 or more (clips that never change speed or never "
            "turn cannot time a path) (speeds.json: entries[0].acceleration)");
  EXPECT_EQ(error_of(edited("\"speed\":0.9,", "\"speed\":\"fast\",")),
            "must be a number, not \"fast\" (speeds.json: entries[1].speed)");
  EXPECT_EQ(error_of(edited("\"turning_rate\":1.25}", "\"turning\":1.25}")),
            "unknown key \"turning\" (see velocity-design(1)) (speeds.json: entries[0])");
  EXPECT_EQ(error_of(edited("\"style\":\"old\",\"content\":\"walk\"", "\"style\":\"old\",\"content\":\"run\"")),
            "(old, run) has more than one entry (speeds.json: entries[1])");
  EXPECT_EQ(error_of(edited("\"acceleration\":0.7,", "")), "has no acceleration (speeds.json: entries[0])");
  EXPECT_EQ(error_of(edited("[\"lateral_acceleration\",", "[1,")),
            "must be an array of bound names, not [1,\"turning_rate\"] (speeds.json: entries[2].borrowed)");
  EXPECT_EQ(error_of(edited("\"lateral_acceleration\",\"turning_rate\"]", "\"speed\"]")),
            "borrowed names 'speed', not a bound (acceleration, lateral_acceleration, turning_rate) "
            "(speeds.json: entries[2].borrowed)");
  EXPECT_EQ(error_of(edited("\"lateral_acceleration\",\"turning_rate\"]", "\"turning_rate\",\"turning_rate\"]")),
            "borrowed names 'turning_rate' twice (speeds.json: entries[2].borrowed)");
}

TEST(SpeedDictionaryFile, TheCommittedDefaultLoads) {
  const std::string path = std::string(SVR_TEST_FIXTURES_DIR) + "/../../examples/models/default.speeds.json";
  std::ifstream file(path);
  ASSERT_TRUE(file) << "cannot open " << path;
  const std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  const SpeedDictionary d = speed_dictionary_file::decode(text, path);
  EXPECT_EQ(d.styles(), (std::vector<std::string>{"angry", "childlike", "depressed", "neutral", "old", "proud", "sexy",
                                                  "strutting"}));
  EXPECT_EQ(d.contents(), (std::vector<std::string>{"run", "walk"}));
  EXPECT_EQ(d.entries.size(), 16u);
  EXPECT_EQ(d.fps, 30.0);
  EXPECT_FALSE(d.options.include_test);
  EXPECT_FALSE(d.options.include_augmented);
  EXPECT_EQ(speed_dictionary_file::encode(d), text) << "the committed file is not as the writer writes it";
}

}  // namespace
}  // namespace svr
