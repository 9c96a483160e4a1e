#include "core/motion.h"

#include <cmath>
#include <set>

#include "core/error.h"

namespace svr {

int Skeleton::find(const std::string& name) const {
  for (int j = 0; j < num_joints(); ++j)
    if (joint_names[j] == name) return j;
  return -1;
}

void Skeleton::validate() const {
  if (joint_names.empty()) throw InputError("skeleton has no joints", "skeleton");
  if (parents.size() != joint_names.size() || offsets.size() != joint_names.size())
    throw InputError("skeleton has " + std::to_string(joint_names.size()) + " joint names, " +
                         std::to_string(parents.size()) + " parents and " +
                         std::to_string(offsets.size()) + " offsets; they must match",
                     "skeleton");
  std::set<std::string> seen;
  for (int j = 0; j < num_joints(); ++j) {
    if (!seen.insert(joint_names[j]).second)
      throw InputError("joint name '" + joint_names[j] + "' repeats", "skeleton.joints");
    const int parent = parents[j];
    if ((j == 0) != (parent == -1) || parent >= j || parent < -1)
      throw InputError("joint '" + joint_names[j] + "' has parent " + std::to_string(parent) +
                           "; expected -1 for the first joint and an earlier joint otherwise",
                       "skeleton.parents[" + std::to_string(j) + "]");
    if (!offsets[j].allFinite())
      throw InputError("offset of joint '" + joint_names[j] + "' is not finite",
                       "skeleton.offsets[" + std::to_string(j) + "]");
  }
}

LabelTrack LabelTrack::constant(const std::string& name, int num_frames) {
  return LabelTrack{{name}, std::vector<int>(static_cast<size_t>(num_frames), 0)};
}

namespace {

struct FieldRows {
  const char* name;
  long rows;
};

void check_finite(const FrameMatrix& m, const char* field) {
  if (m.allFinite()) return;
  for (Eigen::Index t = 0; t < m.rows(); ++t)
    for (Eigen::Index c = 0; c < m.cols(); ++c)
      if (!std::isfinite(m(t, c)))
        throw InputError(std::string(field) + " holds a non-finite value (" +
                             std::to_string(m(t, c)) + ")",
                         "frame " + std::to_string(t) + ", " + field);
}

void check_width(const FrameMatrix& m, long width, const char* field, const char* form) {
  if (m.rows() > 0 && m.cols() != width)
    throw InputError(std::string(field) + " has " + std::to_string(m.cols()) +
                         " values per frame, expected " + form, field);
}

void check_labels(const LabelTrack& track, const char* field) {
  if (track.names.empty()) throw InputError("label track has no names", field);
  for (size_t t = 0; t < track.index.size(); ++t)
    if (track.index[t] < 0 || track.index[t] >= static_cast<int>(track.names.size()))
      throw InputError("label index " + std::to_string(track.index[t]) + " is outside the " +
                           std::to_string(track.names.size()) + " label names",
                       std::string(field) + ", frame " + std::to_string(t));
}

}  // namespace

int Motion::num_frames() const {
  const long counts[] = {positions.rows(), root.rows(), displacements.rows(), rotations.rows(),
                         root_translation.rows(),
                         style ? static_cast<long>(style->index.size()) : 0,
                         content ? static_cast<long>(content->index.size()) : 0,
                         contacts ? contacts->flags.rows() : 0};
  long most = 0;
  for (long c : counts) most = std::max(most, c);
  return static_cast<int>(most);
}

int Motion::num_joints() const {
  if (skeleton) return skeleton->num_joints();
  return static_cast<int>(positions.cols() / 3);
}

void Motion::validate() const {
  if (fps < 0.0 || !std::isfinite(fps))  // 0: not known (a bare NPY)
    throw InputError("frame rate " + std::to_string(fps) + " is not a positive number", "fps");
  if (skeleton) skeleton->validate();
  const int frames = num_frames();
  const FieldRows fields[] = {
      {"positions", positions.rows()},
      {"root", root.rows()},
      {"displacements", displacements.rows()},
      {"rotations", rotations.rows()},
      {"root_translation", root_translation.rows()},
      {"labels.style", style ? static_cast<long>(style->index.size()) : 0},
      {"labels.content", content ? static_cast<long>(content->index.size()) : 0},
      {"contacts", contacts ? contacts->flags.rows() : 0}};
  for (const FieldRows& f : fields)
    if (f.rows != 0 && f.rows != frames)
      throw InputError(std::string(f.name) + " has " + std::to_string(f.rows) +
                           " frames but the motion has " + std::to_string(frames),
                       f.name);
  const int joints = num_joints();
  if (positions.rows() > 0 && positions.cols() % 3 != 0)
    throw InputError("positions have " + std::to_string(positions.cols()) +
                         " values per frame, not a multiple of 3", "positions");
  if (skeleton) {
    const std::string form = std::to_string(joints) + " joints x 3";
    check_width(positions, joints * 3L, "positions", form.c_str());
    const std::string qform = std::to_string(joints) + " joints x 4";
    check_width(rotations, joints * 4L, "rotations", qform.c_str());
  } else if (rotations.rows() > 0) {
    throw InputError("rotations need a skeleton", "rotations");
  }
  check_width(root, 3, "root", "3 (x, z, yaw)");
  check_width(displacements, 3, "displacements", "3 (dx, dz, dyaw)");
  check_width(root_translation, 3, "root_translation", "3 (x, y, z)");
  check_finite(positions, "positions");
  check_finite(root, "root");
  check_finite(displacements, "displacements");
  check_finite(rotations, "rotations");
  check_finite(root_translation, "root_translation");
  if (style) check_labels(*style, "labels.style");
  if (content) check_labels(*content, "labels.content");
  if (contacts) {
    if (contacts->flags.rows() > 0 &&
        contacts->flags.cols() != static_cast<long>(contacts->joints.size()))
      throw InputError("contacts have " + std::to_string(contacts->flags.cols()) +
                           " flags per frame for " + std::to_string(contacts->joints.size()) +
                           " joints", "contacts");
    if (skeleton)
      for (const std::string& name : contacts->joints)
        if (skeleton->find(name) < 0)
          throw InputError("contact joint '" + name + "' is not in the skeleton",
                           "contacts.joints");
  }
}

}  // namespace svr
