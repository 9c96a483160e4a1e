#include "formats/classifier_file.h"

#include <algorithm>

#include "core/error.h"
#include "formats/npy.h"
#include "formats/npz.h"

namespace svr::classifier_file {

using Json = nlohmann::ordered_json;

namespace {

npy::Array matrix_array(const ad::Matrix& m) {
  return npy::Array::from_float32(m.data(), {static_cast<std::size_t>(m.rows()), static_cast<std::size_t>(m.cols())});
}

npy::Array row_array(const Eigen::RowVectorXf& v) {
  return npy::Array::from_float32(v.data(), {static_cast<std::size_t>(v.size())});
}

const std::string kFile = "classifier file";

}  // namespace

std::string encode(const std::vector<Classifier>& classifiers) {
  npz::Entries e;
  const std::int32_t version = kVersion;
  e.emplace_back("format", npy::Array::from_string(std::string(kFormatName)));
  e.emplace_back("version", npy::Array::from_int32(&version, {}));
  std::vector<std::string> targets;
  for (const Classifier& c : classifiers) {
    if (std::find(targets.begin(), targets.end(), c.target) != targets.end())
      throw InputError("two classifiers of '" + c.target + "'");
    targets.push_back(c.target);
  }
  e.emplace_back("targets", npy::Array::from_strings(targets));
  for (const Classifier& c : classifiers) {
    const std::string p = c.target + "/";
    const std::int32_t window = c.window, stride = c.stride, root_rates = c.root_rates;
    e.emplace_back(p + "labels", npy::Array::from_strings(c.label_names));
    e.emplace_back(p + "window", npy::Array::from_int32(&window, {}));
    e.emplace_back(p + "stride", npy::Array::from_int32(&stride, {}));
    e.emplace_back(p + "root_rates", npy::Array::from_int32(&root_rates, {}));
    e.emplace_back(p + "feature_mean", row_array(c.feature_mean));
    e.emplace_back(p + "feature_std", row_array(c.feature_std));
    e.emplace_back(p + "hidden_weight", matrix_array(c.hidden_weight));
    e.emplace_back(p + "hidden_bias", matrix_array(c.hidden_bias));
    e.emplace_back(p + "output_weight", matrix_array(c.output_weight));
    e.emplace_back(p + "output_bias", matrix_array(c.output_bias));
    e.emplace_back(p + "training", npy::Array::from_string(c.training.dump()));
  }
  return npz::encode(e);
}

std::vector<Classifier> decode(std::string_view bytes, const std::string& where) {
  const npz::Entries entries = npz::decode(bytes, where);
  if (!npz::find(entries, "format") || npz::one_string(entries, "format", kFile, where) != kFormatName)
    throw InputError("not a classifier file (its format is not '" + std::string(kFormatName) + "')", where);
  const int version = npz::one_int(entries, "version", kFile, where);
  if (version != kVersion)
    throw InputError("classifier file version " + std::to_string(version) + " is not one this toolkit reads (" +
                     std::to_string(kVersion) + ")", where);
  std::vector<Classifier> classifiers;
  for (const std::string& target : npz::need(entries, "targets", kFile, where).to_strings(where + ": targets")) {
    if (find(classifiers, target)) throw InputError("two classifiers of '" + target + "'", where);
    const std::string p = target + "/";
    Classifier c;
    c.target = target;
    c.label_names = npz::need(entries, p + "labels", kFile, where).to_strings(where + ": " + p + "labels");
    c.window = npz::one_int(entries, p + "window", kFile, where);
    c.stride = npz::one_int(entries, p + "stride", kFile, where);
    if (npz::find(entries, p + "root_rates")) {
      const int root_rates = npz::one_int(entries, p + "root_rates", kFile, where);
      if (root_rates != 0 && root_rates != 1)
        throw InputError("'" + p + "root_rates' is " + std::to_string(root_rates) + ", expected 0 or 1", where);
      c.root_rates = root_rates == 1;
    }
    const std::size_t features = kClassifierFeatures, labels = c.label_names.size();
    const npy::Array& hidden_weight = npz::need(entries, p + "hidden_weight", kFile, where);
    if (hidden_weight.shape.size() != 2 || hidden_weight.shape[0] != features || hidden_weight.shape[1] < 1)
      throw InputError("'" + p + "hidden_weight' is " + npy::shape_text(hidden_weight.shape) + ", expected (" +
                       std::to_string(features) + ", H)", where);
    const std::size_t hidden = hidden_weight.shape[1];
    auto matrix = [&](const std::string& name, std::size_t rows, std::size_t cols) {
      const std::vector<float> values = npz::floats(entries, p + name, {rows, cols}, kFile, where);
      return ad::Matrix(Eigen::Map<const ad::Matrix>(values.data(), Eigen::Index(rows), Eigen::Index(cols)));
    };
    auto row = [&](const std::string& name) {
      const std::vector<float> values = npz::floats(entries, p + name, {features}, kFile, where);
      return Eigen::RowVectorXf(Eigen::Map<const Eigen::RowVectorXf>(values.data(), Eigen::Index(features)));
    };
    c.feature_mean = row("feature_mean");
    c.feature_std = row("feature_std");
    c.hidden_weight = matrix("hidden_weight", features, hidden);
    c.hidden_bias = matrix("hidden_bias", 1, hidden);
    c.output_weight = matrix("output_weight", hidden, labels);
    c.output_bias = matrix("output_bias", 1, labels);
    try {
      c.training = Json::parse(npz::one_string(entries, p + "training", kFile, where));
    } catch (const Json::exception&) {
      throw InputError("training record is not JSON", where + ": " + p + "training");
    }
    c.validate(where);
    classifiers.push_back(std::move(c));
  }
  if (classifiers.empty()) throw InputError("classifier file holds no classifier", where);
  return classifiers;
}

const Classifier* find(const std::vector<Classifier>& classifiers, const std::string& target) {
  for (const Classifier& c : classifiers)
    if (c.target == target) return &c;
  return nullptr;
}

}  // namespace svr::classifier_file
