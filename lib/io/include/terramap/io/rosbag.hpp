#pragma once
// ROS 1 bags (format 2.0: http://wiki.ros.org/Bags/Format/2.0), read without a ROS installation:
// the bag header, then the summary at index_pos (every connection record and chunk info), then
// the index data record after each chunk (each message's time and offset in its chunk), so that
// reading one topic decompresses only the chunks that hold it, each once in the usual case
// (chunks in time order). Chunks: none, bz2 (libbz2) or lz4 (the LZ4 frame format roslz4
// writes). Streaming: one decompressed chunk is held at a time, never the whole bag.
//
// Every length is checked against the file and its record before it is used: a truncated bag, a
// chunk whose length or uncompressed size lies, an unknown compression, an index pointing outside
// its chunk and declared sizes beyond the file are FileErrors naming the bag and, where one is
// at fault, the topic and the message's rank ("topic /velodyne_points message 12: ...").
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace terramap::io {

struct BagConnection {
  uint32_t id = 0;
  std::string topic, type, md5sum, message_definition;
  size_t messages = 0;  ///< in the bag (from the chunk infos)
};

struct BagSummary {
  uint64_t start_ns = 0, end_ns = 0;  ///< first and last message time (0 when no message)
  size_t chunks = 0, messages = 0;
  size_t chunks_none = 0, chunks_bz2 = 0, chunks_lz4 = 0;
  std::vector<BagConnection> connections;  ///< in id order; a topic may have several
  double durationS() const { return messages ? double(end_ns - start_ns) * 1e-9 : 0.0; }
};

struct BagMessage {
  std::string topic;
  uint32_t connection = 0;
  uint64_t stamp_ns = 0;  ///< the record's time (when it was recorded)
  size_t index = 0;       ///< rank among the messages of its topic, in time order (0, 1, 2, ...)
  std::vector<uint8_t> data;  ///< the serialized message (ROS 1 serialization)
};

class Ros1Bag {
 public:
  /// Opens a bag and reads its summary and index. FileError naming the bag on anything wrong.
  explicit Ros1Bag(const std::string& path);
  ~Ros1Bag();
  Ros1Bag(const Ros1Bag&) = delete;
  Ros1Bag& operator=(const Ros1Bag&) = delete;

  const std::string& path() const;
  const BagSummary& summary() const;
  /// Messages of one topic in the bag (0 for an absent topic).
  size_t messageCount(const std::string& topic) const;
  /// The type of a topic ("" when absent; the first connection's when several).
  std::string topicType(const std::string& topic) const;

  /// Reads the messages of `topics` (every topic when empty, and without a select()) in time
  /// order (ties in file order), one a call: false after the last. FileError naming the bag, the topic and the rank on a
  /// message the file does not hold as its index says. An absent topic is a FileError here.
  void select(const std::vector<std::string>& topics);
  bool next(BagMessage& message);
  /// Chunks decompressed so far (a measure for the tests: each once when reading in order).
  size_t chunksDecompressed() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Whether a file starts as a ROS 1 bag ("#ROSBAG V2.0\n"; false when it cannot be read).
bool isRos1Bag(const std::string& path);

}  // namespace terramap::io
