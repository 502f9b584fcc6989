#pragma once
// Bags, read without a ROS installation: one interface over ROS 1 bags (io::Ros1Bag, rosbag.hpp)
// and ROS 2 bags (a folder with metadata.yaml over sqlite3 .db3 or .mcap storage, or one .mcap
// file: ros2bag.hpp). Each reader streams: it reads the messages of the selected topics in time
// order, one a call, and holds at most one decompressed chunk, never the whole bag.
//
// Every problem is a FileError naming the bag and, where one is at fault, the topic and the
// message's rank ("topic /velodyne_points message 12: ...").
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace terramap::io {

/// How a bag's messages are serialized: ROS 1 (little-endian, no alignment, strings without a
/// terminator) or ROS 2's CDR (a 4-byte encapsulation header, aligned primitives, strings with one).
enum class MessageEncoding { Ros1, Cdr };

struct BagConnection {
  uint32_t id = 0;
  std::string topic, type;  ///< type as "sensor_msgs/PointCloud2" (a ROS 2 "pkg/msg/Type" is shortened to it)
  std::string md5sum, message_definition;  ///< as the bag gives them ("" when it does not)
  size_t messages = 0;  ///< in the bag
};

struct BagSummary {
  std::string format;  ///< "ROS 1 bag 2.0", "ROS 2 bag (sqlite3)", "ROS 2 bag (mcap)", "MCAP"
  uint64_t start_ns = 0, end_ns = 0;  ///< first and last message time (0 when no message)
  size_t chunks = 0, messages = 0;
  size_t chunks_none = 0, chunks_bz2 = 0, chunks_lz4 = 0, chunks_zstd = 0;
  std::vector<BagConnection> connections;  ///< in id order; a topic may have several
  double durationS() const { return messages ? double(end_ns - start_ns) * 1e-9 : 0.0; }
};

struct BagMessage {
  std::string topic;
  uint32_t connection = 0;
  uint64_t stamp_ns = 0;  ///< the record's time (when it was recorded)
  size_t index = 0;       ///< rank among the messages of its topic, in time order (0, 1, 2, ...)
  MessageEncoding encoding = MessageEncoding::Ros1;
  std::vector<uint8_t> data;  ///< the serialized message
};

class Bag {
 public:
  virtual ~Bag() = default;
  virtual const std::string& path() const = 0;
  virtual const BagSummary& summary() const = 0;
  /// Messages of one topic in the bag (0 for an absent topic).
  size_t messageCount(const std::string& topic) const;
  /// The type of a topic ("" when absent; the first connection's when several).
  std::string topicType(const std::string& topic) const;
  /// Reads the messages of `topics` (every topic when empty, and without a select()) in time
  /// order (ties in file order), one a call: false after the last. An absent topic is a FileError.
  virtual void select(const std::vector<std::string>& topics) = 0;
  virtual bool next(BagMessage& message) = 0;
  /// Passes over the next `n` messages of the selection (without reading them where the format's
  /// index allows: ROS 1); returns how many there were.
  virtual size_t skip(size_t n);
  /// Chunks decompressed so far (a measure for the tests: each once when reading in order).
  virtual size_t chunksDecompressed() const = 0;
};

/// Opens a ROS 1 bag, a ROS 2 bag folder (or its metadata.yaml), a .db3 or a .mcap file.
/// FileError naming the path when it is none of them or is broken.
std::unique_ptr<Bag> openBag(const std::string& path);

/// Whether `path` looks like a bag openBag() reads (by its first bytes, or a folder holding
/// metadata.yaml); false when it cannot be read. Opens nothing beyond a few bytes.
bool isBag(const std::string& path);

/// The type of `topic`, one of `types` ("sensor_msgs/PointCloud2", ...; any when empty), with at least one
/// message. FileError naming the bag otherwise: "no topic '/x' (--scan-topic) in the bag; its
/// topics: /a /b", "topic /imu (--scan-topic) is sensor_msgs/Imu, not sensor_msgs/PointCloud2",
/// "topic /x (--topic) has no message". `flag` names where the topic was given.
std::string requireTopic(const Bag& bag, const std::string& topic, const std::vector<std::string>& types,
                         const std::string& flag);

/// A ROS 2 type name as ROS 1 spells it ("sensor_msgs/msg/Image" -> "sensor_msgs/Image").
std::string rosTypeName(const std::string& type);

}  // namespace terramap::io
