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
#include <memory>
#include <string>
#include <vector>

#include "terramap/io/bag.hpp"

namespace terramap::io {

class Ros1Bag : public Bag {
 public:
  /// Opens a bag and reads its summary and index. FileError naming the bag on anything wrong.
  explicit Ros1Bag(const std::string& path);
  ~Ros1Bag();
  Ros1Bag(const Ros1Bag&) = delete;
  Ros1Bag& operator=(const Ros1Bag&) = delete;

  const std::string& path() const override;
  const BagSummary& summary() const override;
  void select(const std::vector<std::string>& topics) override;
  bool next(BagMessage& message) override;
  size_t skip(size_t n) override;  ///< by the index: no chunk is read
  size_t chunksDecompressed() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Whether a file starts as a ROS 1 bag ("#ROSBAG V2.0\n"; false when it cannot be read).
bool isRos1Bag(const std::string& path);

}  // namespace terramap::io
