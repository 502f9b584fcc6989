// ROS 2 bags as an io::Bag (ros2bag.hpp): sqlite3 .db3 storage files, and rosbag2 folders
// (metadata.yaml over .db3 or .mcap storage files, merged in time order). MCAP files: mcap.cpp.
#include <sqlite3.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include "terramap/core/clean_text.hpp"
#include "terramap/core/error.hpp"
#include "bag_file.hpp"
#include "terramap/core/parse.hpp"
#include "terramap/io/ros2bag.hpp"
#include "terramap/io/yaml.hpp"

namespace terramap::io {

namespace {

namespace fs = std::filesystem;

constexpr char kSqliteMagic[16] = {'S', 'Q', 'L', 'i', 't', 'e', ' ', 'f', 'o', 'r', 'm', 'a', 't', ' ', '3', '\0'};
/// metadata.yaml larger than this is refused (real ones are a few KB).
constexpr uint64_t kMaxMetadata = 64ull << 20;


std::string encodingProblem(const std::string& encoding) {
  return "serialization format '" + cleanText(encoding) + "' (terramap reads cdr and ros1)";
}

/// A path as an SQLite URI ("file:" + the path, '%', '?' and '#' escaped).
std::string sqliteUri(const std::string& path, const char* query) {
  std::string u = "file:";
  for (const char ch : path) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c == '%' || c == '?' || c == '#' || c < 0x20 || c >= 0x7f) {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", c);
      u += buf;
    } else {
      u += ch;
    }
  }
  return u + "?" + query;
}

/// One sqlite3 storage file of rosbag2: tables topics(id, name, type, serialization_format, ...)
/// and messages(id, topic_id, timestamp, data). Opened read-only; the messages of the selected
/// topics are read in time order (ties in id order), one row a step: the ordering query returns
/// each row's topic, time and rowid only (without an index on timestamp SQLite sorts what the
/// query returns, so the blobs stay out of that sort), and each message's data is then read by
/// its rowid.
class Db3Bag : public Bag {
 public:
  explicit Db3Bag(const std::string& path) : path_(path) {
    try {
      open();
    } catch (...) {
      close();  // the destructor does not run when the constructor throws (fuzz finding: a leak)
      throw;
    }
  }
  ~Db3Bag() override { close(); }
  Db3Bag(const Db3Bag&) = delete;
  Db3Bag& operator=(const Db3Bag&) = delete;

  const std::string& path() const override { return path_; }
  const BagSummary& summary() const override { return summary_; }
  size_t chunksDecompressed() const override { return 0; }

  void select(const std::vector<std::string>& topics) override {
    for (const std::string& t : topics) {
      const auto it = std::find_if(topics_.begin(), topics_.end(), [&](const Topic& x) { return x.name == t; });
      if (it == topics_.end()) fail("no topic '" + cleanText(t) + "' in the bag");
      MessageEncoding e;
      if (!detail::readableEncoding(it->format, e)) fail("topic " + cleanText(t) + ": " + encodingProblem(it->format));
    }
    finalize(order_);
    std::string sql = "SELECT topic_id, timestamp, rowid FROM messages";
    std::vector<int64_t> ids;
    if (!topics.empty()) {
      for (const Topic& x : topics_)
        if (std::find(topics.begin(), topics.end(), x.name) != topics.end()) ids.push_back(x.id);
      sql += " WHERE topic_id IN (";
      for (size_t i = 0; i < ids.size(); ++i) sql += i ? ",?" : "?";
      sql += ")";
    }
    sql += " ORDER BY timestamp, id";
    order_ = prepare(sql.c_str(), "the messages table");
    for (size_t i = 0; i < ids.size(); ++i) sqlite3_bind_int64(order_, int(i) + 1, ids[i]);
    ranks_.clear();
    selected_ = topics;
    last_stamp_ = 0;
    have_selection_ = true;
  }

  /// Passes over messages by the ordering query alone (their data is not read).
  size_t skip(size_t n) override {
    if (!have_selection_) select({});
    size_t k = 0;
    for (; k < n && step(); ++k) {
      const auto slot = slot_.find(sqlite3_column_int64(order_, 0));
      if (slot == slot_.end()) fail("a message of undeclared topic id " + std::to_string(sqlite3_column_int64(order_, 0)));
      ++ranks_[topics_[slot->second].name];
    }
    return k;
  }

  bool next(BagMessage& msg) override {
    if (!have_selection_) select({});
    if (!step()) return false;
    const int64_t topic_id = sqlite3_column_int64(order_, 0);
    const sqlite3_int64 stamp = sqlite3_column_int64(order_, 1);
    const sqlite3_int64 rowid = sqlite3_column_int64(order_, 2);
    const auto slot = slot_.find(topic_id);
    if (slot == slot_.end()) fail("a message of undeclared topic id " + std::to_string(topic_id));
    const Topic& t = topics_[slot->second];
    const size_t rank = ranks_[t.name]++;
    const std::string where = "topic " + cleanText(t.name) + " message " + std::to_string(rank) + ": ";
    MessageEncoding enc;
    if (!detail::readableEncoding(t.format, enc)) fail(where + encodingProblem(t.format));
    if (stamp < 0) fail(where + "a negative timestamp");
    // ORDER BY timestamp through a damaged index can return rows out of order (fuzz finding).
    if (stamp < last_stamp_) fail(where + "the messages table returns it out of time order (a damaged timestamp index?)");
    last_stamp_ = stamp;
    if (!data_) data_ = prepare("SELECT data FROM messages WHERE rowid = ?", "the messages table");
    sqlite3_reset(data_);
    sqlite3_bind_int64(data_, 1, rowid);
    const int drc = sqlite3_step(data_);
    if (drc != SQLITE_ROW) fail(where + "reading its data: " + sqliteError());
    const uint8_t* d = static_cast<const uint8_t*>(sqlite3_column_blob(data_, 0));
    const int n = sqlite3_column_bytes(data_, 0);
    msg.topic = t.name;
    msg.connection = uint32_t(slot->second + 1);
    msg.stamp_ns = uint64_t(stamp);
    msg.index = rank;
    msg.encoding = enc;
    if (d && n > 0) msg.data.assign(d, d + n);
    else msg.data.clear();
    sqlite3_reset(data_);
    return true;
  }

 private:
  struct Topic {
    int64_t id = 0;
    std::string name, type, format;
  };

  [[noreturn]] void fail(const std::string& what) const { throw FileError(path_, what); }

  /// The ordering query's next row; false after the last.
  bool step() {
    if (!order_) return false;
    const int rc = sqlite3_step(order_);
    if (rc == SQLITE_DONE) {
      finalize(order_);
      // A damaged database can return other rows in time order than its counts hold (fuzz finding).
      for (size_t i = 0; i < topics_.size(); ++i) {
        const std::string& t = topics_[i].name;
        if (!selected_.empty() && std::find(selected_.begin(), selected_.end(), t) == selected_.end()) continue;
        const size_t want = summary_.connections[i].messages, got = ranks_.count(t) ? ranks_.at(t) : 0;
        if (got != want)
          fail("topic " + cleanText(t) + ": the messages table holds " + std::to_string(want) + " messages by its count, " +
               std::to_string(got) + " in time order (a damaged database?)");
      }
      return false;
    }
    if (rc != SQLITE_ROW) fail("reading the messages table: " + sqliteError());
    return true;
  }

  std::string sqliteError() const { return cleanText(db_ ? sqlite3_errmsg(db_) : "out of memory"); }

  void finalize(sqlite3_stmt*& s) {
    if (s) sqlite3_finalize(s);
    s = nullptr;
  }
  void close() {
    finalize(order_);
    finalize(data_);
    if (db_) sqlite3_close(db_);
    db_ = nullptr;
  }

  sqlite3_stmt* prepare(const char* sql, const char* what) {
    sqlite3_stmt* s = nullptr;
    if (sqlite3_prepare_v2(db_, sql, -1, &s, nullptr) != SQLITE_OK) {
      const std::string e = sqliteError();
      if (s) sqlite3_finalize(s);
      fail(std::string("cannot read ") + what + ": " + e);
    }
    return s;
  }

  /// Opens the database read-only; `immutable` as a URI that tells SQLite nothing changes it (a
  /// bag in WAL mode in a folder this process cannot write, where the plain open fails).
  bool tryOpen(bool immutable) {
    close();
    const int flags = SQLITE_OPEN_READONLY | (immutable ? SQLITE_OPEN_URI : 0);
    const std::string name = immutable ? sqliteUri(path_, "immutable=1") : path_;
    if (sqlite3_open_v2(name.c_str(), &db_, flags, nullptr) != SQLITE_OK) return false;
    sqlite3_stmt* s = nullptr;
    const bool ok = sqlite3_prepare_v2(db_, "SELECT count(*) FROM sqlite_master", -1, &s, nullptr) == SQLITE_OK &&
                    sqlite3_step(s) == SQLITE_ROW;
    if (s) sqlite3_finalize(s);
    return ok;
  }

  void open() {
    std::error_code ec;
    if (!fs::is_regular_file(path_, ec)) fail("not a readable file");
    if (!isSqliteFile(path_)) fail("not an SQLite database (no 'SQLite format 3' header)");
    if (!tryOpen(false) && !tryOpen(true)) fail("cannot open the SQLite database: " + sqliteError());
    sqlite3_stmt* s = prepare("SELECT id, name, type, serialization_format FROM topics ORDER BY id", "the topics table");
    int rc;
    while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
      Topic t;
      t.id = sqlite3_column_int64(s, 0);
      for (int c = 1; c <= 3; ++c) {
        const unsigned char* v = sqlite3_column_text(s, c);
        std::string& out = c == 1 ? t.name : c == 2 ? t.type : t.format;
        if (v) out = reinterpret_cast<const char*>(v);
      }
      if (slot_.count(t.id)) {
        sqlite3_finalize(s);
        fail("topic id " + std::to_string(t.id) + " is declared twice in the topics table");
      }
      slot_[t.id] = topics_.size();
      topics_.push_back(std::move(t));
    }
    sqlite3_finalize(s);
    if (rc != SQLITE_DONE) fail("reading the topics table: " + sqliteError());
    for (size_t i = 0; i < topics_.size(); ++i) {
      BagConnection c;
      c.id = uint32_t(i + 1);
      c.topic = topics_[i].name;
      c.type = rosTypeName(topics_[i].type);
      summary_.connections.push_back(std::move(c));
    }
    s = prepare("SELECT topic_id, count(*), min(timestamp), max(timestamp) FROM messages GROUP BY topic_id",
                "the messages table");
    bool first = true;
    while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
      const int64_t id = sqlite3_column_int64(s, 0);
      const auto it = slot_.find(id);
      const sqlite3_int64 n = sqlite3_column_int64(s, 1), lo = sqlite3_column_int64(s, 2),
                          hi = sqlite3_column_int64(s, 3);
      if (it == slot_.end() || lo < 0) {
        sqlite3_finalize(s);
        if (lo < 0) fail("messages of topic id " + std::to_string(id) + " have a negative timestamp");
        fail("messages of undeclared topic id " + std::to_string(id));
      }
      summary_.connections[it->second].messages = size_t(n);
      summary_.messages += size_t(n);
      summary_.start_ns = first ? uint64_t(lo) : std::min(summary_.start_ns, uint64_t(lo));
      summary_.end_ns = first ? uint64_t(hi) : std::max(summary_.end_ns, uint64_t(hi));
      first = false;
    }
    sqlite3_finalize(s);
    if (rc != SQLITE_DONE) fail("reading the messages table: " + sqliteError());
    summary_.format = "ROS 2 bag (sqlite3)";
  }

  std::string path_;
  sqlite3* db_ = nullptr;
  sqlite3_stmt* order_ = nullptr;
  sqlite3_stmt* data_ = nullptr;
  sqlite3_int64 last_stamp_ = 0;  ///< of the last message read (next() checks the order)
  std::vector<std::string> selected_;  ///< the selected topics (empty: all)
  BagSummary summary_;
  std::vector<Topic> topics_;
  std::map<int64_t, size_t> slot_;  ///< topic id -> topics_ index
  std::map<std::string, size_t> ranks_;
  bool have_selection_ = false;
};

std::string readMetadata(const std::string& path) {
  std::error_code ec;
  const uint64_t size = fs::file_size(path, ec);
  if (ec) throw FileError(path, "cannot read its size");
  if (size > kMaxMetadata) throw FileError(path, "a metadata.yaml of " + std::to_string(size) + " bytes (over 64 MiB)");
  std::ifstream f(path, std::ios::binary);
  std::string text(size_t(size), '\0');
  if (!f || (size && !f.read(text.data(), std::streamsize(size)))) throw FileError(path, "cannot read");
  return text;
}

/// A rosbag2 folder: metadata.yaml and its storage files, merged in time order (ties in the
/// order metadata.yaml lists the files). A storage file is started when the merge reaches its
/// first message's time, so that files one after the other hold one chunk at a time.
class FolderBag : public Bag {
 public:
  explicit FolderBag(const std::string& metadata) : metadata_(metadata) { open(); }

  const std::string& path() const override { return folder_; }
  const BagSummary& summary() const override { return summary_; }
  size_t chunksDecompressed() const override {
    size_t n = 0;
    for (const Part& p : parts_) n += p.bag->chunksDecompressed();
    return n;
  }

  void select(const std::vector<std::string>& topics) override {
    for (const std::string& t : topics)
      if (!conn_of_.count(t)) throw FileError(folder_, "no topic '" + cleanText(t) + "' in the bag");
    for (Part& p : parts_) {
      std::vector<std::string> mine;
      for (const std::string& t : topics)
        if (std::any_of(p.bag->summary().connections.begin(), p.bag->summary().connections.end(),
                        [&](const BagConnection& c) { return c.topic == t; }))
          mine.push_back(t);
      p.started = p.has = false;
      p.done = p.bag->summary().messages == 0 || (!topics.empty() && mine.empty());
      if (!p.done) p.bag->select(mine);
    }
    ranks_.clear();
    have_selection_ = true;
  }

  bool next(BagMessage& msg) override {
    if (!have_selection_) select({});
    for (;;) {
      long best = -1;
      uint64_t best_t = 0;
      for (size_t i = 0; i < parts_.size(); ++i) {
        Part& p = parts_[i];
        if (p.started && !p.has && !p.done) {
          p.has = p.bag->next(p.msg);
          p.done = !p.has;
        }
        if (p.done) continue;
        const uint64_t t = p.started ? p.msg.stamp_ns : p.bag->summary().start_ns;
        if (best < 0 || t < best_t) {
          best = long(i);
          best_t = t;
        }
      }
      if (best < 0) return false;
      Part& p = parts_[size_t(best)];
      if (!p.started) {
        p.started = true;
        continue;
      }
      std::swap(msg, p.msg);
      p.has = false;
      msg.connection = conn_of_.at(msg.topic);
      msg.index = ranks_[msg.topic]++;
      return true;
    }
  }

 private:
  struct Part {
    std::unique_ptr<Bag> bag;
    bool started = false, has = false, done = false;
    BagMessage msg;
  };

  [[noreturn]] void fail(const std::string& what) const { throw FileError(metadata_, what); }

  static std::string scalar(const YAML::Node& n) { return n.IsScalar() ? n.Scalar() : std::string(); }
  /// n[key], or a null node when n is no map or lacks the key (yaml-cpp's n[key] is then an
  /// invalid node that throws its own exception at the next question).
  static YAML::Node child(const YAML::Node& n, const char* key) {
    if (n.IsMap())
      for (const auto& kv : n)
        if (kv.first.IsScalar() && kv.first.Scalar() == key) return kv.second;
    return YAML::Node();
  }

  void open() {
    folder_ = fs::path(metadata_).parent_path().string();
    if (folder_.empty()) folder_ = ".";
    const YAML::Node root = loadYaml(readMetadata(metadata_), metadata_);
    const YAML::Node info = child(root, "rosbag2_bagfile_information");
    if (!info.IsMap()) fail("no rosbag2_bagfile_information map (not a rosbag2 metadata.yaml)");
    uint64_t version = 0;
    if (!child(info, "version").IsNull() && !parseUint64(scalar(child(info, "version")), version, 1000))
      fail("version is not a number");
    const std::string storage = scalar(child(info, "storage_identifier"));
    if (storage != "sqlite3" && storage != "mcap")
      fail("storage_identifier '" + cleanText(storage) + "' (terramap reads sqlite3 and mcap)");
    const std::string compression = scalar(child(info, "compression_format"));
    if (!compression.empty())
      fail("a bag compressed with " + cleanText(compression) + " (compression_mode " +
           cleanText(scalar(child(info, "compression_mode"))) +
           "): terramap reads uncompressed bags ('ros2 bag convert' writes one)");
    const YAML::Node files = child(info, "relative_file_paths");
    if (!files.IsSequence() || files.size() == 0) fail("relative_file_paths lists no storage file");
    for (const YAML::Node& f : files) {
      const std::string rel = scalar(f);
      if (rel.empty()) fail("relative_file_paths holds an entry that is not a file name");
      const fs::path r(rel);
      if (r.is_absolute() || std::any_of(r.begin(), r.end(), [](const fs::path& c) { return c == ".."; }))
        fail("relative_file_paths entry '" + cleanText(rel) + "' leaves the bag folder");
      fs::path p = fs::path(folder_) / r;
      std::error_code ec;
      // Before version 4, rosbag2 wrote the paths relative to the folder's parent.
      if (!fs::exists(p, ec) && version < 4 && fs::exists(fs::path(folder_).parent_path() / r, ec))
        p = fs::path(folder_).parent_path() / r;
      if (!fs::is_regular_file(p, ec)) fail("storage file '" + cleanText(rel) + "' is absent");
      Part part;
      if (storage == "mcap") part.bag = std::make_unique<McapBag>(p.string());
      else part.bag = std::make_unique<Db3Bag>(p.string());
      parts_.push_back(std::move(part));
    }
    // Connections: one a topic, those metadata.yaml lists first (in its order), then any other
    // a storage file holds; counts and times from the storage files.
    const auto addTopic = [&](const std::string& name, const std::string& type) {
      if (conn_of_.count(name)) return;
      BagConnection c;
      c.id = uint32_t(summary_.connections.size() + 1);
      c.topic = name;
      c.type = type;
      conn_of_[name] = c.id;
      summary_.connections.push_back(std::move(c));
    };
    const YAML::Node topics = child(info, "topics_with_message_count");
    if (!topics.IsNull() && !topics.IsSequence()) fail("topics_with_message_count is not a list");
    if (topics.IsSequence())
      for (const YAML::Node& t : topics) {
        const YAML::Node meta = child(t, "topic_metadata");
        if (scalar(child(meta, "name")).empty())
          fail("topics_with_message_count holds an entry without topic_metadata.name");
        addTopic(scalar(child(meta, "name")), rosTypeName(scalar(child(meta, "type"))));
      }
    bool first = true;
    for (const Part& p : parts_) {
      const BagSummary& s = p.bag->summary();
      for (const BagConnection& c : s.connections) {
        addTopic(c.topic, c.type);
        BagConnection& mine = summary_.connections[conn_of_[c.topic] - 1];
        if (mine.type.empty()) mine.type = c.type;
        if (mine.message_definition.empty()) mine.message_definition = c.message_definition;
        mine.messages += c.messages;
      }
      summary_.chunks += s.chunks;
      summary_.chunks_none += s.chunks_none;
      summary_.chunks_lz4 += s.chunks_lz4;
      summary_.chunks_zstd += s.chunks_zstd;
      summary_.chunks_bz2 += s.chunks_bz2;
      if (s.messages) {
        summary_.start_ns = first ? s.start_ns : std::min(summary_.start_ns, s.start_ns);
        summary_.end_ns = first ? s.end_ns : std::max(summary_.end_ns, s.end_ns);
        first = false;
      }
      summary_.messages += s.messages;
    }
    summary_.format = "ROS 2 bag (" + storage + ")";
  }

  std::string metadata_, folder_;
  BagSummary summary_;
  std::vector<Part> parts_;
  std::map<std::string, uint32_t> conn_of_;  ///< topic -> connection id
  std::map<std::string, size_t> ranks_;
  bool have_selection_ = false;
};

}  // namespace

std::unique_ptr<Bag> openRos2Bag(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    const fs::path meta = fs::path(path) / "metadata.yaml";
    if (!fs::is_regular_file(meta, ec))
      throw FileError(path, "no metadata.yaml (not a ROS 2 bag folder; 'ros2 bag reindex' writes one)");
    return std::make_unique<FolderBag>(meta.string());
  }
  if (!fs::exists(path, ec)) throw FileError(path, "no such file or folder");
  if (fs::path(path).filename() == "metadata.yaml") return std::make_unique<FolderBag>(path);
  if (isSqliteFile(path)) return std::make_unique<Db3Bag>(path);
  if (isMcap(path)) return openMcap(path);
  throw FileError(path, "not a ROS 2 bag (a folder with metadata.yaml, its metadata.yaml, a .db3 or a .mcap file)");
}

bool isRos2BagFolder(const std::string& path) {
  std::error_code ec;
  return fs::is_directory(path, ec) && fs::is_regular_file(fs::path(path) / "metadata.yaml", ec);
}

bool isSqliteFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  char b[sizeof kSqliteMagic];
  return f.read(b, sizeof b) && std::memcmp(b, kSqliteMagic, sizeof b) == 0;
}

}  // namespace terramap::io
