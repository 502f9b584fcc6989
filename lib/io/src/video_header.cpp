// The frame size a video container declares (terramap/io/video_header.hpp): a bounded walk of RIFF
// AVI chunks and ISO base media boxes that reads header structures only and seeks past the data.
#include "terramap/io/video_header.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>
#include <string>

#include "terramap/core/clean_text.hpp"
#include "terramap/core/error.hpp"

namespace terramap::io {

namespace {

/// Header structures visited at the most (a file of millions of empty chunks is refused, not
/// walked for minutes) and the deepest nesting followed.
constexpr int kMaxNodes = 100000;
constexpr int kMaxDepth = 8;

class Reader {
 public:
  explicit Reader(const std::string& path) : path_(path) {
    f_ = std::fopen(path.c_str(), "rb");
    if (!f_) throw FileError(path, std::string("cannot open: ") + std::strerror(errno));
    struct stat st;
    if (::fstat(::fileno(f_), &st) != 0) {
      const int e = errno;
      std::fclose(f_);
      throw FileError(path, std::string("cannot read: ") + std::strerror(e));
    }
    size_ = uint64_t(st.st_size);
  }
  ~Reader() { std::fclose(f_); }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  uint64_t size() const { return size_; }

  /// `n` bytes at `at`; false when the file ends first.
  bool read(uint64_t at, void* out, size_t n) {
    if (at > size_ || n > size_ - at) return false;
    if (::fseeko(f_, off_t(at), SEEK_SET) != 0) throw FileError(path_, std::string("cannot seek: ") + std::strerror(errno));
    if (std::fread(out, 1, n, f_) != n) {
      if (std::ferror(f_)) throw FileError(path_, std::string("read error: ") + std::strerror(errno));
      return false;
    }
    return true;
  }

  /// Counts one visited structure; FileError past kMaxNodes.
  void visit() {
    if (++nodes_ > kMaxNodes)
      throw FileError(path_, "more than " + std::to_string(kMaxNodes) + " header structures before the frame data");
  }

  [[noreturn]] void fail(const std::string& what) const { throw FileError(path_, what); }

 private:
  std::string path_;
  std::FILE* f_ = nullptr;
  uint64_t size_ = 0;
  int nodes_ = 0;
};

uint32_t le32(const unsigned char* p) { return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24; }
uint32_t be32(const unsigned char* p) { return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | uint32_t(p[3]); }
uint16_t be16(const unsigned char* p) { return uint16_t(uint16_t(p[0]) << 8 | p[1]); }
uint64_t be64(const unsigned char* p) { return uint64_t(be32(p)) << 32 | be32(p + 4); }

std::string fourcc(const unsigned char* p) { return cleanText(std::string(reinterpret_cast<const char*>(p), 4)); }

void keepLarger(VideoHeader& h, uint64_t w, uint64_t hh) {
  h.width = int(std::max<uint64_t>(uint64_t(h.width), std::min<uint64_t>(w, INT_MAX)));
  h.height = int(std::max<uint64_t>(uint64_t(h.height), std::min<uint64_t>(hh, INT_MAX)));
}

// ---- RIFF AVI -------------------------------------------------------------------------------

struct AviWalk {
  Reader& r;
  VideoHeader& h;
  std::string stream_type;  ///< fccType of the last strh ("vids" for video)
  bool done = false;        ///< the movi list was reached: the frame data starts there

  void walk(uint64_t begin, uint64_t end, int depth) {
    uint64_t pos = begin;
    while (!done && pos + 8 <= end) {
      r.visit();
      unsigned char hd[12];
      if (!r.read(pos, hd, 8)) r.fail("AVI header cut short at byte " + std::to_string(pos));
      const std::string id = fourcc(hd);
      const uint64_t size = le32(hd + 4), body = pos + 8;
      if (id == "LIST" && size >= 4 && r.read(body, hd + 8, 4) && fourcc(hd + 8) == "movi") {
        done = true;  // the frame data: FFmpeg reports a cut one as it reads it
        return;
      }
      if (size > end - body) {
        if (body + size > r.size())
          r.fail("truncated: AVI chunk '" + id + "' at byte " + std::to_string(pos) + " declares " + std::to_string(size) +
                 " bytes, the file ends " + std::to_string(r.size() - body) + " bytes after its start");
        r.fail("AVI chunk '" + id + "' at byte " + std::to_string(pos) + " declares " + std::to_string(size) +
               " bytes, more than its list holds (" + std::to_string(end - body) + ")");
      }
      if (id == "LIST") {
        if (size < 4) r.fail("AVI list at byte " + std::to_string(pos) + " is shorter than its type");
        if (!r.read(body, hd + 8, 4)) r.fail("AVI header cut short at byte " + std::to_string(body));
        if (depth < kMaxDepth) walk(body + 4, body + size, depth + 1);
      } else if (id == "avih") {
        unsigned char a[40];
        if (size < sizeof a || !r.read(body, a, sizeof a)) r.fail("AVI main header (avih) is shorter than 40 bytes");
        h.frames = std::max<uint64_t>(h.frames, le32(a + 16));
        keepLarger(h, le32(a + 32), le32(a + 36));
      } else if (id == "strh") {
        unsigned char t[4];
        if (size < 4 || !r.read(body, t, 4)) r.fail("AVI stream header (strh) is shorter than 4 bytes");
        stream_type = fourcc(t);
      } else if (id == "strf" && stream_type == "vids") {
        unsigned char b[12];
        if (size < sizeof b || !r.read(body, b, sizeof b)) r.fail("AVI video format (strf) is shorter than 12 bytes");
        const int64_t w = int32_t(le32(b + 4)), hh = int32_t(le32(b + 8));  // biHeight < 0: top-down rows
        keepLarger(h, uint64_t(w < 0 ? -w : w), uint64_t(hh < 0 ? -hh : hh));
      }
      pos = body + size + (size & 1);  // chunks are padded to an even size
    }
  }
};

// ---- ISO base media (MP4, MOV) ---------------------------------------------------------------

struct Mp4Walk {
  Reader& r;
  VideoHeader& h;
  std::string handler;  ///< hdlr handler type of the current track's media ("vide" for video)

  void walk(uint64_t begin, uint64_t end, int depth) {
    uint64_t pos = begin;
    while (pos + 8 <= end) {
      r.visit();
      unsigned char hd[16];
      if (!r.read(pos, hd, 8)) r.fail("MP4 header cut short at byte " + std::to_string(pos));
      const std::string type = fourcc(hd + 4);
      uint64_t size = be32(hd), header = 8;
      if (size == 1) {
        if (!r.read(pos + 8, hd + 8, 8)) r.fail("MP4 box '" + type + "' cut short at byte " + std::to_string(pos));
        size = be64(hd + 8);
        header = 16;
      } else if (size == 0) {
        size = end - pos;  // to the end of the file (or its parent)
      }
      if (size < header)
        r.fail("MP4 box '" + type + "' at byte " + std::to_string(pos) + " declares " + std::to_string(size) +
               " bytes, less than its header");
      if (size > end - pos) {
        if (depth == 0 && type == "mdat") return;  // a cut recording: the frame data runs to the end
        if (pos + size > r.size())
          r.fail("truncated: MP4 box '" + type + "' at byte " + std::to_string(pos) + " declares " + std::to_string(size) +
                 " bytes, the file ends " + std::to_string(r.size() - pos) + " bytes after its start");
        r.fail("MP4 box '" + type + "' at byte " + std::to_string(pos) + " declares " + std::to_string(size) +
               " bytes, more than its parent holds (" + std::to_string(end - pos) + ")");
      }
      const uint64_t body = pos + header, body_end = pos + size;
      if (type == "moov" || type == "trak" || type == "mdia" || type == "minf" || type == "stbl") {
        if (type == "trak") handler.clear();
        if (depth < kMaxDepth) walk(body, body_end, depth + 1);
      } else if (type == "hdlr") {
        unsigned char b[12];
        if (body_end - body < sizeof b || !r.read(body, b, sizeof b)) r.fail("MP4 handler (hdlr) is shorter than 12 bytes");
        handler = fourcc(b + 8);
      } else if (type == "tkhd") {
        unsigned char v;
        if (body_end - body < 1 || !r.read(body, &v, 1)) r.fail("MP4 track header (tkhd) is empty");
        const uint64_t at = v == 1 ? 88 : 76;  // width, height (16.16) after the times and the matrix
        unsigned char b[8];
        if (body_end - body < at + 8 || !r.read(body + at, b, 8))
          r.fail("MP4 track header (tkhd) is shorter than " + std::to_string(at + 8) + " bytes");
        keepLarger(h, be32(b) >> 16, be32(b + 4) >> 16);
      } else if (type == "stsd" && handler == "vide") {
        unsigned char b[8];
        if (body_end - body < 8 || !r.read(body, b, 8)) r.fail("MP4 sample description (stsd) is shorter than 8 bytes");
        const uint32_t n = be32(b + 4);
        uint64_t at = body + 8;
        for (uint32_t k = 0; k < n && at + 8 <= body_end; ++k) {
          r.visit();
          unsigned char e[36];
          if (!r.read(at, e, 8)) r.fail("MP4 sample entry cut short at byte " + std::to_string(at));
          const uint64_t esize = be32(e);
          if (esize < 8 || esize > body_end - at)
            r.fail("MP4 sample entry at byte " + std::to_string(at) + " declares " + std::to_string(esize) +
                   " bytes, not within its description");
          // VisualSampleEntry: 6 reserved, data reference (2), 16 pre-defined / reserved, then
          // width and height (16 bits each).
          if (esize >= 36 && r.read(at, e, 36)) keepLarger(h, be16(e + 32), be16(e + 34));
          at += esize;
        }
      }
      pos = body_end;
    }
  }
};

bool isMp4TopBox(const std::string& t) {
  return t == "ftyp" || t == "moov" || t == "mdat" || t == "free" || t == "skip" || t == "wide" || t == "pnot";
}

}  // namespace

VideoHeader readVideoHeader(const std::string& path) {
  Reader r(path);
  VideoHeader h;
  unsigned char head[12];
  if (!r.read(0, head, sizeof head)) return h;  // too short for either container
  if (std::memcmp(head, "RIFF", 4) == 0 && std::memcmp(head + 8, "AVI ", 4) == 0) {
    h.container = "avi";
    // The RIFF size of a recording cut short (or still being written) may exceed the file.
    const uint64_t end = std::min<uint64_t>(r.size(), 8 + uint64_t(le32(head + 4)));
    AviWalk w{r, h, {}};
    w.walk(12, end, 0);
  } else if (isMp4TopBox(fourcc(head + 4))) {
    h.container = "mp4";
    Mp4Walk w{r, h, {}};
    w.walk(0, r.size(), 0);
  }
  return h;
}

}  // namespace terramap::io
