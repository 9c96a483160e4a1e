#include "evaluation/report.h"

#include <gtest/gtest.h>

namespace svr {
namespace {

// Three motions with a style and a content recognised, the intended labels given on all
// but the last one's content.
MotionReport three_motions() {
  MotionReport report;
  report.bone_reference = "median";
  const std::vector<std::vector<MotionItem::Recognised>> recognised = {
      {{"style", "old", "old", 0.9}, {"content", "run", "walk", 0.8}},
      {{"style", "proud", "old", 0.6}, {"content", "walk", "walk", 0.7}},
      {{"style", "old", "old", 0.7}, {"content", "", "walk", 0.9}}};
  for (size_t i = 0; i < recognised.size(); ++i) {
    MotionItem item;
    item.name = "m" + std::to_string(i);
    item.quality.frames = 30;
    item.recognised = recognised[i];
    report.items.push_back(item);
  }
  report.all.name = "all";
  report.all.quality.frames = 90;
  return report;
}

TEST(MotionsReport, TheAllLineCountsTheMotionsRecognisedAsTheirLabels) {
  const nlohmann::ordered_json all = report_json(three_motions())["all"];
  EXPECT_EQ(all["motions"], 3);
  EXPECT_EQ(all["style_recognition"]["right"], 2);
  EXPECT_EQ(all["style_recognition"]["total"], 3);
  // A motion without an intended content is not counted.
  EXPECT_EQ(all["content_recognition"]["right"], 1);
  EXPECT_EQ(all["content_recognition"]["total"], 2);
  EXPECT_DOUBLE_EQ(all["content_recognition"]["rate"].get<double>(), 0.5);
}

TEST(MotionsReport, TheTablesAllRowSaysTheSameCountsInTheRowsOrder) {
  const std::string table = report_table(three_motions());
  const size_t all = table.find("\nall ");
  ASSERT_NE(all, std::string::npos) << table;
  const std::string row = table.substr(all + 1, table.find('\n', all + 1) - all - 1);
  EXPECT_NE(row.find("style 2 of 3 right content 1 of 2 right"), std::string::npos) << row;
  EXPECT_NE(table.find("m1 "), std::string::npos);
  EXPECT_NE(table.find("style old 60% (wanted proud)"), std::string::npos) << table;
}

TEST(MotionsReport, OneMotionHasNoAllRow) {
  MotionReport report = three_motions();
  report.items.resize(1);
  EXPECT_EQ(report_table(report).find("\nall "), std::string::npos);
}

}  // namespace
}  // namespace svr
