#pragma once
// ROS 2 bags, read without a ROS installation, behind the io::Bag interface of bag.hpp:
//  - MCAP files (https://mcap.dev/spec): the footer, then the summary section it points at
//    (schemas, channels, statistics, chunk indexes, summary offsets; its CRC-32 checked when the
//    writer gave one), then the message index records after each chunk, so that reading one topic
//    decompresses only the chunks that hold it, each once when the chunks do not overlap in time
//    (one chunk is held at a time: chunks that overlap are decompressed again as the reading
//    goes back and forth between them). Chunks: none, zstd (libzstd) or lz4 (the LZ4 frame
//    format); each chunk's CRC-32 is checked when the writer gave one. A file without a summary,
//    or whose summary does not index every message (no chunk index, a chunk without message
//    indexes, a channel missing, statistics counting more messages than the indexes: messages
//    outside chunks), is scanned once at open, each chunk decompressed to list its messages, and
//    then read as an indexed one. Channel -> topic, schema name -> type (rosTypeName), message
//    encoding "cdr" -> Cdr, "ros1" -> Ros1; a topic of another encoding is listed, and selecting
//    or reading it is a FileError naming the topic and the encoding.
//  - ROS 2 bag folders (rosbag2): metadata.yaml, then its storage files in order (sqlite3 .db3 or
//    .mcap), their messages merged in time order (ties in file order). A .db3 is read through
//    libsqlite3, opened read-only, one row a step.
//
// Every length is checked against the file before it is used. Every problem is a FileError naming
// the file at fault (the .mcap or .db3 for a problem inside a storage file of a folder, the
// folder or its metadata.yaml otherwise) and, where one message is at fault, its topic and rank
// in that file ("topic /velodyne_points message 12: ..."); text from the file is cleaned.
#include <memory>
#include <string>
#include <vector>

#include "terramap/io/bag.hpp"

namespace terramap::io {

/// One .mcap file. summary().format is "MCAP".
class McapBag : public Bag {
 public:
  /// Opens the file and reads its summary and index. FileError naming the file on anything wrong.
  explicit McapBag(const std::string& path);
  ~McapBag();
  McapBag(const McapBag&) = delete;
  McapBag& operator=(const McapBag&) = delete;

  const std::string& path() const override;
  const BagSummary& summary() const override;
  void select(const std::vector<std::string>& topics) override;
  bool next(BagMessage& message) override;
  /// Passes over messages through the index alone (nothing is read or decompressed).
  size_t skip(size_t n) override;
  size_t chunksDecompressed() const override;
  /// Whether the index was built by scanning the data section (no usable summary).
  bool scannedLinearly() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Opens one .mcap file (McapBag).
std::unique_ptr<Bag> openMcap(const std::string& path);

/// Opens a ROS 2 bag: a folder holding metadata.yaml, that metadata.yaml, a .db3 file (its topics
/// from its topics table) or a .mcap file (as openMcap). summary().format is "ROS 2 bag (sqlite3)"
/// or "ROS 2 bag (mcap)" ("MCAP" for a lone .mcap). A folder without metadata.yaml is a FileError
/// naming the folder.
std::unique_ptr<Bag> openRos2Bag(const std::string& path);

/// Whether a file starts with the MCAP magic ("\x89MCAP0\r\n"; false when it cannot be read).
bool isMcap(const std::string& path);
/// Whether `path` is a folder holding a metadata.yaml.
bool isRos2BagFolder(const std::string& path);
/// Whether a file starts as an SQLite 3 database ("SQLite format 3\0"; false when it cannot be read).
bool isSqliteFile(const std::string& path);

}  // namespace terramap::io
