#pragma once
// What the bag readers (rosbag.cpp, mcap.cpp, ros2bag.cpp) share: a file read only at positions
// checked against its size, the LZ4 frame decompression of ROS 1 and MCAP chunks, and the message
// encodings terramap decodes. Internal to terramap_io.
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "terramap/io/bag.hpp"

namespace terramap::io::detail {

/// A bag file opened for reading at checked positions: a read past its end is a FileError
/// ("WHAT runs past the end of the file (truncated?)"), never a short read.
class BagFile {
 public:
  /// FileError naming `path` when it is not a regular file or cannot be opened.
  explicit BagFile(const std::string& path);
  [[noreturn]] void fail(const std::string& what) const;
  std::vector<uint8_t> readAt(uint64_t pos, uint64_t n, const char* what);
  uint64_t size() const { return size_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ifstream in_;
  uint64_t size_ = 0;
};

/// Decompresses one LZ4 frame (roslz4's and MCAP's chunks) into exactly out_size bytes; false
/// when the frame is damaged, ends early or holds another size.
bool lz4FrameDecompress(const uint8_t* in, size_t in_size, uint8_t* out, size_t out_size);

/// "cdr" -> Cdr, "ros1" -> Ros1; false for an encoding terramap does not decode.
bool readableEncoding(const std::string& encoding, MessageEncoding& out);

}  // namespace terramap::io::detail
