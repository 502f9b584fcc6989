// Image files over libpng (simplified API) and libjpeg: the only translation unit that includes
// them. OpenCV's imgcodecs is not used on purpose: in Debian it pulls in GDAL, Poppler, HDF5
// and about 150 other shared libraries, which would add 0.15 s and 40 MB to every terramap run.
#include "terramap/io/image.hpp"

#include <png.h>
// jpeglib.h needs FILE and size_t declared first.
#include <cstdio>
#include <jpeglib.h>

#include <algorithm>
#include <csetjmp>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "terramap/core/error.hpp"
#include "terramap/io/io.hpp"

namespace terramap::io {

namespace {

std::vector<unsigned char> slurp(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw FileError(path, "no such file");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw FileError(path, "cannot open for reading");
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (bytes.empty()) throw FileError(path, "empty file");
  return bytes;
}

bool isPng(const std::vector<unsigned char>& b) {
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  return b.size() >= 8 && std::equal(sig, sig + 8, b.begin());
}

bool isJpeg(const std::vector<unsigned char>& b) { return b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF; }

/// PNG in its own channel layout: 1 (grey), 3 (BGR) or 4 (BGRA) 8-bit channels. 16-bit files are
/// refused (no silent loss of precision).
cv::Mat decodePng(const std::string& path, const std::vector<unsigned char>& bytes) {
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&img, bytes.data(), bytes.size()))
    throw FileError(path, std::string("not a readable image (PNG: ") + img.message + ")");
  if (img.format & PNG_FORMAT_FLAG_LINEAR) {
    png_image_free(&img);
    throw FileError(path, "16-bit PNG images are not supported (8-bit expected)");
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
cv::Mat decodeJpeg(const std::string& path, const std::vector<unsigned char>& bytes) {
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
  const bool grey = cinfo.jpeg_color_space == JCS_GRAYSCALE;
  cinfo.out_color_space = grey ? JCS_GRAYSCALE : JCS_EXT_BGR;
  jpeg_start_decompress(&cinfo);
  m.create(int(cinfo.output_height), int(cinfo.output_width), grey ? CV_8UC1 : CV_8UC3);
  while (cinfo.output_scanline < cinfo.output_height) {
    JSAMPROW row = m.ptr<unsigned char>(int(cinfo.output_scanline));
    jpeg_read_scanlines(&cinfo, &row, 1);
  }
  const long warnings = cinfo.err->num_warnings;
  jpeg_finish_decompress(&cinfo);
  jpeg_destroy_decompress(&cinfo);
  if (warnings > 0) throw FileError(path, "not a readable image (JPEG: truncated or corrupt data)");
  return m;
}

cv::Mat decode(const std::string& path) {
  const std::vector<unsigned char> bytes = slurp(path);
  if (isPng(bytes)) return decodePng(path, bytes);
  if (isJpeg(bytes)) return decodeJpeg(path, bytes);
  throw FileError(path, "not a readable image (only PNG and JPEG files are read)");
}

}  // namespace

cv::Mat readColorImage(const std::string& path) {
  cv::Mat m = decode(path);
  if (m.channels() == 1) cv::cvtColor(m, m, cv::COLOR_GRAY2BGR);
  else if (m.channels() == 4) cv::cvtColor(m, m, cv::COLOR_BGRA2BGR);
  return m;
}

cv::Mat readGrayImage(const std::string& path) {
  cv::Mat m = decode(path);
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

bool decodePng16(const std::vector<unsigned char>& bytes, cv::Mat& m, std::string& err) {
  PngReader rd{&bytes, 0};
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &err, pngError, pngWarning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_set_read_fn(png, &rd, pngReadBytes);
  png_read_info(png, info);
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

void writeBytesAtomically(const std::string& path, const unsigned char* data, size_t size) {
  AtomicFile out(path);
  {
    std::ofstream f(out.tmpPath(), std::ios::binary);
    if (!f) throw FileError(path, "cannot open for writing");
    f.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    if (!f) throw FileError(path, "write failed");
  }
  out.commit();
}

}  // namespace

cv::Mat readDepthImage(const std::string& path) {
  const std::vector<unsigned char> bytes = slurp(path);
  if (!isPng(bytes)) throw FileError(path, "not a PNG depth image");
  cv::Mat m;
  std::string err;
  if (!decodePng16(bytes, m, err)) throw FileError(path, "not a readable depth image (" + err + ")");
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
