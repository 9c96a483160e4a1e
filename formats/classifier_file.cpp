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

std::string shape_text(const std::vector<std::size_t>& shape) {
  std::string text = "[";
  for (size_t i = 0; i < shape.size(); ++i) text += (i ? "," : "") + std::to_string(shape[i]);
  return text + "]";
}

const npy::Array& need(const npz::Entries& entries, const std::string& name, const std::string& where) {
  const npy::Array* array = npz::find(entries, name);
  if (!array) throw InputError("classifier file has no '" + name + "'", where);
  return *array;
}

std::vector<float> read_floats(const npz::Entries& entries, const std::string& name,
                               const std::vector<std::size_t>& expected, const std::string& where) {
  const npy::Array& array = need(entries, name, where);
  if (array.shape != expected)
    throw InputError("array '" + name + "' is " + shape_text(array.shape) + ", expected " + shape_text(expected), where);
  return array.to_float32(where + ": " + name);
}

int one_int(const npz::Entries& entries, const std::string& name, const std::string& where) {
  const std::vector<std::int32_t> values = need(entries, name, where).to_int32(where + ": " + name);
  if (values.size() != 1) throw InputError("'" + name + "' must be one integer", where);
  return values[0];
}

std::string one_string(const npz::Entries& entries, const std::string& name, const std::string& where) {
  const std::vector<std::string> values = need(entries, name, where).to_strings(where + ": " + name);
  if (values.size() != 1) throw InputError("'" + name + "' must be one string", where);
  return values[0];
}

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
    const std::int32_t window = c.window, stride = c.stride;
    e.emplace_back(p + "labels", npy::Array::from_strings(c.label_names));
    e.emplace_back(p + "window", npy::Array::from_int32(&window, {}));
    e.emplace_back(p + "stride", npy::Array::from_int32(&stride, {}));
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
  if (!npz::find(entries, "format") || one_string(entries, "format", where) != kFormatName)
    throw InputError("not a classifier file (its format is not '" + std::string(kFormatName) + "')", where);
  const int version = one_int(entries, "version", where);
  if (version != kVersion)
    throw InputError("classifier file version " + std::to_string(version) + " is not one this toolkit reads (" +
                     std::to_string(kVersion) + ")", where);
  std::vector<Classifier> classifiers;
  for (const std::string& target : need(entries, "targets", where).to_strings(where + ": targets")) {
    if (find(classifiers, target)) throw InputError("two classifiers of '" + target + "'", where);
    const std::string p = target + "/";
    Classifier c;
    c.target = target;
    c.label_names = need(entries, p + "labels", where).to_strings(where + ": " + p + "labels");
    c.window = one_int(entries, p + "window", where);
    c.stride = one_int(entries, p + "stride", where);
    const std::size_t features = kClassifierFeatures, labels = c.label_names.size();
    const npy::Array& hidden_weight = need(entries, p + "hidden_weight", where);
    if (hidden_weight.shape.size() != 2 || hidden_weight.shape[0] != features || hidden_weight.shape[1] < 1)
      throw InputError("array '" + p + "hidden_weight' is " + shape_text(hidden_weight.shape) + ", expected [" +
                       std::to_string(features) + ",H]", where);
    const std::size_t hidden = hidden_weight.shape[1];
    auto matrix = [&](const std::string& name, std::size_t rows, std::size_t cols) {
      const std::vector<float> values = read_floats(entries, p + name, {rows, cols}, where);
      return ad::Matrix(Eigen::Map<const ad::Matrix>(values.data(), Eigen::Index(rows), Eigen::Index(cols)));
    };
    auto row = [&](const std::string& name) {
      const std::vector<float> values = read_floats(entries, p + name, {features}, where);
      return Eigen::RowVectorXf(Eigen::Map<const Eigen::RowVectorXf>(values.data(), Eigen::Index(features)));
    };
    c.feature_mean = row("feature_mean");
    c.feature_std = row("feature_std");
    c.hidden_weight = matrix("hidden_weight", features, hidden);
    c.hidden_bias = matrix("hidden_bias", 1, hidden);
    c.output_weight = matrix("output_weight", hidden, labels);
    c.output_bias = matrix("output_bias", 1, labels);
    try {
      c.training = Json::parse(one_string(entries, p + "training", where));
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
