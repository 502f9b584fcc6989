#pragma once
// Bags as frame sources (frame_source.hpp): the images of one topic, each paired with the
// nearest scan (sensor_msgs/PointCloud2) or depth image of another topic within max_dt, each
// partner used once; the intrinsics from a sensor_msgs/CameraInfo topic. Streaming: messages are
// read in time order and only those within the pairing window are held.
#include <cstddef>
#include <memory>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "terramap/geometry/camera.hpp"
#include "terramap/geometry/pinhole.hpp"
#include "terramap/io/bag.hpp"
#include "terramap/io/frame_source.hpp"
#include "terramap/io/image.hpp"
#include "terramap/io/ros_messages.hpp"

namespace terramap::io {

/// A bag's sensor_msgs/Image or CompressedImage (`type` its topic's type) as a colour image,
/// CV_8UC3 BGR: Image rgb8, bgr8, mono8, rgba8, bgra8; CompressedImage jpeg or png. Throws Error
/// naming the encoding it does not read, or a size above options.max_pixels.
cv::Mat colorImageFromMessage(const BagMessage& m, const std::string& type, const ImageReadOptions& options = {});
/// A depth image, CV_32FC1 metres (0: no measurement): Image 16UC1 / mono16 (divided by
/// `depth_scale` units a metre; ROS REP 118: millimetres, 1000) or 32FC1 (metres; NaN and
/// infinities become 0); CompressedImage png (16-bit) or compressedDepth (its 12-byte header, then
/// a 16-bit PNG). Throws Error on anything else.
cv::Mat depthImageFromMessage(const BagMessage& m, const std::string& type, double depth_scale,
                              const ImageReadOptions& options = {});
/// The pinhole intrinsics of a CameraInfo (K's fx, fy, cx, cy; its width and height). Throws
/// Error when they are not valid (PinholeIntrinsics::validate).
PinholeIntrinsics intrinsicsFromCameraInfo(const CameraInfoMessage& info);

/// Pairing of each image with a partner message (a scan or a depth image) by header stamp: the
/// image takes the nearest unused partner within max_dt that no later image is nearer to.
struct BagSyncParams {
  double max_dt = 0.05;  ///< s, (0, 10]
  void validate() const;
};

struct BagSourceOptions {
  std::string image_topic;        ///< required: sensor_msgs/Image or CompressedImage
  std::string scan_topic;         ///< sensor_msgs/PointCloud2, paired ("" none)
  std::string depth_topic;        ///< sensor_msgs/Image or CompressedImage depth, paired ("" none)
  std::string camera_info_topic;  ///< sensor_msgs/CameraInfo: the first message's intrinsics ("" none)
  BagSyncParams sync;
  bool require_partner = false;   ///< skip images without a partner (rgbd: depth needed); counted
  double depth_scale = 1000;      ///< 16UC1 units a metre
  size_t max_frames = 0;          ///< 0: every image
  std::optional<CameraModel> calibration;  ///< the LIDAR-to-image calibration every frame gets
  ImageReadOptions image;
};

/// The frames of a bag: frame i is the i-th image of image_topic in time order (name: its rank in
/// the topic, 6 digits; stamp: its header stamp in s; image_path / scan_path / depth_path: the
/// bag), with its paired scan or depth. Checked before the first frame: every topic present and of
/// a type read here, the first image decoded for its size (imageSize()), the first CameraInfo read
/// (intrinsics(), checked against that size), the calibration against that size. FileError
/// naming the bag, the topic and the message's rank on anything wrong.
class BagFrameSource : public FrameSource {
 public:
  BagFrameSource(const std::string& bag, const BagSourceOptions& options);
  ~BagFrameSource() override;
  bool next(Frame& frame, const FrameParts& parts = {}) override;
  size_t size() const override;  ///< the images (at most max_frames); with require_partner an upper bound
  std::string where() const override;
  std::optional<ImageSize> imageSize() const override;
  std::optional<CameraModel> calibration() const override;
  /// The CameraInfo topic's intrinsics (nullopt without one).
  std::optional<PinholeIntrinsics> intrinsics() const;
  /// Images read so far that had no partner within max_dt (skipped with require_partner).
  size_t unpaired() const;
  /// Partners read so far that no image took.
  size_t unusedPartners() const;
  const BagSummary& summary() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace terramap::io
