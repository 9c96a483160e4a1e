#include "formats/model_file.h"

#include "core/error.h"
#include "formats/npy.h"
#include "formats/npz.h"

namespace svr::model_file {

using Json = nlohmann::ordered_json;

namespace {

npy::Array matrix_array(const ad::Matrix& m) {
  return npy::Array::from_float32(m.data(), {static_cast<std::size_t>(m.rows()), static_cast<std::size_t>(m.cols())});
}

npy::Array vector_array(const Eigen::VectorXf& v) {
  return npy::Array::from_float32(v.data(), {static_cast<std::size_t>(v.size())});
}

const std::string kFile = "model file";

ad::Matrix read_matrix(const npz::Entries& entries, const std::string& name, Eigen::Index rows, Eigen::Index cols,
                       const std::string& where) {
  const std::vector<float> values =
      npz::floats(entries, name, {static_cast<std::size_t>(rows), static_cast<std::size_t>(cols)}, kFile, where);
  return Eigen::Map<const ad::Matrix>(values.data(), rows, cols);
}

}  // namespace

Json config_to_json(const FlowConfig& c) {
  return {{"pose_size", c.pose_size},
          {"displacement_size", c.displacement_size},
          {"gait_clock", c.gait_clock},
          {"num_styles", c.num_styles},
          {"num_contents", c.num_contents},
          {"context_frames", c.context_frames},
          {"num_steps", c.num_steps},
          {"context_width", c.context_width},
          {"model_width", c.model_width},
          {"num_heads", c.num_heads},
          {"num_layers", c.num_layers},
          {"feedforward_width", c.feedforward_width},
          {"scale_bound", c.scale_bound},
          {"latent", latent_name(c.latent)},
          {"degrees_of_freedom", c.degrees_of_freedom},
          {"multi_actnorm", c.multi_actnorm},
          {"content_actnorm", c.content_actnorm},
          {"local_attention", c.local_attention},
          {"linear_step", c.linear_step},
          {"seed", c.seed}};
}

FlowConfig config_from_json(const Json& j, const std::string& where) {
  FlowConfig c;
  try {
    c.pose_size = j.at("pose_size");
    c.displacement_size = j.at("displacement_size");
    c.gait_clock = j.value("gait_clock", false);  // files before the clock have none
    c.num_styles = j.at("num_styles");
    c.num_contents = j.at("num_contents");
    c.context_frames = j.at("context_frames");
    c.num_steps = j.at("num_steps");
    c.context_width = j.at("context_width");
    c.model_width = j.at("model_width");
    c.num_heads = j.at("num_heads");
    c.num_layers = j.at("num_layers");
    c.feedforward_width = j.at("feedforward_width");
    c.scale_bound = j.at("scale_bound");
    c.latent = latent_from_name(j.at("latent").get<std::string>());
    c.degrees_of_freedom = j.at("degrees_of_freedom");
    c.multi_actnorm = j.at("multi_actnorm");
    c.content_actnorm = j.value("content_actnorm", false);  // files before it have none
    c.local_attention = j.at("local_attention");
    c.linear_step = j.at("linear_step");
    c.seed = j.at("seed");
  } catch (const Json::exception& e) {
    throw InputError(std::string("model configuration is incomplete or malformed: ") + e.what(), where + ": config");
  } catch (const UsageError& e) {
    throw InputError(e.what(), where + ": config");
  }
  try {
    c.validate();
  } catch (const UsageError& e) {
    throw InputError(e.what(), where + ": config");
  }
  return c;
}

std::string encode(const ModelInfo& info, const Flow& flow, const TrainerState* state) {
  npz::Entries e;
  const std::int32_t version = kVersion;
  e.emplace_back("format", npy::Array::from_string(std::string(kFormatName)));
  e.emplace_back("version", npy::Array::from_int32(&version, {}));
  Json config = config_to_json(flow.config());
  config["preset"] = info.preset;
  e.emplace_back("config", npy::Array::from_string(config.dump()));
  e.emplace_back("style_names", npy::Array::from_strings(info.style_names));
  e.emplace_back("content_names", npy::Array::from_strings(info.content_names));
  e.emplace_back("normalisation_mean", vector_array(info.normalisation.mean));
  e.emplace_back("normalisation_std", vector_array(info.normalisation.std));
  e.emplace_back("latent_means", matrix_array(flow.latent().means()));
  e.emplace_back("training", npy::Array::from_string(info.training.dump()));
  if (!info.starts.empty()) {
    const int tau = flow.config().context_frames, pose = flow.config().pose_size, disp = flow.config().displacement_size;
    const Eigen::Index n = static_cast<Eigen::Index>(info.starts.size());
    Eigen::Matrix<std::int32_t, Eigen::Dynamic, 2, Eigen::RowMajor> labels(n, 2);
    ad::Matrix poses(n, tau * pose), displacements(n, tau * disp);
    for (Eigen::Index i = 0; i < n; ++i) {
      const StartContext& s = info.starts[size_t(i)];
      labels.row(i) << s.style, s.content;
      poses.row(i) = Eigen::Map<const ad::Matrix>(ad::Matrix(s.poses.cast<float>()).data(), 1, tau * pose);
      displacements.row(i) = Eigen::Map<const ad::Matrix>(ad::Matrix(s.displacements.cast<float>()).data(), 1, tau * disp);
    }
    e.emplace_back("start_labels", npy::Array::from_int32(labels.data(), {size_t(n), 2}));
    e.emplace_back("start_poses", matrix_array(poses));
    e.emplace_back("start_displacements", matrix_array(displacements));
  }
  if (flow.config().gait_clock) {
    e.emplace_back("gait_rate", matrix_array(info.cadence.rate.cast<float>()));
    e.emplace_back("gait_speed", matrix_array(info.cadence.speed.cast<float>()));
  }
  if (!info.latent_process.independent())
    e.emplace_back("latent_process", npy::Array::from_float64(info.latent_process.coefficients.data(),
                                                              {info.latent_process.coefficients.size()}));
  for (const auto& [name, var] : flow.parameters().all()) e.emplace_back("param/" + name, matrix_array(var.value()));
  if (state) {
    const std::int32_t step = state->adam_step;
    e.emplace_back("adam/step", npy::Array::from_int32(&step, {}));
    const auto& all = flow.parameters().all();
    for (size_t i = 0; i < all.size(); ++i) {
      e.emplace_back("adam/first/" + all[i].first, matrix_array(state->adam_first.at(i)));
      e.emplace_back("adam/second/" + all[i].first, matrix_array(state->adam_second.at(i)));
    }
    e.emplace_back("sampler", npy::Array::from_string(state->sampler));
    if (std::isfinite(state->guard_best))
      e.emplace_back("guard/best", npy::Array::from_float64(&state->guard_best, {}));
  }
  return npz::encode(e);
}

LoadedModel decode(std::string_view bytes, const std::string& where) {
  const npz::Entries entries = npz::decode(bytes, where);
  if (!npz::find(entries, "format") || npz::one_string(entries, "format", kFile, where) != kFormatName)
    throw InputError("not a model file (its format is not '" + std::string(kFormatName) + "')", where);
  const std::vector<std::int32_t> version = npz::need(entries, "version", kFile, where).to_int32(where + ": version");
  if (version.size() != 1 || version[0] != kVersion)
    throw InputError("model file version " + (version.empty() ? std::string("?") : std::to_string(version[0])) +
                     " is not one this toolkit reads (" + std::to_string(kVersion) + ")", where);
  Json config;
  try {
    config = Json::parse(npz::one_string(entries, "config", kFile, where));
  } catch (const Json::exception&) {
    throw InputError("model configuration is not JSON", where + ": config");
  }
  LoadedModel model;
  ModelInfo& info = model.info;
  info.preset = config.value("preset", "");
  const FlowConfig flow_config = config_from_json(config, where);
  info.style_names = npz::need(entries, "style_names", kFile, where).to_strings(where + ": style_names");
  info.content_names = npz::need(entries, "content_names", kFile, where).to_strings(where + ": content_names");
  if (static_cast<int>(info.style_names.size()) != flow_config.num_styles ||
      static_cast<int>(info.content_names.size()) != flow_config.num_contents)
    throw InputError("the model has " + std::to_string(flow_config.num_styles) + " styles and " +
                     std::to_string(flow_config.num_contents) + " contents but names " +
                     std::to_string(info.style_names.size()) + " and " + std::to_string(info.content_names.size()), where);
  for (auto [name, target] : {std::pair{"normalisation_mean", &info.normalisation.mean},
                               std::pair{"normalisation_std", &info.normalisation.std}}) {
    const int channels = flow_config.pose_size + flow_config.displacement_size;
    const std::vector<float> values = npz::floats(entries, name, {size_t(channels)}, kFile, where);
    *target = Eigen::Map<const Eigen::VectorXf>(values.data(), channels);
  }
  if (!(info.normalisation.std.array() > 0).all())
    throw InputError("normalisation_std holds a value that is not positive", where);
  model.flow = std::make_unique<Flow>(flow_config);
  model.flow->set_latent_means(read_matrix(entries, "latent_means", flow_config.num_styles, flow_config.pose_size, where));
  for (const auto& [name, var] : model.flow->parameters().all())
    var.mutable_value() = read_matrix(entries, "param/" + name, var.rows(), var.cols(), where);
  if (flow_config.gait_clock) {
    info.cadence.rate = read_matrix(entries, "gait_rate", flow_config.num_styles, flow_config.num_contents, where).cast<double>();
    info.cadence.speed = read_matrix(entries, "gait_speed", flow_config.num_styles, flow_config.num_contents, where).cast<double>();
    if (!info.cadence.rate.allFinite() || !info.cadence.speed.allFinite() || (info.cadence.rate.array() < 0).any() ||
        (info.cadence.speed.array() < 0).any())
      throw InputError("gait_rate and gait_speed must hold finite values, none negative", where);
  }
  if (const npy::Array* array = npz::find(entries, "latent_process")) {
    if (array->shape.size() != 1 || array->shape[0] < 1 || array->shape[0] > 2)
      throw InputError("'latent_process' is " + npy::shape_text(array->shape) + ", expected (1,) or (2,)", where);
    info.latent_process.coefficients = array->to_float64(where + ": latent_process");
    check_latent_process(info.latent_process, where + ": latent_process");
  }
  if (npz::find(entries, "start_labels")) {
    const npy::Array& array = npz::need(entries, "start_labels", kFile, where);
    if (array.shape.size() != 2 || array.shape[1] != 2)
      throw InputError("'start_labels' is " + npy::shape_text(array.shape) + ", expected (N, 2)", where);
    const std::vector<std::int32_t> labels = array.to_int32(where + ": start_labels");
    const Eigen::Index n = static_cast<Eigen::Index>(array.shape[0]);
    const int tau = flow_config.context_frames, pose = flow_config.pose_size, disp = flow_config.displacement_size;
    const ad::Matrix poses = read_matrix(entries, "start_poses", n, tau * pose, where);
    const ad::Matrix displacements = read_matrix(entries, "start_displacements", n, tau * disp, where);
    for (Eigen::Index i = 0; i < n; ++i) {
      StartContext s;
      s.style = labels[size_t(2 * i)];
      s.content = labels[size_t(2 * i + 1)];
      if (s.style < 0 || s.style >= flow_config.num_styles || s.content < 0 || s.content >= flow_config.num_contents)
        throw InputError("start_labels holds a label index out of range", where);
      s.poses = Eigen::Map<const ad::Matrix>(poses.row(i).data(), tau, pose).cast<double>();
      s.displacements = Eigen::Map<const ad::Matrix>(displacements.row(i).data(), tau, disp).cast<double>();
      info.starts.push_back(std::move(s));
    }
  }
  size_t params = 0;
  for (const auto& [name, array] : entries)
    if (name.rfind("param/", 0) == 0) ++params;
  if (params != model.flow->parameters().all().size())
    throw InputError("model file has " + std::to_string(params) + " tensors, the architecture " +
                     std::to_string(model.flow->parameters().all().size()), where);
  try {
    info.training = Json::parse(npz::one_string(entries, "training", kFile, where));
  } catch (const Json::exception&) {
    throw InputError("training record is not JSON", where + ": training");
  }
  if (const npy::Array* step = npz::find(entries, "adam/step")) {
    TrainerState state;
    state.adam_step = step->to_int32(where + ": adam/step").at(0);
    for (const auto& [name, var] : model.flow->parameters().all()) {
      state.adam_first.push_back(read_matrix(entries, "adam/first/" + name, var.rows(), var.cols(), where));
      state.adam_second.push_back(read_matrix(entries, "adam/second/" + name, var.rows(), var.cols(), where));
    }
    state.sampler = npz::one_string(entries, "sampler", kFile, where);
    if (const npy::Array* best = npz::find(entries, "guard/best")) {
      const std::vector<double> value = best->to_float64(where + ": guard/best");
      if (value.size() != 1 || !std::isfinite(value[0]))
        throw InputError("is not one finite number", where + ": guard/best");
      state.guard_best = value[0];
    }
    model.trainer_state = std::move(state);
  }
  return model;
}

}  // namespace svr::model_file
