#include "synthesis/label_strengths.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace svr {
namespace {

TEST(LabelStrengths, GiveEachOfTheModelsContentsItsValue) {
  const std::vector<std::string> contents = {"jump", "run", "walk"};
  const LabelStrength by_default = resolve(LabelStrengths{}, contents);
  EXPECT_EQ(by_default.style, 1.5f);
  EXPECT_EQ(by_default.contents, (std::vector<float>{1.0f, 2.0f, 1.0f}));
  // The default's run is skipped by a model without runs; a run the user names is not.
  EXPECT_EQ(resolve(LabelStrengths{}, {"jump", "walk"}).contents, (std::vector<float>{1.0f, 1.0f}));
  LabelStrengths named{1.0f, 1.2f, {{"jump", 3.0f}}, true};
  EXPECT_EQ(resolve(named, contents).contents, (std::vector<float>{3.0f, 1.2f, 1.2f}));
  named.named = {{"dance", 2.0f}};
  try {
    resolve(named, contents);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(e.message().find("'dance', which the model does not have (its contents: jump, run, walk)"),
              std::string::npos)
        << e.message();
  }
}

TEST(LabelStrengths, ParseTheOptionsTextAndWriteItBack) {
  LabelStrengths strengths;
  EXPECT_EQ(content_strengths_text(strengths), "run=2");
  EXPECT_EQ(parse_content_strengths("1.2,run=2.5", &strengths), "");
  EXPECT_EQ(strengths.content, 1.2f);
  EXPECT_EQ(strengths.named, (std::vector<std::pair<std::string, float>>{{"run", 2.5f}}));
  EXPECT_TRUE(strengths.names_required);
  EXPECT_EQ(content_strengths_text(strengths), "1.2,run=2.5");
  EXPECT_EQ(parse_content_strengths("3", &strengths), "");
  EXPECT_EQ(strengths.content, 3.0f);
  EXPECT_TRUE(strengths.named.empty());
  EXPECT_EQ(content_strengths_text(strengths), "3");
  // Refused, leaving the strengths as they were.
  for (const char* bad : {"", "x", "0", "-1", "nan", "6", "run=", "=2", "1,2", "run=1,run=2", "run:2", " 2", "2,"}) {
    const std::string problem = parse_content_strengths(bad, &strengths);
    EXPECT_NE(problem.find("is not C, NAME=C or both"), std::string::npos) << bad;
    EXPECT_EQ(strengths.content, 3.0f) << bad;
  }
}

TEST(LabelStrengths, RecordEachOfTheModelsContents) {
  EXPECT_EQ(content_strengths_json(LabelStrengths{}, {"run", "walk"}).dump(), R"({"run":2.0,"walk":1.0})");
}

}  // namespace
}  // namespace svr
