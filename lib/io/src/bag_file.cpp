#include "bag_file.hpp"

#include <lz4frame.h>

#include <filesystem>

#include "terramap/core/error.hpp"

namespace terramap::io::detail {

BagFile::BagFile(const std::string& path) : path_(path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) fail("not a readable file");
  size_ = std::filesystem::file_size(path, ec);
  if (ec) fail("cannot read its size");
  in_.open(path, std::ios::binary);
  if (!in_) fail("cannot open");
}

void BagFile::fail(const std::string& what) const { throw FileError(path_, what); }

std::vector<uint8_t> BagFile::readAt(uint64_t pos, uint64_t n, const char* what) {
  if (pos > size_ || n > size_ - pos) fail(std::string(what) + " runs past the end of the file (truncated?)");
  std::vector<uint8_t> b(static_cast<size_t>(n));
  in_.clear();
  in_.seekg(std::streamoff(pos));
  if (n && !in_.read(reinterpret_cast<char*>(b.data()), std::streamsize(n))) fail(std::string("cannot read ") + what);
  return b;
}

bool lz4FrameDecompress(const uint8_t* in, size_t in_size, uint8_t* out, size_t out_size) {
  LZ4F_dctx* dctx = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&dctx, LZ4F_VERSION))) return false;
  size_t out_at = 0, in_at = 0, hint = 1;
  while (hint != 0 && in_at < in_size) {
    size_t out_n = out_size - out_at, in_n = in_size - in_at;
    hint = LZ4F_decompress(dctx, out + out_at, &out_n, in + in_at, &in_n, nullptr);
    if (LZ4F_isError(hint)) break;
    out_at += out_n;
    in_at += in_n;
    if (out_n == 0 && in_n == 0) break;
  }
  LZ4F_freeDecompressionContext(dctx);
  return !LZ4F_isError(hint) && hint == 0 && out_at == out_size;
}

bool readableEncoding(const std::string& e, MessageEncoding& out) {
  if (e == "cdr") out = MessageEncoding::Cdr;
  else if (e == "ros1") out = MessageEncoding::Ros1;
  else return false;
  return true;
}

}  // namespace terramap::io::detail
