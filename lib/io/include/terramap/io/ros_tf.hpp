#pragma once
// ROS transforms (tf2_msgs/TFMessage, as /tf_static carries a robot's fixed frames) decoded from
// a bag, and the transform between two frames composed along their tree: where a bag records the
// LIDAR-to-camera pose that a camera's CameraInfo lacks. OpenCV-free.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "terramap/geometry/camera.hpp"
#include "terramap/io/bag.hpp"
#include "terramap/io/ros_messages.hpp"

namespace terramap::io {

/// One geometry_msgs/TransformStamped: the pose of `child` in `parent` (p_parent = T p_child).
struct RosTransform {
  std::string parent, child;
  Eigen::Isometry3d T_parent_child = Eigen::Isometry3d::Identity();
  uint64_t stamp_ns = 0;
};

/// A tf2_msgs/TFMessage. Throws Error ("TFMessage: ...") on a message cut short, more transforms
/// than its bytes could hold, a rotation that is not a unit quaternion (|q| off 1 by more than
/// 1e-3), or a non-finite value.
std::vector<RosTransform> decodeTfMessage(const uint8_t* data, size_t size, MessageEncoding encoding = MessageEncoding::Ros1);

/// Every transform of every message of a tf2_msgs/TFMessage topic (FileError naming the bag, the
/// topic and the message on a bad one; requireTopic's checks).
std::vector<RosTransform> readBagTransforms(Bag& bag, const std::string& topic, const std::string& flag);

/// The transform that maps points of frame `from` into frame `to` (p_to = T p_from), composed
/// along the tree the transforms make (each edge usable either way; a frame given twice keeps
/// the last); nullopt when the two frames are not connected.
std::optional<Eigen::Isometry3d> lookupTransform(const std::vector<RosTransform>& tfs, const std::string& to,
                                                 const std::string& from);

/// The LIDAR-to-image calibration from a CameraInfo and the camera-from-LIDAR pose (p_cam =
/// T p_lidar). Without distortion (every D term 0: a rectified image) the projection is the
/// CameraInfo's P R [T] (P the 3x4 projection, R the rectification rotation); with distortion (a
/// raw image, plumb_bob or rational_polynomial's first five terms) K, D and the pose. Throws
/// Error when the result is not valid (CameraModel::validate).
CameraModel cameraFromCameraInfo(const CameraInfoMessage& info, const Eigen::Isometry3d& T_cam_lidar);

}  // namespace terramap::io
