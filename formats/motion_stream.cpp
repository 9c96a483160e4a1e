#include "formats/motion_stream.h"

#include <charconv>
#include <set>

#include "core/error.h"
#include "formats/npy.h"
#include "formats/npz.h"

namespace svr::stream {

using Json = nlohmann::ordered_json;

namespace {

// ---- JSON writing: matrices by hand (one frame a line), the rest through nlohmann ----

template <typename Number>
void append_number(std::string& out, Number value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
}

// Writes rows of `m`; group > 0 nests each row as [[..group..], ...].
template <typename Matrix>
void append_frames(std::string& out, const char* key, const Matrix& m, int group) {
  out += ",\n\"";
  out += key;
  out += "\": [";
  for (Eigen::Index t = 0; t < m.rows(); ++t) {
    out += t ? ",\n  [" : "\n  [";
    for (Eigen::Index c = 0; c < m.cols(); ++c) {
      if (group > 0 && c % group == 0) out += c ? ", [" : "[";
      else if (c) out += ", ";
      if constexpr (std::is_same_v<typename Matrix::Scalar, std::uint8_t>) append_number(out, int(m(t, c)));
      else append_number(out, m(t, c));
      if (group > 0 && c % group == group - 1) out += "]";
    }
    out += "]";
  }
  out += m.rows() ? "\n]" : "]";
}

Json labels_json(const LabelTrack& track) {
  return Json{{"names", track.names}, {"index", track.index}};
}

std::string encode_json(const Motion& m) {
  std::string out = "{\"format\": \"" + std::string(kFormatName) + "\", \"version\": " +
                    std::to_string(kVersion);
  if (m.fps > 0.0) {
    out += ",\n\"fps\": ";
    append_number(out, m.fps);
  }
  if (m.skeleton) {
    FrameMatrix offsets(m.skeleton->num_joints(), 3);
    for (int j = 0; j < m.skeleton->num_joints(); ++j)
      offsets.row(j) = m.skeleton->offsets[j].cast<float>().transpose();
    out += ",\n\"skeleton\": {\"joints\": " + Json(m.skeleton->joint_names).dump() +
           ", \"parents\": " + Json(m.skeleton->parents).dump();
    append_frames(out, "offsets", offsets, 0);
    out += "}";
  }
  if (m.positions.rows()) append_frames(out, "positions", m.positions, 3);
  if (m.root.rows()) append_frames(out, "root", m.root, 0);
  if (m.displacements.rows()) append_frames(out, "displacements", m.displacements, 0);
  if (m.style || m.content) {
    Json labels = Json::object();
    if (m.style) labels["style"] = labels_json(*m.style);
    if (m.content) labels["content"] = labels_json(*m.content);
    out += ",\n\"labels\": " + labels.dump();
  }
  if (m.contacts) {
    out += ",\n\"contacts\": {\"joints\": " + Json(m.contacts->joints).dump();
    append_frames(out, "flags", m.contacts->flags, 0);
    out += "}";
  }
  if (m.rotations.rows()) append_frames(out, "rotations", m.rotations, 4);
  if (m.root_translation.rows()) append_frames(out, "root_translation", m.root_translation, 0);
  out += ",\n\"metadata\": " + m.metadata.dump() + "}\n";
  return out;
}

// ---- JSON reading ----

[[noreturn]] void bad(const std::string& what, const std::string& field, const std::string& where) {
  throw InputError(what, where + ": " + field);
}

// A per-frame array of `width` numbers, nested in groups of `group` when group > 0.
// width < 0: taken from the first frame.
FrameMatrix read_frames(const Json& value, const std::string& field, long width, int group,
                        const std::string& where) {
  if (!value.is_array()) bad("must be an array of frames", field, where);
  const long frames = static_cast<long>(value.size());
  if (width < 0) {
    if (frames == 0) return FrameMatrix(0, 0);
    const Json& first = value[0];
    width = first.is_array() ? static_cast<long>(first.size()) * (group > 0 ? group : 1) : 0;
  }
  const std::string form = group > 0 ? "[[" + std::to_string(group) + " numbers] x " +
                                           std::to_string(width / group) + "]"
                                     : "[" + std::to_string(width) + " numbers]";
  FrameMatrix m(frames, width);
  for (long t = 0; t < frames; ++t) {
    const Json& frame = value[t];
    const std::string at = field + "[" + std::to_string(t) + "]";
    const long items = group > 0 ? width / group : width;
    if (!frame.is_array() || static_cast<long>(frame.size()) != items)
      bad("frame " + std::to_string(t) + " is " + frame.dump().substr(0, 60) + ", expected " + form,
          at, where);
    for (long i = 0; i < items; ++i) {
      if (group > 0) {
        const Json& triple = frame[i];
        if (!triple.is_array() || static_cast<long>(triple.size()) != group)
          bad("expected " + std::to_string(group) + " numbers, got " + triple.dump().substr(0, 60),
              at + "[" + std::to_string(i) + "]", where);
        for (int k = 0; k < group; ++k) {
          if (!triple[k].is_number())
            bad("not a number: " + triple[k].dump(), at + "[" + std::to_string(i) + "]", where);
          m(t, i * group + k) = triple[k].get<float>();
        }
      } else {
        if (!frame[i].is_number()) bad("not a number: " + frame[i].dump(), at, where);
        m(t, i) = frame[i].get<float>();
      }
    }
  }
  return m;
}

std::vector<std::string> read_names(const Json& value, const std::string& field,
                                    const std::string& where) {
  if (!value.is_array()) bad("must be an array of names", field, where);
  std::vector<std::string> names;
  for (const Json& name : value) {
    if (!name.is_string()) bad("not a name: " + name.dump(), field, where);
    names.push_back(name.get<std::string>());
  }
  return names;
}

std::vector<int> read_ints(const Json& value, const std::string& field, const std::string& where) {
  if (!value.is_array()) bad("must be an array of integers", field, where);
  std::vector<int> ints;
  for (const Json& v : value) {
    if (!v.is_number_integer()) bad("not an integer: " + v.dump(), field, where);
    ints.push_back(v.get<int>());
  }
  return ints;
}

LabelTrack read_labels(const Json& value, const std::string& field, const std::string& where) {
  if (!value.is_object() || !value.contains("names") || !value.contains("index"))
    bad("must be {\"names\": [...], \"index\": [...]}", field, where);
  return {read_names(value["names"], field + ".names", where),
          read_ints(value["index"], field + ".index", where)};
}

void check_version(long version, const std::string& where) {
  if (version < 1 || version > kVersion)
    throw InputError("stream version " + std::to_string(version) + " is not one this tool reads "
                     "(1 to " + std::to_string(kVersion) + "); a newer toolkit wrote it", where);
}

Motion decode_json(std::string_view bytes, const std::string& where) {
  Json doc;
  try {
    doc = Json::parse(bytes);
  } catch (const Json::exception& e) {  // parse errors, and numbers out of range
    std::string what = e.what();
    if (const size_t at = what.find("] "); at != std::string::npos) what = what.substr(at + 2);
    throw InputError("malformed JSON: " + what, where);
  }
  if (!doc.is_object()) throw InputError("a motion stream must be a JSON object", where);
  static const std::set<std::string> known = {
      "format", "version", "fps", "skeleton", "positions", "root", "displacements", "labels",
      "contacts", "rotations", "root_translation", "metadata"};
  for (const auto& [key, value] : doc.items())
    if (!known.count(key)) bad("unknown field (see stylevr-motion(5))", key, where);
  if (doc.contains("format") && doc["format"] != kFormatName)
    bad("is " + doc["format"].dump() + ", expected \"" + std::string(kFormatName) + "\"", "format", where);
  if (!doc.contains("version") || !doc["version"].is_number_integer())
    bad("missing or not an integer: every stream states its version", "version", where);
  check_version(doc["version"].get<long>(), where);
  Motion m;
  if (doc.contains("fps")) {
    if (!doc["fps"].is_number() || !(doc["fps"].get<double>() > 0.0))
      bad("must be a positive number, not " + doc["fps"].dump(), "fps", where);
    m.fps = doc["fps"].get<double>();
  }
  if (doc.contains("skeleton")) {
    const Json& s = doc["skeleton"];
    if (!s.is_object() || !s.contains("joints") || !s.contains("parents") || !s.contains("offsets"))
      bad("must have joints, parents and offsets", "skeleton", where);
    Skeleton skeleton;
    skeleton.joint_names = read_names(s["joints"], "skeleton.joints", where);
    skeleton.parents = read_ints(s["parents"], "skeleton.parents", where);
    const FrameMatrix offsets = read_frames(s["offsets"], "skeleton.offsets", 3, 0, where);
    for (Eigen::Index j = 0; j < offsets.rows(); ++j)
      skeleton.offsets.push_back(offsets.row(j).transpose().cast<double>());
    m.skeleton = std::move(skeleton);
  }
  const long joints = m.skeleton ? m.skeleton->num_joints() : -1;
  if (doc.contains("positions"))
    m.positions = read_frames(doc["positions"], "positions", joints < 0 ? -1 : 3 * joints, 3, where);
  if (doc.contains("root")) m.root = read_frames(doc["root"], "root", 3, 0, where);
  if (doc.contains("displacements"))
    m.displacements = read_frames(doc["displacements"], "displacements", 3, 0, where);
  if (doc.contains("labels")) {
    const Json& labels = doc["labels"];
    if (!labels.is_object()) bad("must be an object", "labels", where);
    for (const auto& [key, value] : labels.items()) {
      if (key == "style") m.style = read_labels(value, "labels.style", where);
      else if (key == "content") m.content = read_labels(value, "labels.content", where);
      else bad("unknown label kind (style or content)", "labels." + key, where);
    }
  }
  if (doc.contains("contacts")) {
    const Json& c = doc["contacts"];
    if (!c.is_object() || !c.contains("joints") || !c.contains("flags"))
      bad("must be {\"joints\": [...], \"flags\": [...]}", "contacts", where);
    Contacts contacts;
    contacts.joints = read_names(c["joints"], "contacts.joints", where);
    const FrameMatrix flags = read_frames(c["flags"], "contacts.flags",
                                          static_cast<long>(contacts.joints.size()), 0, where);
    if (((flags.array() != 0.0f) && (flags.array() != 1.0f)).any())
      bad("flags must be 0 or 1", "contacts.flags", where);
    contacts.flags = flags.cast<std::uint8_t>();
    m.contacts = std::move(contacts);
  }
  if (doc.contains("rotations"))
    m.rotations = read_frames(doc["rotations"], "rotations", joints < 0 ? -1 : 4 * joints, 4, where);
  if (doc.contains("root_translation"))
    m.root_translation = read_frames(doc["root_translation"], "root_translation", 3, 0, where);
  if (doc.contains("metadata")) {
    if (!doc["metadata"].is_object()) bad("must be an object", "metadata", where);
    m.metadata = doc["metadata"];
  }
  return m;
}

// ---- NPZ ----

npy::Array frames_array(const FrameMatrix& m, std::vector<std::size_t> inner) {
  std::vector<std::size_t> shape = {static_cast<std::size_t>(m.rows())};
  shape.insert(shape.end(), inner.begin(), inner.end());
  return npy::Array::from_float32(m.data(), shape);
}

std::string encode_npz(const Motion& m) {
  npz::Entries e;
  const std::int32_t version = kVersion;
  e.emplace_back("format", npy::Array::from_string(std::string(kFormatName)));
  e.emplace_back("version", npy::Array::from_int32(&version, {}));
  if (m.fps > 0.0) e.emplace_back("fps", npy::Array::from_float64(&m.fps, {}));
  const auto joints = static_cast<std::size_t>(m.num_joints());
  if (m.skeleton) {
    const Skeleton& s = *m.skeleton;
    e.emplace_back("skeleton_joints", npy::Array::from_strings(s.joint_names));
    e.emplace_back("skeleton_parents", npy::Array::from_int32(s.parents.data(), {s.parents.size()}));
    FrameMatrix offsets(s.num_joints(), 3);
    for (int j = 0; j < s.num_joints(); ++j) offsets.row(j) = s.offsets[j].cast<float>().transpose();
    e.emplace_back("skeleton_offsets", frames_array(offsets, {3}));
  }
  if (m.positions.rows()) e.emplace_back("positions", frames_array(m.positions, {joints, 3}));
  if (m.root.rows()) e.emplace_back("root", frames_array(m.root, {3}));
  if (m.displacements.rows()) e.emplace_back("displacements", frames_array(m.displacements, {3}));
  for (const auto& [name, track] : {std::pair{"style", &m.style}, std::pair{"content", &m.content}}) {
    if (!*track) continue;
    e.emplace_back(std::string(name) + "_names", npy::Array::from_strings((*track)->names));
    e.emplace_back(name, npy::Array::from_int32((*track)->index.data(), {(*track)->index.size()}));
  }
  if (m.contacts) {
    e.emplace_back("contact_joints", npy::Array::from_strings(m.contacts->joints));
    e.emplace_back("contacts", npy::Array::from_uint8(m.contacts->flags.data(),
                                                      {static_cast<std::size_t>(m.contacts->flags.rows()),
                                                       static_cast<std::size_t>(m.contacts->flags.cols())}));
  }
  if (m.rotations.rows()) e.emplace_back("rotations", frames_array(m.rotations, {joints, 4}));
  if (m.root_translation.rows()) e.emplace_back("root_translation", frames_array(m.root_translation, {3}));
  e.emplace_back("metadata", npy::Array::from_string(m.metadata.dump()));
  return npz::encode(e);
}

FrameMatrix matrix_from(const npy::Array& a, const std::string& field, std::size_t rank,
                        std::size_t last, const std::string& where) {
  if (a.shape.size() != rank || (last && a.shape.back() != last))
    bad("has shape of rank " + std::to_string(a.shape.size()) + ", expected " +
            std::to_string(rank) + (last ? " with last dimension " + std::to_string(last) : ""),
        field, where);
  const std::vector<float> values = a.to_float32(where + ": " + field);
  const Eigen::Index rows = static_cast<Eigen::Index>(a.shape[0]);
  const Eigen::Index cols = rows ? static_cast<Eigen::Index>(values.size()) / rows : 0;
  return Eigen::Map<const FrameMatrix>(values.data(), rows, cols);
}

Motion decode_npz(std::string_view bytes, const std::string& where) {
  const npz::Entries entries = npz::decode(bytes, where);
  auto get = [&](const std::string& name) { return npz::find(entries, name); };
  if (const npy::Array* format = get("format")) {
    const std::vector<std::string> name = format->to_strings(where + ": format");
    if (name.size() != 1 || name[0] != kFormatName)
      throw InputError("not a motion stream: format is '" + (name.empty() ? "" : name[0]) + "', expected '" +
                       std::string(kFormatName) + "'", where);
  }
  const npy::Array* version = get("version");
  if (!version) bad("missing: every stream states its version", "version", where);
  const std::vector<std::int32_t> v = version->to_int32(where + ": version");
  if (v.size() != 1) bad("must be one integer", "version", where);
  check_version(v[0], where);
  Motion m;
  if (const npy::Array* fps = get("fps")) {
    const std::vector<double> f = fps->to_float64(where + ": fps");
    if (f.size() != 1 || !(f[0] > 0.0)) bad("must be one positive number", "fps", where);
    m.fps = f[0];
  }
  if (const npy::Array* names = get("skeleton_joints")) {
    Skeleton s;
    s.joint_names = names->to_strings(where + ": skeleton_joints");
    const npy::Array* parents = get("skeleton_parents");
    const npy::Array* offsets = get("skeleton_offsets");
    if (!parents || !offsets) bad("needs skeleton_parents and skeleton_offsets", "skeleton_joints", where);
    const std::vector<std::int32_t> p = parents->to_int32(where + ": skeleton_parents");
    s.parents.assign(p.begin(), p.end());
    const FrameMatrix o = matrix_from(*offsets, "skeleton_offsets", 2, 3, where);
    for (Eigen::Index j = 0; j < o.rows(); ++j) s.offsets.push_back(o.row(j).transpose().cast<double>());
    m.skeleton = std::move(s);
  }
  if (const npy::Array* a = get("positions")) m.positions = matrix_from(*a, "positions", 3, 3, where);
  if (const npy::Array* a = get("root")) m.root = matrix_from(*a, "root", 2, 3, where);
  if (const npy::Array* a = get("displacements")) m.displacements = matrix_from(*a, "displacements", 2, 3, where);
  if (const npy::Array* a = get("rotations")) m.rotations = matrix_from(*a, "rotations", 3, 4, where);
  if (const npy::Array* a = get("root_translation"))
    m.root_translation = matrix_from(*a, "root_translation", 2, 3, where);
  for (const auto& [name, track] : {std::pair{"style", &m.style}, std::pair{"content", &m.content}}) {
    const npy::Array* index = get(name);
    const npy::Array* names = get(std::string(name) + "_names");
    if (!index && !names) continue;
    if (!index || !names) bad("needs both " + std::string(name) + " and " + name + "_names", name, where);
    const std::vector<std::int32_t> i = index->to_int32(where + ": " + name);
    *track = LabelTrack{names->to_strings(where + ": " + name + "_names"), {i.begin(), i.end()}};
  }
  if (const npy::Array* flags = get("contacts")) {
    const npy::Array* joints = get("contact_joints");
    if (!joints) bad("needs contact_joints", "contacts", where);
    Contacts c;
    c.joints = joints->to_strings(where + ": contact_joints");
    const FrameMatrix f = matrix_from(*flags, "contacts", 2, 0, where);
    if (((f.array() != 0.0f) && (f.array() != 1.0f)).any()) bad("flags must be 0 or 1", "contacts", where);
    c.flags = f.cast<std::uint8_t>();
    m.contacts = std::move(c);
  }
  if (const npy::Array* meta = get("metadata")) {
    const std::vector<std::string> text = meta->to_strings(where + ": metadata");
    try {
      m.metadata = Json::parse(text.empty() ? "{}" : text[0]);
    } catch (const Json::parse_error&) {
      bad("is not a JSON object", "metadata", where);
    }
    if (!m.metadata.is_object()) bad("is not a JSON object", "metadata", where);
  }
  return m;
}

}  // namespace

Encoding encoding_for(const std::string& format, const std::string& path) {
  const std::string name = !format.empty()          ? format
                           : path.ends_with(".npz") ? "npz"
                           : path.ends_with(".npy") ? "npy"
                                                    : "json";
  return name == "npz" ? Encoding::npz : name == "npy" ? Encoding::npy : Encoding::json;
}

Encoding detect(std::string_view bytes, const std::string& where) {
  if (bytes.substr(0, 6) == "\x93NUMPY") return Encoding::npy;
  if (bytes.substr(0, 4) == std::string_view("PK\x03\x04", 4)) return Encoding::npz;
  const size_t first = bytes.find_first_not_of(" \t\r\n");
  if (first != std::string_view::npos && bytes[first] == '{') return Encoding::json;
  if (first == std::string_view::npos) throw InputError("input is empty: expected a motion stream", where);
  throw InputError("input is not a motion stream (JSON object, NPZ or NPY); it starts with '" +
                       std::string(bytes.substr(first, 16)) + "'", where);
}

Motion decode(std::string_view bytes, const std::string& where) {
  Motion m;
  switch (detect(bytes, where)) {
    case Encoding::json: m = decode_json(bytes, where); break;
    case Encoding::npz: m = decode_npz(bytes, where); break;
    case Encoding::npy: {
      const npy::Array a = npy::decode(bytes, where);
      m.positions = matrix_from(a, "positions (NPY)", 3, 3, where);
      break;
    }
  }
  try {
    m.validate();
  } catch (const InputError& e) {
    throw e.located(where);
  }
  return m;
}

std::string encode_line(const Motion& motion) {
  std::string out = encode_json(motion);
  std::erase(out, '\n');  // the encoder's newlines are layout only (strings escape theirs)
  return out + "\n";
}

std::string encode(const Motion& motion, Encoding encoding) {
  switch (encoding) {
    case Encoding::json: return encode_json(motion);
    case Encoding::npz: return encode_npz(motion);
    case Encoding::npy:
      if (!motion.positions.rows()) throw InputError("NPY output needs positions; the motion has none");
      return npy::encode(frames_array(motion.positions, {static_cast<std::size_t>(motion.num_joints()), 3}));
  }
  return {};
}

void require(const Motion& motion, std::initializer_list<Field> fields, const std::string& where) {
  for (Field f : fields) {
    const char* name = nullptr;
    const char* producer = nullptr;
    switch (f) {
      case Field::fps: if (motion.fps <= 0) name = "fps", producer = "bvh-import or velocity-design (a bare NPY has none)"; break;
      case Field::skeleton: if (!motion.skeleton) name = "skeleton", producer = "bvh-import or flow-sample"; break;
      case Field::positions: if (!motion.positions.rows()) name = "positions", producer = "bvh-import, flow-sample or flow-transfer"; break;
      case Field::root: if (!motion.root.rows()) name = "root", producer = "bvh-import, traj-draw-import or velocity-design"; break;
      case Field::displacements: if (!motion.displacements.rows()) name = "displacements", producer = "bvh-import or velocity-design"; break;
      case Field::style: if (!motion.style) name = "labels.style", producer = "bvh-import or velocity-design"; break;
      case Field::content: if (!motion.content) name = "labels.content", producer = "bvh-import or velocity-design"; break;
      case Field::contacts: if (!motion.contacts) name = "contacts", producer = "bvh-import or footfix"; break;
      case Field::rotations: if (!motion.rotations.rows()) name = "rotations", producer = "retarget"; break;
    }
    if (name) throw InputError(std::string("input has no ") + name + " (" + producer + " writes them)", where);
  }
}

}  // namespace svr::stream
