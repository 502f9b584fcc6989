#pragma once
// ROS messages decoded from their serialized bytes (a bag's message data, io::Bag), in either
// encoding (MessageEncoding): ROS 1's (little-endian, no alignment, a header with a seq, strings as
// a uint32 count then their bytes) or ROS 2's CDR (a 4-byte encapsulation header naming the byte
// order, each primitive aligned to its size from the end of that header, strings with their
// terminating NUL counted). sensor_msgs/PointCloud2 as a Scan; Image, CompressedImage and
// CameraInfo as plain structs (the pixels are decoded by terramap_image: bag_frames.hpp), so
// that this stays OpenCV-free. Every read is checked against the message's end: a message cut
// short or lying about a size is a terramap::Error ("Image: ...").
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "terramap/core/types.hpp"
#include "terramap/io/bag.hpp"

namespace terramap::io {

/// One sensor_msgs/PointField.
struct PointCloud2Field {
  std::string name;
  uint32_t offset = 0;
  uint8_t datatype = 0;  ///< 1 int8, 2 uint8, 3 int16, 4 uint16, 5 int32, 6 uint32, 7 float32, 8 float64
  uint32_t count = 0;
};

struct PointCloud2Info {
  uint64_t stamp_ns = 0;       ///< header.stamp
  std::string frame_id;
  uint32_t width = 0, height = 0, point_step = 0, row_step = 0;
  bool big_endian = false, dense = false;
  std::string intensity_field;  ///< the field read as intensity ("" when none: intensity, i, reflectivity)
  std::vector<PointCloud2Field> fields;  ///< as the message declares them
};

/// A sensor_msgs/PointCloud2 as a Scan: x, y, z as float32 or float64 (either endianness),
/// intensity from a field named intensity, i or reflectivity (any numeric type) when there is one;
/// an organised cloud keeps its rows (Scan::rows = height); a point whose x, y or z is not finite
/// (is_dense false) stays as an invalid point, as the file readers keep them. float64 coordinates
/// are shifted as readScan() shifts a file's (scanFromDoubles). Throws terramap::Error ("PointCloud2:
/// ...") on a message cut short, point_step x width x height or row_step x height not matching its
/// data, a field outside point_step, or no x, y, z of a float type.
Scan decodePointCloud2(const uint8_t* data, size_t size, PointCloud2Info* info = nullptr,
                       MessageEncoding encoding = MessageEncoding::Ros1, std::vector<uint8_t>* point_data = nullptr);

/// Writes a decoded PointCloud2 with every field of the message kept, plus a uint32 label a point
/// (named "label", or "ground_label" when the message has a "label"), format by extension: .pcd
/// (binary; WIDTH x HEIGHT as the message's, so an organised cloud stays organised) or .ply
/// (binary little endian; a field of count k becomes k properties NAME_0 .. NAME_k-1). Values are
/// written as the message holds them, in little-endian order (float64 coordinates unshifted);
/// padding between fields is dropped; names are kept to [A-Za-z0-9_] (others become '_', a name
/// given twice gets a suffix). `point_data` is decodePointCloud2's; labels one a point. Atomic.
/// FileError naming the path on another extension or a label count that is not the points'.
void writeLabeledPointCloud2(const std::string& path, const PointCloud2Info& info, const std::vector<uint8_t>& point_data,
                             const std::vector<uint32_t>& labels);

/// sensor_msgs/Image: its pixels as the message holds them (decodeImageMessage in bag_frames.hpp
/// turns them into a cv::Mat).
struct ImageMessage {
  uint64_t stamp_ns = 0;
  std::string frame_id, encoding;  ///< e.g. rgb8, bgr8, mono8, 16UC1, 32FC1
  uint32_t width = 0, height = 0, step = 0;
  bool big_endian = false;
  std::vector<uint8_t> data;  ///< step x height bytes (checked)
};
/// Throws Error ("Image: ...") when cut short or when step x height is not its data's size, or
/// step is less than width x the encoding's pixel size (an unknown encoding is kept: the caller
/// names it).
ImageMessage decodeImageMessage(const uint8_t* data, size_t size, MessageEncoding encoding = MessageEncoding::Ros1);
/// Bytes a pixel of `encoding` takes (0 for an encoding terramap does not read).
size_t imageEncodingPixelBytes(const std::string& encoding);

/// sensor_msgs/CompressedImage: the compressed bytes and their format ("jpeg", "png", "rgb8; jpeg
/// compressed bgr8", ...).
struct CompressedImageMessage {
  uint64_t stamp_ns = 0;
  std::string frame_id, format;
  std::vector<uint8_t> data;
};
CompressedImageMessage decodeCompressedImage(const uint8_t* data, size_t size,
                                             MessageEncoding encoding = MessageEncoding::Ros1);

/// sensor_msgs/CameraInfo.
struct CameraInfoMessage {
  uint64_t stamp_ns = 0;
  std::string frame_id, distortion_model;
  uint32_t width = 0, height = 0;
  std::vector<double> D;
  std::array<double, 9> K{}, R{};
  std::array<double, 12> P{};
};
/// Throws Error ("CameraInfo: ...") when cut short or holding more than 64 distortion terms.
CameraInfoMessage decodeCameraInfo(const uint8_t* data, size_t size, MessageEncoding encoding = MessageEncoding::Ros1);

/// header.stamp of any message that starts with a std_msgs/Header (every sensor_msgs type
/// here), in ns. Throws Error when the message is shorter than a header.
uint64_t headerStampNs(const uint8_t* data, size_t size, MessageEncoding encoding = MessageEncoding::Ros1);

/// writeLas of the decoded scan (x y z, intensity, classification from the labels) with every other
/// field of the message kept as LAS extra bytes (a count-k field as k fields NAME_0 ..), each in
/// its own type. FileError as writeLasWithExtraBytes.
void writeLasPointCloud2(const std::string& path, const Scan& scan, const PointCloud2Info& info,
                         const std::vector<uint8_t>& point_data, const std::vector<uint32_t>& labels);

/// Message `rank` (0, 1, ...) of a PointCloud2 topic as a Scan (requireTopic's checks; the
/// messages before it passed over by the index). FileError naming the bag, the topic and the rank
/// ("topic /velodyne_points message 3: PointCloud2: ...", "... has 9 messages, no message 12").
Scan readBagScan(Bag& bag, const std::string& topic, size_t rank, PointCloud2Info* info = nullptr,
                 const std::string& flag = "--topic", std::vector<uint8_t>* point_data = nullptr);

/// The header stamps (ns) of the messages of `topic`, in their order (every message is read once).
std::vector<uint64_t> topicHeaderStamps(Bag& bag, const std::string& topic);

}  // namespace terramap::io
