#include "formats/plan.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace svr {
namespace {

using Extent = PlanSegment::Extent;

std::string usage_error(const std::string& text) {
  try {
    plan::parse(text);
  } catch (const UsageError& e) {
    return e.what();
  }
  return "no error";
}

std::string input_error(const std::string& json) {
  try {
    plan::parse_json(json, "plan.json");
  } catch (const InputError& e) {
    return e.message();
  }
  return "no error";
}

TEST(Plan, ParsesTheStringForm) {
  const VelocityPlan p = plan::parse("walk:4m, run@proud:6.5m ,walk:rest,idle:1s");
  ASSERT_EQ(p.size(), 4u);
  EXPECT_EQ(p[0], (PlanSegment{Gait::walk, "", Extent::distance, 4.0}));
  EXPECT_EQ(p[1], (PlanSegment{Gait::run, "proud", Extent::distance, 6.5}));
  EXPECT_EQ(p[2], (PlanSegment{Gait::walk, "", Extent::rest, 0.0}));
  EXPECT_EQ(p[3], (PlanSegment{Gait::idle, "", Extent::duration, 1.0}));
  // No amount is the rest of the path.
  EXPECT_EQ(plan::parse("idle:2s,walk@old:3s,run"),
            (VelocityPlan{{Gait::idle, "", Extent::duration, 2.0}, {Gait::walk, "old", Extent::duration, 3.0},
                          {Gait::run, "", Extent::rest, 0.0}}));
}

TEST(Plan, FormatReadsBack) {
  for (const char* text :
       {"walk:4m,run@proud:6.5m,walk:rest,idle:1s", "walk:0.1m,run:rest", "idle:0.25s,walk@x-y_1:rest"}) {
    const VelocityPlan p = plan::parse(text);
    EXPECT_EQ(plan::format(p), text);
    EXPECT_EQ(plan::parse(plan::format(p)), p);
  }
  EXPECT_EQ(plan::format(plan::parse("walk")), "walk:rest");
}

TEST(Plan, StringErrorsQuoteThePlanAndShowTheForm) {
  const std::string form = "expected STATE[@STYLE][:AMOUNT] segments separated by commas";
  const std::string e = usage_error("walk:4x,run");
  EXPECT_EQ(e.rfind("bad plan 'walk:4x,run': 'walk:4x' has the amount '4x'; ", 0), 0u) << e;
  EXPECT_NE(e.find(form), std::string::npos) << e;
  EXPECT_NE(e.find("e.g. 'walk:4m,run@proud:6m,walk:rest,idle:1s'"), std::string::npos) << e;
  EXPECT_NE(usage_error("jog:4m").find("unknown state 'jog' in 'jog:4m'"), std::string::npos);
  EXPECT_NE(usage_error("").find("it is empty"), std::string::npos);
  EXPECT_NE(usage_error("walk:2m,,run").find("a segment is empty"), std::string::npos);
  EXPECT_NE(usage_error("walk@:2m").find("style"), std::string::npos);
  EXPECT_NE(usage_error("walk:-1m").find("amount -1"), std::string::npos);
  EXPECT_NE(usage_error("walk:0m").find("amount 0"), std::string::npos);
  EXPECT_NE(usage_error("walk:2").find("amount '2'"), std::string::npos);
  EXPECT_NE(usage_error("walk:nanm").find("amount 'nanm'"), std::string::npos);
  EXPECT_NE(usage_error("idle:2m,walk").find("idle stands still for a duration"), std::string::npos);
  EXPECT_NE(usage_error("walk:rest,run:2m").find("only the last walk or run segment"), std::string::npos);
  EXPECT_NE(usage_error("idle:2s").find("no walk or run segment"), std::string::npos);
  for (const char* bad : {"walk:4x", "jog", "", "idle:1m,walk"}) EXPECT_THROW(plan::parse(bad), UsageError) << bad;
}

TEST(Plan, ParsesTheJsonForm) {
  const VelocityPlan p = plan::parse_json(R"({"segments": [{"state": "walk", "style": "old", "distance": 4},
      {"state": "run", "duration": 2.5}, {"state": "walk"}, {"state": "idle", "duration": 1}]})", "plan.json");
  EXPECT_EQ(plan::format(p), "walk@old:4m,run:2.5s,walk:rest,idle:1s");
}

TEST(Plan, JsonErrorsNameThePlace) {
  EXPECT_NE(input_error("{").find("malformed JSON in plan"), std::string::npos);
  EXPECT_EQ(input_error("[]"), "a plan is an object with a \"segments\" array (plan.json)");
  EXPECT_EQ(input_error(R"({"segments": [], "x": 1})"), "unknown key \"x\" in plan (plan.json)");
  EXPECT_EQ(input_error(R"({"segments": [{"state": "jog"}]})"),
            "unknown state \"jog\"; the states are idle, walk and run (plan.json: segments[0].state)");
  EXPECT_EQ(input_error(R"({"segments": [{"state": "walk", "distance": -2}]})"),
            "distance must be a positive number, not -2 (plan.json: segments[0].distance)");
  EXPECT_EQ(input_error(R"({"segments": [{"state": "walk", "distance": 2, "duration": 1}]})"),
            "a segment has a distance or a duration, not both (plan.json: segments[0])");
  EXPECT_EQ(input_error(R"({"segments": [{"distance": 2}]})"),
            "plan segment has no \"state\" (plan.json: segments[0])");
  EXPECT_NE(input_error(R"({"segments": [{"state": "walk", "speed": 2}]})").find("unknown key \"speed\""),
            std::string::npos);
  EXPECT_EQ(input_error(R"({"segments": []})"), "the plan has no segments (plan.json)");
}

}  // namespace
}  // namespace svr
