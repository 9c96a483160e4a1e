#include "formats/dataset_file.h"

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "formats/npy.h"
#include "formats/npz.h"

namespace svr::dataset_file {

using nlohmann::json;

namespace {

template <typename Field>
std::vector<std::int32_t> column(const std::vector<DatasetClip>& clips, Field field) {
  std::vector<std::int32_t> values;
  for (const DatasetClip& c : clips) values.push_back(static_cast<std::int32_t>(c.*field));
  return values;
}

npy::Array ints(const std::vector<std::int32_t>& values, std::vector<std::size_t> shape = {}) {
  if (shape.empty()) shape = {values.size()};
  return npy::Array::from_int32(values.data(), shape);
}

npy::Array floats(const Eigen::VectorXd& v) {
  const Eigen::VectorXf f = v.cast<float>();
  return npy::Array::from_float32(f.data(), {static_cast<std::size_t>(f.size())});
}

json options_json(const Dataset& d) {
  const DatasetOptions& o = d.options;
  return {{"dropped_frames", d.dropped_frames}, {"window", o.window}, {"stride", o.stride}, {"min_frames", o.min_frames},
          {"mirror", o.mirror}, {"reverse", o.reverse}, {"test_fraction", o.test_fraction},
          {"seed", o.seed}, {"stitch_contents", o.stitch_contents}, {"stitch_copies", o.stitch_copies},
          {"stitch_blend", o.stitch_blend}};
}

}  // namespace

std::string encode(const Dataset& d) {
  npz::Entries e;
  const std::int32_t version = kVersion;
  e.emplace_back("format", npy::Array::from_string(std::string(kFormatName)));
  e.emplace_back("version", npy::Array::from_int32(&version, {}));
  e.emplace_back("fps", npy::Array::from_float64(&d.fps, {}));
  e.emplace_back("style_names", npy::Array::from_strings(d.style_names));
  e.emplace_back("content_names", npy::Array::from_strings(d.content_names));
  std::vector<std::string> names;
  std::vector<std::uint8_t> test, augmentation;
  for (const DatasetClip& c : d.clips) {
    names.push_back(c.name);
    test.push_back(c.test);
    augmentation.push_back(static_cast<std::uint8_t>(c.augmentation));
  }
  e.emplace_back("clip_names", npy::Array::from_strings(names));
  e.emplace_back("clip_style", ints(column(d.clips, &DatasetClip::style)));
  e.emplace_back("clip_content", ints(column(d.clips, &DatasetClip::content)));
  e.emplace_back("clip_first_frame", ints(column(d.clips, &DatasetClip::first_frame)));
  e.emplace_back("clip_frames", ints(column(d.clips, &DatasetClip::num_frames)));
  e.emplace_back("clip_test", npy::Array::from_uint8(test.data(), {test.size()}));
  e.emplace_back("clip_augmentation", npy::Array::from_uint8(augmentation.data(), {augmentation.size()}));
  const auto frames = static_cast<std::size_t>(d.poses.rows());
  const FrameMatrix poses = d.poses.cast<float>();
  const FrameMatrix displacements = d.displacements.cast<float>();
  e.emplace_back("poses", npy::Array::from_float32(poses.data(), {frames, 21, 3}));
  e.emplace_back("displacements", npy::Array::from_float32(displacements.data(), {frames, 3}));
  e.emplace_back("contacts", npy::Array::from_uint8(d.contacts.data(),
                                                    {frames, static_cast<std::size_t>(d.contacts.cols())}));
  std::vector<std::int32_t> windows;
  for (const DatasetWindow& w : d.windows) windows.insert(windows.end(), {w.clip, w.start, w.length});
  e.emplace_back("windows", ints(windows, {d.windows.size(), 3}));
  e.emplace_back("mean", floats(d.mean));
  e.emplace_back("std", floats(d.std));
  e.emplace_back("constant_channels",
                 ints(std::vector<std::int32_t>(d.constant_channels.begin(), d.constant_channels.end())));
  e.emplace_back("options", npy::Array::from_string(options_json(d).dump()));
  e.emplace_back("dropped_clips", npy::Array::from_strings(d.dropped_clips));
  e.emplace_back("summary", npy::Array::from_string(summarize(d)));
  return npz::encode(e);
}

Dataset decode(std::string_view bytes, const std::string& where) {
  const npz::Entries entries = npz::decode(bytes, where);
  auto get = [&](const std::string& name) -> const npy::Array& {
    const npy::Array* array = npz::find(entries, name);
    if (!array) throw InputError("dataset file has no '" + name + "' array (bvh-import --dataset writes it)", where);
    return *array;
  };
  const std::string at = where + ": ";
  if (get("format").to_strings(at + "format") != std::vector<std::string>{std::string(kFormatName)})
    throw InputError("not a dataset file (format is not '" + std::string(kFormatName) + "')", where);
  const std::vector<std::int32_t> version = get("version").to_int32(at + "version");
  if (version.size() != 1 || version[0] != kVersion)
    throw InputError("dataset file version is not " + std::to_string(kVersion), where);
  Dataset d;
  const std::vector<double> fps = get("fps").to_float64(at + "fps");
  if (fps.size() != 1 || !(fps[0] > 0.0)) throw InputError("fps must be one positive number", at + "fps");
  d.fps = fps[0];
  d.style_names = get("style_names").to_strings(at + "style_names");
  d.content_names = get("content_names").to_strings(at + "content_names");
  const std::vector<std::string> names = get("clip_names").to_strings(at + "clip_names");
  const auto style = get("clip_style").to_int32(at + "clip_style");
  const auto content = get("clip_content").to_int32(at + "clip_content");
  const auto first = get("clip_first_frame").to_int32(at + "clip_first_frame");
  const auto count = get("clip_frames").to_int32(at + "clip_frames");
  const auto test = get("clip_test").to_int32(at + "clip_test");
  const auto augmentation = get("clip_augmentation").to_int32(at + "clip_augmentation");
  for (const auto* v : {&style, &content, &first, &count, &test, &augmentation})
    if (v->size() != names.size()) throw InputError("clip arrays differ in length", where);
  const std::vector<float> poses = get("poses").to_float32(at + "poses");
  const std::vector<float> displacements = get("displacements").to_float32(at + "displacements");
  const npy::Array& contacts = get("contacts");
  const long frames = static_cast<long>(poses.size() / 63);
  if (poses.size() % 63 || static_cast<long>(displacements.size()) != 3 * frames ||
      contacts.shape.size() != 2 || static_cast<long>(contacts.shape[0]) != frames || contacts.shape[1] != 4)
    throw InputError("poses, displacements and contacts disagree on the frame count", where);
  d.poses = Eigen::Map<const FrameMatrix>(poses.data(), frames, 63).cast<double>();
  d.displacements = Eigen::Map<const FrameMatrix>(displacements.data(), frames, 3).cast<double>();
  d.contacts = Eigen::Map<const FrameFlags>(contacts.data.data(), frames, 4);
  for (size_t i = 0; i < names.size(); ++i) {
    if (style[i] < 0 || style[i] >= static_cast<int>(d.style_names.size()) || content[i] < 0 ||
        content[i] >= static_cast<int>(d.content_names.size()) || first[i] < 0 || count[i] < 1 ||
        static_cast<long>(first[i]) + count[i] > frames || augmentation[i] < 0 || augmentation[i] > 7)
      throw InputError("clip " + std::to_string(i) + " ('" + names[i] + "') has labels or frames out of range", where);
    d.clips.push_back({names[i], style[i], content[i], test[i] != 0,
                       static_cast<Augmentation>(augmentation[i]), first[i], count[i]});
  }
  const std::vector<std::int32_t> windows = get("windows").to_int32(at + "windows");
  if (windows.size() % 3) throw InputError("windows must be W x 3", where);
  for (size_t w = 0; w < windows.size(); w += 3) {
    const DatasetWindow window{windows[w], windows[w + 1], windows[w + 2]};
    if (window.clip < 0 || window.clip >= static_cast<int>(d.clips.size()) || window.start < 0 ||
        window.length < 1 || window.start + window.length > d.clips[window.clip].num_frames)
      throw InputError("window " + std::to_string(w / 3) + " lies outside its clip", where);
    d.windows.push_back(window);
  }
  const std::vector<float> mean = get("mean").to_float32(at + "mean");
  const std::vector<float> std = get("std").to_float32(at + "std");
  if (mean.size() != kNumChannels || std.size() != kNumChannels)
    throw InputError("mean and std must have " + std::to_string(kNumChannels) + " channels", where);
  d.mean = Eigen::Map<const Eigen::VectorXf>(mean.data(), kNumChannels).cast<double>();
  d.std = Eigen::Map<const Eigen::VectorXf>(std.data(), kNumChannels).cast<double>();
  const auto constant = get("constant_channels").to_int32(at + "constant_channels");
  d.constant_channels.assign(constant.begin(), constant.end());
  try {
    const json o = json::parse(get("options").to_strings(at + "options").at(0));
    d.options = {o.at("window"), o.at("stride"), o.at("min_frames"), o.at("mirror"), o.at("reverse"),
                 o.at("test_fraction"), o.at("seed"), o.value("stitch_contents", std::vector<std::string>{}),
                 o.value("stitch_copies", 1), o.value("stitch_blend", 3)};
    d.dropped_frames = o.at("dropped_frames");
  } catch (const std::exception&) {
    throw InputError("options is not the JSON of the dataset options", at + "options");
  }
  d.dropped_clips = get("dropped_clips").to_strings(at + "dropped_clips");
  return d;
}

}  // namespace svr::dataset_file
