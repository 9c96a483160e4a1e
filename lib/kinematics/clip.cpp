#include "kinematics/clip.h"

#include "core/conventions.h"
#include "kinematics/skeleton21.h"

namespace svr {

namespace sk = skeleton21;

Clip make_clip(Poses world, double fps, const ClipOptions& options) {
  Clip clip;
  clip.fps = fps;
  clip.root = root_trajectory(world, fps, options.root);
  clip.local = to_local_poses(world, clip.root);
  clip.displacements = displacements_from_root(clip.root);
  clip.contacts = detect_contacts(world, fps, options.contacts);
  clip.world = std::move(world);
  return clip;
}

Motion to_motion(const Clip& clip) {
  Motion motion;
  motion.fps = clip.fps;
  Skeleton skeleton;
  for (int j = 0; j < sk::kNumJoints; ++j) {
    skeleton.joint_names.emplace_back(sk::kJointNames[j]);
    skeleton.parents.push_back(sk::kParents[j]);
    const Eigen::Vector3d here = clip.world.row(0).segment<3>(3 * j).transpose();
    skeleton.offsets.push_back(
        sk::kParents[j] < 0 ? here
                            : Eigen::Vector3d(here - clip.world.row(0)
                                                         .segment<3>(3 * sk::kParents[j])
                                                         .transpose()));
  }
  motion.skeleton = std::move(skeleton);
  motion.positions = clip.world.cast<float>();
  motion.root = clip.root.cast<float>();
  motion.displacements = clip.displacements.cast<float>();
  const int frames = static_cast<int>(clip.num_frames());
  if (!clip.style.empty()) motion.style = LabelTrack::constant(clip.style, frames);
  if (!clip.content.empty()) motion.content = LabelTrack::constant(clip.content, frames);
  Contacts contacts;
  for (int j : sk::kFootJoints) contacts.joints.emplace_back(sk::kJointNames[j]);
  contacts.flags = clip.contacts;
  motion.contacts = std::move(contacts);
  if (!clip.name.empty()) motion.metadata["source"] = clip.name;
  return motion;
}

}  // namespace svr
