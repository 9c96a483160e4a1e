#include "formats/classifier_file.h"

#include <gtest/gtest.h>

#include "../evaluation/evaluation_test_util.h"
#include "core/error.h"
#include "formats/npz.h"

namespace svr {
namespace {

std::vector<Classifier> trained() {
  ClassifierOptions options;
  options.steps = 50;
  return {train_classifier(test::synthetic_dataset(), "style", options),
          train_classifier(test::synthetic_dataset(), "content", options)};
}

TEST(ClassifierFile, ReadsBackWhatItWrote) {
  const std::vector<Classifier> classifiers = trained();
  const std::string bytes = classifier_file::encode(classifiers);
  const std::vector<Classifier> back = classifier_file::decode(bytes, "c.npz");
  ASSERT_EQ(back.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back[i].target, classifiers[i].target);
    EXPECT_EQ(back[i].label_names, classifiers[i].label_names);
    EXPECT_EQ(back[i].window, classifiers[i].window);
    EXPECT_EQ(back[i].hidden_weight, classifiers[i].hidden_weight);
    EXPECT_EQ(back[i].output_bias, classifiers[i].output_bias);
    EXPECT_EQ(back[i].feature_std, classifiers[i].feature_std);
    EXPECT_EQ(back[i].training, classifiers[i].training);
  }
  EXPECT_EQ(classifier_file::encode(back), bytes);
  EXPECT_NE(classifier_file::find(back, "content"), nullptr);
  EXPECT_EQ(classifier_file::find(back, "tempo"), nullptr);
}

// root_rates is kept; a file written before it had the entry holds classifiers of all the
// features.
TEST(ClassifierFile, KeepsWhetherTheFeaturesHoldTheRootRates) {
  std::vector<Classifier> classifiers = trained();
  classifiers[1].root_rates = false;
  const std::string bytes = classifier_file::encode(classifiers);
  const std::vector<Classifier> back = classifier_file::decode(bytes, "c.npz");
  EXPECT_TRUE(back[0].root_rates);
  EXPECT_FALSE(back[1].root_rates);
  npz::Entries older;
  for (const auto& entry : npz::decode(bytes, "c.npz"))
    if (entry.first.find("root_rates") == std::string::npos) older.push_back(entry);
  for (const Classifier& c : classifier_file::decode(npz::encode(older), "c.npz")) EXPECT_TRUE(c.root_rates);
}

std::string message_of(const std::string& bytes) {
  try {
    classifier_file::decode(bytes, "c.npz");
  } catch (const InputError& e) {
    return e.message();
  }
  return "no error";
}

TEST(ClassifierFile, SaysWhichArrayIsMissingOrOfTheWrongShape) {
  const std::string bytes = classifier_file::encode(trained());
  npz::Entries entries = npz::decode(bytes, "c.npz");
  auto without = [&](const std::string& name) {
    npz::Entries copy;
    for (const auto& entry : entries)
      if (entry.first != name) copy.push_back(entry);
    return npz::encode(copy);
  };
  EXPECT_EQ(message_of(without("content/output_weight")), "classifier file has no 'content/output_weight' (c.npz)");
  npz::Entries reshaped = entries;
  for (auto& [name, array] : reshaped)
    if (name == "style/hidden_bias") array.shape = {2, array.shape[1] / 2};
  EXPECT_EQ(message_of(npz::encode(reshaped)), "'style/hidden_bias' is (2, 32), expected (1, 64) (c.npz)");
  npz::Entries other = entries;
  other[0].second = npy::Array::from_string("stylevr-model");
  EXPECT_EQ(message_of(npz::encode(other)), "not a classifier file (its format is not 'stylevr-classifiers') (c.npz)");
  npz::Entries flag = entries;
  const std::int32_t two = 2;
  for (auto& [name, array] : flag)
    if (name == "content/root_rates") array = npy::Array::from_int32(&two, {});
  EXPECT_EQ(message_of(npz::encode(flag)), "'content/root_rates' is 2, expected 0 or 1 (c.npz)");
  EXPECT_THROW(classifier_file::decode(bytes.substr(0, bytes.size() / 2), "c.npz"), InputError);
}

}  // namespace
}  // namespace svr
