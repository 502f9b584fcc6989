// Image files over libpng (simplified API) and libjpeg: the only translation unit that includes
// them. OpenCV's imgcodecs is not used on purpose: in Debian it pulls in GDAL, Poppler, HDF5
// and about 150 other shared libraries, which would add 0.15 s and 40 MB to every terramap run.
#include "terramap/io/image.hpp"

#include <png.h>
// jpeglib.h needs FILE and size_t declared first.
#include <cstdio>
#include <jpeglib.h>

#include <algorithm>
#include <cerrno>
#include <csetjmp>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "terramap/core/error.hpp"
#include "terramap/io/io.hpp"
#include "cloud_io.hpp"  // detail::writeFileAtomically

namespace terramap::io {

namespace {

std::vector<unsigned char> slurp(const std::string& path) {
  requireRegularFile(path);
  std::ifstream f(path, std::ios::binary);
  if (!f) throw FileError(path, "cannot open for reading");
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (bytes.empty()) throw FileError(path, "empty file");
  return bytes;
}

/// "4290", "100.01", "0.0002": megapixels for messages.
std::string mpx(double pixels) {
  const double m = pixels / 1e6;
  char buf[64];
  std::snprintf(buf, sizeof buf, m >= 1000 ? "%.0f" : "%.6g", m);
  return buf;
}

/// The pixel limit, checked on the header's size before anything is allocated.
void checkPixels(const std::string& path, uint64_t width, uint64_t height, const ImageReadOptions& options) {
  if (width == 0 || height == 0)
    throw FileError(path, "image is " + std::to_string(width) + " x " + std::to_string(height) + " (empty)");
  const double n = double(width) * double(height);
  if (n > double(options.max_pixels))
    throw FileError(path, "image is " + std::to_string(width) + " x " + std::to_string(height) + " (" + mpx(n) +
                              " Mpx), more than the limit of " + mpx(double(options.max_pixels)) + " Mpx");
}

bool isPng(const std::vector<unsigned char>& b) {
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  return b.size() >= 8 && std::equal(sig, sig + 8, b.begin());
}

bool isJpeg(const std::vector<unsigned char>& b) { return b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF; }

uint32_t be32(const unsigned char* p) {
  return (uint32_t(p[0]) << 24) | (uint32_t(p[1]) << 16) | (uint32_t(p[2]) << 8) | uint32_t(p[3]);
}

/// libpng refuses wider or taller images itself (PNG_USER_WIDTH_MAX / PNG_USER_HEIGHT_MAX).
constexpr uint32_t kPngMaxSide = 1000000;

/// The size in a PNG's IHDR chunk (it must be the first chunk), checked against the limits
/// before libpng sees the file. A file without a complete IHDR is left to libpng to refuse.
void checkPngSize(const std::string& path, uint32_t w, uint32_t h, const ImageReadOptions& options) {
  checkPixels(path, w, h, options);
  if (w > kPngMaxSide || h > kPngMaxSide)
    throw FileError(path, "image is " + std::to_string(w) + " x " + std::to_string(h) +
                              ": PNG images wider or taller than " + std::to_string(kPngMaxSide) +
                              " pixels are not read");
}

void checkPngHeader(const std::string& path, const std::vector<unsigned char>& b, const ImageReadOptions& options) {
  if (b.size() < 24 || std::memcmp(b.data() + 12, "IHDR", 4) != 0) return;
  checkPngSize(path, be32(b.data() + 16), be32(b.data() + 20), options);
}

/// A PNG's chunks walked by their lengths (8-byte signature, then length, type, data, CRC): the
/// file must hold every chunk whole up to IEND (bytes after IEND are ignored). libpng's simplified
/// API stops reading after the image data, so a file cut after its last IDAT would pass.
void checkPngChunks(const std::string& path, const std::vector<unsigned char>& b, const char* what = "image") {
  const std::string bad = std::string("not a readable ") + what + " (PNG: ";
  size_t at = 8;
  for (;;) {
    if (b.size() - at < 12)
      throw FileError(path, bad + "truncated, the file ends before its IEND chunk)");
    const uint32_t len = be32(b.data() + at);
    if (len > 0x7fffffffu) throw FileError(path, bad + "chunk length over 2^31 - 1)");
    if (len > b.size() - at - 12)
      throw FileError(path, bad + "truncated, a chunk runs past the end of the file)");
    if (std::memcmp(b.data() + at + 4, "IEND", 4) == 0) return;
    at += 12 + size_t(len);
  }
}

/// PNG in its own channel layout: 1 (grey), 3 (BGR) or 4 (BGRA) 8-bit channels. 16-bit files are
/// refused (no silent loss of precision).
cv::Mat decodePng(const std::string& path, const std::vector<unsigned char>& bytes, const ImageReadOptions& options) {
  checkPngHeader(path, bytes, options);
  checkPngChunks(path, bytes);
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&img, bytes.data(), bytes.size()))
    throw FileError(path, std::string("not a readable image (PNG: ") + img.message + ")");
  if (img.format & PNG_FORMAT_FLAG_LINEAR) {
    png_image_free(&img);
    throw FileError(path, "16-bit PNG images are not supported (8-bit expected)");
  }
  try {
    checkPixels(path, img.width, img.height, options);  // the same IHDR: belt and braces
  } catch (...) {
    png_image_free(&img);
    throw;
  }
  const bool colour = (img.format & PNG_FORMAT_FLAG_COLOR) != 0;
  const bool alpha = (img.format & PNG_FORMAT_FLAG_ALPHA) != 0;
  int type;
  if (!colour && !alpha) {
    img.format = PNG_FORMAT_GRAY;
    type = CV_8UC1;
  } else if (alpha) {
    img.format = PNG_FORMAT_BGRA;
    type = CV_8UC4;
  } else {
    img.format = PNG_FORMAT_BGR;
    type = CV_8UC3;
  }
  cv::Mat m(int(img.height), int(img.width), type);
  if (!png_image_finish_read(&img, nullptr, m.data, png_int_32(m.step[0]), nullptr)) {
    const std::string msg = img.message;
    png_image_free(&img);
    throw FileError(path, "not a readable image (PNG: " + msg + ")");
  }
  return m;
}

struct JpegError {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
};

void jpegFail(j_common_ptr cinfo) {
  auto* e = reinterpret_cast<JpegError*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, e->message);
  std::longjmp(e->jump, 1);
}

// Counts warnings (level -1, e.g. premature end of data) without printing anything.
void jpegQuiet(j_common_ptr cinfo, int level) {
  if (level < 0) ++cinfo->err->num_warnings;
}

/// JPEG as BGR (colour) or grey. A truncated file (libjpeg warns and pads with grey) is an error.
cv::Mat decodeJpeg(const std::string& path, const std::vector<unsigned char>& bytes, const ImageReadOptions& options) {
  jpeg_decompress_struct cinfo;
  JpegError err;
  cinfo.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = jpegFail;
  err.mgr.emit_message = jpegQuiet;
  cv::Mat m;
  if (setjmp(err.jump)) {
    jpeg_destroy_decompress(&cinfo);
    throw FileError(path, std::string("not a readable image (JPEG: ") + err.message + ")");
  }
  jpeg_create_decompress(&cinfo);
  jpeg_mem_src(&cinfo, bytes.data(), static_cast<unsigned long>(bytes.size()));
  jpeg_read_header(&cinfo, TRUE);
  // The size is known from the frame header now; nothing is allocated for the pixels yet.
  if (double(cinfo.image_width) * double(cinfo.image_height) > double(options.max_pixels)) {
    const JDIMENSION w = cinfo.image_width, h = cinfo.image_height;
    jpeg_destroy_decompress(&cinfo);
    checkPixels(path, w, h, options);  // throws
  }
  const bool grey = cinfo.jpeg_color_space == JCS_GRAYSCALE;
  cinfo.out_color_space = grey ? JCS_GRAYSCALE : JCS_EXT_BGR;
  jpeg_start_decompress(&cinfo);
  m.create(int(cinfo.output_height), int(cinfo.output_width), grey ? CV_8UC1 : CV_8UC3);
  while (cinfo.output_scanline < cinfo.output_height) {
    JSAMPROW row = m.ptr<unsigned char>(int(cinfo.output_scanline));
    jpeg_read_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_decompress(&cinfo);
  // Counted after finish: damaged entropy-coded data often shows only there, as bytes left
  // over before the EOI marker (libjpeg's "extraneous bytes" warning).
  const long warnings = cinfo.err->num_warnings;
  jpeg_destroy_decompress(&cinfo);
  if (warnings > 0) throw FileError(path, "not a readable image (JPEG: truncated or corrupt data)");
  return m;
}

/// options.validate(), its error naming `path`.
void checkOptions(const std::string& path, const ImageReadOptions& options) {
  try {
    options.validate();
  } catch (const Error& e) {
    throw FileError(path, e.what());
  }
}

cv::Mat decodeBytes(const std::string& path, const std::vector<unsigned char>& bytes, const ImageReadOptions& options) {
  checkOptions(path, options);
  if (isPng(bytes)) return decodePng(path, bytes, options);
  if (isJpeg(bytes)) return decodeJpeg(path, bytes, options);
  throw FileError(path, "not a readable image (only PNG and JPEG files are read)");
}

/// The frame header's size of a JPEG stream read from `f` (just after its SOI marker): markers are
/// walked by their lengths up to the first SOFn; nothing else is read.
bool jpegFrameSize(std::FILE* f, uint32_t& w, uint32_t& h, std::string& why) {
  for (;;) {
    int c = std::fgetc(f);
    if (c == EOF) break;
    if (c != 0xFF) {
      why = "JPEG: no marker where one is due";
      return false;
    }
    while (c == 0xFF) c = std::fgetc(f);  // fill bytes
    if (c == EOF) break;
    const int m = c;
    if (m == 0x01 || (m >= 0xD0 && m <= 0xD7)) continue;  // no length
    if (m == 0xD9 || m == 0xDA) {
      why = "JPEG: no frame header before the image data";
      return false;
    }
    unsigned char l[2];
    if (std::fread(l, 1, 2, f) != 2) break;
    const unsigned len = (unsigned(l[0]) << 8) | l[1];
    if (len < 2) {
      why = "JPEG: marker segment length below 2";
      return false;
    }
    const bool sof = m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC;
    if (sof) {
      unsigned char p[5];
      if (len < 7 || std::fread(p, 1, 5, f) != 5) break;
      h = (uint32_t(p[1]) << 8) | p[2];
      w = (uint32_t(p[3]) << 8) | p[4];
      return true;
    }
    if (std::fseek(f, long(len) - 2, SEEK_CUR) != 0) break;
  }
  why = "JPEG: truncated before its frame header";
  return false;
}

}  // namespace

std::string sizeText(const ImageSize& s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

ImageSize readImageSize(const std::string& path, const ImageReadOptions& options) {
  checkOptions(path, options);
  requireRegularFile(path);
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw FileError(path, "cannot open for reading");
  unsigned char b[24];
  const size_t got = std::fread(b, 1, sizeof b, f);
  uint32_t w = 0, h = 0;
  std::string why;
  bool ok = false;
  const std::vector<unsigned char> head(b, b + got);
  if (got == 0) {
    why = "empty file";
  } else if (isPng(head)) {
    ok = got == 24 && std::memcmp(b + 12, "IHDR", 4) == 0;
    if (ok) {
      w = be32(b + 16);
      h = be32(b + 20);
    } else {
      why = "not a readable image (PNG: no IHDR chunk first)";
    }
  } else if (isJpeg(head)) {
    if (std::fseek(f, 2, SEEK_SET) == 0) ok = jpegFrameSize(f, w, h, why);
    if (!ok) why = "not a readable image (" + (why.empty() ? std::string("JPEG: cannot seek") : why) + ")";
  } else {
    why = "not a readable image (only PNG and JPEG files are read)";
  }
  std::fclose(f);
  if (!ok) throw FileError(path, why);
  if (isPng(head)) checkPngSize(path, w, h, options);
  else checkPixels(path, w, h, options);  // a JPEG's sides are 16-bit
  return ImageSize{int(w), int(h)};
}

void ImageReadOptions::validate() const { require(max_pixels >= 1, "image reading: max_pixels must be >= 1"); }

static cv::Mat decode(const std::string& path, const ImageReadOptions& options) {
  checkOptions(path, options);
  return decodeBytes(path, slurp(path), options);
}

cv::Mat decodeColorImage(const std::string& name, const std::vector<unsigned char>& bytes, const ImageReadOptions& options) {
  cv::Mat m = decodeBytes(name, bytes, options);
  if (m.channels() == 1) cv::cvtColor(m, m, cv::COLOR_GRAY2BGR);
  else if (m.channels() == 4) cv::cvtColor(m, m, cv::COLOR_BGRA2BGR);
  return m;
}

cv::Mat readColorImage(const std::string& path, const ImageReadOptions& options) {
  checkOptions(path, options);
  return decodeColorImage(path, slurp(path), options);
}

cv::Mat readGrayImage(const std::string& path, const ImageReadOptions& options) {
  cv::Mat m = decode(path, options);
  if (m.type() != CV_8UC1)
    throw FileError(path, "expected a single-channel 8-bit image, got " + std::to_string(m.channels()) + " channels");
  return m;
}

namespace {

struct PngBuffer {
  std::vector<unsigned char> bytes;
};

void pngWriteBytes(png_structp png, png_bytep data, png_size_t n) {
  auto* b = static_cast<PngBuffer*>(png_get_io_ptr(png));
  b->bytes.insert(b->bytes.end(), data, data + n);
}
void pngFlush(png_structp) {}
/// libpng errors: keep the message (the error pointer is a std::string) and jump back to the
/// setjmp of the caller, as libpng intends (no C++ exception crosses the C library).
void pngError(png_structp png, png_const_charp msg) {
  auto* m = static_cast<std::string*>(png_get_error_ptr(png));
  if (m) *m = msg ? msg : "libpng error";
  png_longjmp(png, 1);
}
void pngWarning(png_structp, png_const_charp) {}

struct PngReader {
  const std::vector<unsigned char>* bytes;
  size_t at = 0;
};
void pngReadBytes(png_structp png, png_bytep out, png_size_t n) {
  auto* r = static_cast<PngReader*>(png_get_io_ptr(png));
  if (r->at + n > r->bytes->size()) png_error(png, "truncated PNG data");  // longjmps
  std::memcpy(out, r->bytes->data() + r->at, n);
  r->at += n;
}

/// 16-bit grey PNG through libpng's full API (big-endian samples swapped to the host order).
bool encodePng16(const cv::Mat& image, std::vector<unsigned char>& out, std::string& err) {
  PngBuffer buf;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &err, pngError, pngWarning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, &buf, pngWriteBytes, pngFlush);
  png_set_IHDR(png, info, png_uint_32(image.cols), png_uint_32(image.rows), 16, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 3);
  png_write_info(png, info);
  png_set_swap(png);
  for (int y = 0; y < image.rows; ++y) png_write_row(png, const_cast<png_bytep>(image.ptr<unsigned char>(y)));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  out.swap(buf.bytes);
  return true;
}

bool decodePng16(const std::vector<unsigned char>& bytes, cv::Mat& m, std::string& err, const ImageReadOptions& options) {
  PngReader rd{&bytes, 0};
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &err, pngError, pngWarning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_set_read_fn(png, &rd, pngReadBytes);
  // libpng's own limits (its errors longjmp back above, they never abort): the pixel limit
  // is checked on the IHDR before this; here no side may exceed it either.
  const png_uint_32 side = png_uint_32(std::min<uint64_t>(options.max_pixels, kPngMaxSide));
  png_set_user_limits(png, side, side);
  png_read_info(png, info);
  if (double(png_get_image_width(png, info)) * double(png_get_image_height(png, info)) > double(options.max_pixels)) {
    err = "more than the pixel limit";
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  if (png_get_bit_depth(png, info) != 16 || png_get_color_type(png, info) != PNG_COLOR_TYPE_GRAY) {
    err = "expected a 16-bit single-channel PNG";
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_set_swap(png);
  m.create(int(png_get_image_height(png, info)), int(png_get_image_width(png, info)), CV_16UC1);
  for (int y = 0; y < m.rows; ++y) png_read_row(png, m.ptr<unsigned char>(y), nullptr);
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

/// A failed write names its reason (strerror: a full disk, a file size limit).
void writeBytesAtomically(const std::string& path, const unsigned char* data, size_t size) {
  detail::writeFileAtomically(path, data, size);
}

}  // namespace

cv::Mat readDepthImage(const std::string& path, const ImageReadOptions& options) {
  checkOptions(path, options);
  return decodeDepthImage(path, slurp(path), options);
}

cv::Mat decodeDepthImage(const std::string& path, const std::vector<unsigned char>& bytes, const ImageReadOptions& options) {
  checkOptions(path, options);
  if (!isPng(bytes)) throw FileError(path, "not a PNG depth image");
  checkPngHeader(path, bytes, options);
  checkPngChunks(path, bytes, "depth image");
  cv::Mat m;
  std::string err;
  if (!decodePng16(bytes, m, err, options)) throw FileError(path, "not a readable depth image (" + err + ")");
  return m;
}

void writeImage(const std::string& path, const cv::Mat& image) {
  if (image.empty()) throw FileError(path, "refusing to write an empty image");
  std::string ext = std::filesystem::path(path).extension().string();
  for (auto& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".png") throw FileError(path, "images are written as PNG: the name must end in .png");
  if (image.type() == CV_16UC1) {
    std::vector<unsigned char> bytes;
    std::string err;
    if (!encodePng16(image, bytes, err)) throw FileError(path, "cannot encode PNG: " + err);
    writeBytesAtomically(path, bytes.data(), bytes.size());
    return;
  }
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3 && image.channels() != 4))
    throw FileError(path, "only 8-bit grey, BGR or BGRA images are written");
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  img.width = png_uint_32(image.cols);
  img.height = png_uint_32(image.rows);
  img.format = image.channels() == 1 ? PNG_FORMAT_GRAY : image.channels() == 3 ? PNG_FORMAT_BGR : PNG_FORMAT_BGRA;
  img.flags |= PNG_IMAGE_FLAG_FAST;  // faster zlib setting: masks and overlays, not archives
  const png_int_32 stride = png_int_32(image.step[0]);
  // One encoding pass into a buffer of the largest possible size.
  png_alloc_size_t size = PNG_IMAGE_PNG_SIZE_MAX(img);
  std::vector<unsigned char> bytes(size);
  if (!png_image_write_to_memory(&img, bytes.data(), &size, 0, image.data, stride, nullptr))
    throw FileError(path, std::string("cannot encode PNG: ") + img.message);
  writeBytesAtomically(path, bytes.data(), size);
}

}  // namespace terramap::io
