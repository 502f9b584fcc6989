#include "terramap/io/bag_frames.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <limits>
#include <utility>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "terramap/core/clean_text.hpp"
#include "terramap/core/error.hpp"

namespace terramap::io {

namespace {

constexpr char kImage[] = "sensor_msgs/Image";
constexpr char kCompressed[] = "sensor_msgs/CompressedImage";
constexpr char kCloud[] = "sensor_msgs/PointCloud2";
constexpr char kInfo[] = "sensor_msgs/CameraInfo";
/// Images held while waiting for their partner (a partner topic that pauses must not make the
/// source hold the bag's images): beyond this the front image is decided with what was read.
constexpr size_t kMaxHeld = 64;

void checkPixels(uint64_t w, uint64_t h, const ImageReadOptions& o) {
  if (w * h > o.max_pixels)
    throw Error("the image is " + std::to_string(w) + "x" + std::to_string(h) + ", more than the limit of " +
                std::to_string(o.max_pixels) + " pixels");
}

/// A CompressedImage's bytes decoded by `decode` (which names its input "": the caller names the
/// bag); its FileError becomes an Error with the problem alone.
template <class F>
cv::Mat decodeCompressed(F decode) {
  try {
    return decode();
  } catch (const FileError& e) {
    throw Error(e.problem());
  }
}

cv::Mat imageView(const ImageMessage& im, int type) {
  return cv::Mat(int(im.height), int(im.width), type, const_cast<uint8_t*>(im.data.data()), im.step);
}

std::string rank6(size_t k) {
  char b[24];
  std::snprintf(b, sizeof b, "%06zu", k);
  return b;
}

}  // namespace

cv::Mat colorImageFromMessage(const BagMessage& m, const std::string& type, const ImageReadOptions& options) {
  if (type == kCompressed) {
    const CompressedImageMessage c = decodeCompressedImage(m.data.data(), m.data.size(), m.encoding);
    if (c.format.find("compressedDepth") != std::string::npos)
      throw Error("CompressedImage format '" + cleanText(c.format) + "' is a depth image, not a colour one");
    const std::vector<unsigned char> bytes(c.data.begin(), c.data.end());
    return decodeCompressed([&] { return decodeColorImage("", bytes, options); });
  }
  if (type != kImage) throw Error("type " + cleanText(type) + " is not an image");
  const ImageMessage im = decodeImageMessage(m.data.data(), m.data.size(), m.encoding);
  checkPixels(im.width, im.height, options);
  if (im.width == 0 || im.height == 0) throw Error("the image is empty (" + std::to_string(im.width) + "x" + std::to_string(im.height) + ")");
  const std::string& e = im.encoding;
  cv::Mat out;
  if (e == "bgr8" || e == "8UC3") out = imageView(im, CV_8UC3).clone();
  else if (e == "rgb8") cv::cvtColor(imageView(im, CV_8UC3), out, cv::COLOR_RGB2BGR);
  else if (e == "mono8" || e == "8UC1") cv::cvtColor(imageView(im, CV_8UC1), out, cv::COLOR_GRAY2BGR);
  else if (e == "rgba8") cv::cvtColor(imageView(im, CV_8UC4), out, cv::COLOR_RGBA2BGR);
  else if (e == "bgra8" || e == "8UC4") cv::cvtColor(imageView(im, CV_8UC4), out, cv::COLOR_BGRA2BGR);
  else
    throw Error("Image encoding '" + cleanText(e) + "' is not a colour image (rgb8, bgr8, mono8, rgba8, bgra8 are read)");
  return out;
}

cv::Mat depthImageFromMessage(const BagMessage& m, const std::string& type, double depth_scale, const ImageReadOptions& options) {
  require(depth_scale > 0 && std::isfinite(depth_scale), "depth_scale must be > 0");
  cv::Mat raw;
  if (type == kCompressed) {
    const CompressedImageMessage c = decodeCompressedImage(m.data.data(), m.data.size(), m.encoding);
    size_t skip = 0;
    // image_transport's compressedDepth: a 12-byte ConfigHeader (format, depthQuantA, depthQuantB)
    // before the PNG of 16-bit depth.
    if (c.format.find("compressedDepth") != std::string::npos) {
      if (c.format.find("32FC1") != std::string::npos)
        throw Error("CompressedImage format '" + cleanText(c.format) + "' (inverse-depth quantised 32FC1) is not read; 16UC1 is");
      skip = 12;
    } else if (c.format.find("png") == std::string::npos) {
      throw Error("CompressedImage format '" + cleanText(c.format) + "' is not a depth image (png or compressedDepth png)");
    }
    if (c.data.size() < skip) throw Error("CompressedImage: compressedDepth data shorter than its 12-byte header");
    const std::vector<unsigned char> bytes(c.data.begin() + std::ptrdiff_t(skip), c.data.end());
    raw = decodeCompressed([&] { return decodeDepthImage("", bytes, options); });
  } else if (type == kImage) {
    const ImageMessage im = decodeImageMessage(m.data.data(), m.data.size(), m.encoding);
    checkPixels(im.width, im.height, options);
    if (im.width == 0 || im.height == 0) throw Error("the depth image is empty (" + std::to_string(im.width) + "x" + std::to_string(im.height) + ")");
    if (im.encoding == "16UC1" || im.encoding == "mono16") {
      raw = imageView(im, CV_16UC1).clone();
      if (im.big_endian)
        for (int y = 0; y < raw.rows; ++y)
          for (uint16_t& v : cv::Mat_<uint16_t>(raw.row(y))) v = uint16_t((v >> 8) | (v << 8));
    } else if (im.encoding == "32FC1") {
      cv::Mat f = imageView(im, CV_32FC1).clone();
      for (int y = 0; y < f.rows; ++y)
        for (float& v : cv::Mat_<float>(f.row(y))) {
          if (im.big_endian) {
            uint32_t u;
            std::memcpy(&u, &v, 4);
            u = __builtin_bswap32(u);
            std::memcpy(&v, &u, 4);
          }
          if (!std::isfinite(v) || v < 0) v = 0;
        }
      if (f.empty()) throw Error("the depth image is empty");
      return f;
    } else {
      throw Error("Image encoding '" + cleanText(im.encoding) + "' is not a depth image (16UC1, mono16, 32FC1 are read)");
    }
  } else {
    throw Error("type " + cleanText(type) + " is not an image");
  }
  if (raw.empty()) throw Error("the depth image is empty");
  cv::Mat out;
  raw.convertTo(out, CV_32FC1, 1.0 / depth_scale);  // as readRgbdFrame converts a folder's
  return out;
}

PinholeIntrinsics intrinsicsFromCameraInfo(const CameraInfoMessage& info) {
  PinholeIntrinsics k;
  k.fx = info.K[0];
  k.fy = info.K[4];
  k.cx = info.K[2];
  k.cy = info.K[5];
  k.width = int(std::min<uint32_t>(info.width, uint32_t(std::numeric_limits<int>::max())));
  k.height = int(std::min<uint32_t>(info.height, uint32_t(std::numeric_limits<int>::max())));
  try {
    k.validate();
  } catch (const Error& e) {
    throw Error(std::string("CameraInfo: ") + e.what());
  }
  return k;
}

void BagSyncParams::validate() const {
  require(std::isfinite(max_dt) && max_dt > 0 && max_dt <= 10, "max_dt must be in (0, 10] s, got " + std::to_string(max_dt));
}

struct BagFrameSource::Impl {
  struct Held {
    uint64_t stamp = 0;  ///< header stamp, ns
    BagMessage msg;
  };
  std::string path;
  BagSourceOptions o;
  std::unique_ptr<Bag> bag;
  std::string image_type, partner_topic, partner_type;
  std::deque<Held> images, partners;
  bool ended = false;
  uint64_t max_image = 0, max_partner = 0, last_image = 0;
  size_t yielded = 0, unpaired = 0, unused = 0, image_count = 0;
  ImageSize size0;
  std::optional<PinholeIntrinsics> intrinsics;

  [[noreturn]] void fail(const std::string& topic, size_t rank, const std::string& what) const {
    throw FileError(path, "topic " + cleanText(topic) + " message " + std::to_string(rank) + ": " + what);
  }
  /// Runs f; an Error (not a FileError: the bag's own name the bag already) becomes one naming the message.
  template <class F>
  auto at(const BagMessage& m, F f) -> decltype(f()) {
    try {
      return f();
    } catch (const FileError&) {
      throw;
    } catch (const Error& e) {
      fail(m.topic, m.index, e.what());
    }
  }

  /// The first message of one topic, through a bag of its own (the main one keeps its order).
  BagMessage first(const std::string& topic) const {
    std::unique_ptr<Bag> b = openBag(path);
    b->select({topic});
    BagMessage m;
    if (!b->next(m)) throw FileError(path, "topic " + cleanText(topic) + " has no message");
    return m;
  }

  bool readOne() {
    Held h;
    if (!bag->next(h.msg)) {
      ended = true;
      return false;
    }
    h.stamp = at(h.msg, [&] { return headerStampNs(h.msg.data.data(), h.msg.data.size(), h.msg.encoding); });
    if (h.msg.topic == o.image_topic) {
      max_image = std::max(max_image, h.stamp);
      images.push_back(std::move(h));
    } else {
      max_partner = std::max(max_partner, h.stamp);
      partners.push_back(std::move(h));
      // Partners older than the last image by more than max_dt are no image's any more.
      const uint64_t dt = uint64_t(o.sync.max_dt * 1e9);
      while (images.empty() && !partners.empty() && partners.front().stamp + dt < last_image) {
        partners.pop_front();
        ++unused;
      }
      while (partners.size() > 4 * kMaxHeld) {
        partners.pop_front();
        ++unused;
      }
    }
    return true;
  }
};

BagFrameSource::BagFrameSource(const std::string& bag, const BagSourceOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.path = bag;
  m.o = options;
  try {
    m.o.sync.validate();
    m.o.image.validate();
  } catch (const Error& e) {
    throw FileError(bag, e.what());
  }
  if (m.o.image_topic.empty()) throw FileError(bag, "no image topic given");
  if (!m.o.scan_topic.empty() && !m.o.depth_topic.empty())
    throw FileError(bag, "a scan topic and a depth topic given: frames pair an image with one of them");
  const std::string& partner = m.o.scan_topic.empty() ? m.o.depth_topic : m.o.scan_topic;
  if (!partner.empty() && partner == m.o.image_topic)
    throw FileError(bag, "topic " + cleanText(partner) + " given as the image topic and as its partner");
  m.bag = openBag(bag);
  m.image_type = requireTopic(*m.bag, m.o.image_topic, {kImage, kCompressed}, "the image topic");
  m.image_count = m.bag->messageCount(m.o.image_topic);
  if (!m.o.scan_topic.empty()) {
    m.partner_topic = m.o.scan_topic;
    m.partner_type = requireTopic(*m.bag, m.o.scan_topic, {kCloud}, "the scan topic");
  } else if (!m.o.depth_topic.empty()) {
    m.partner_topic = m.o.depth_topic;
    m.partner_type = requireTopic(*m.bag, m.o.depth_topic, {kImage, kCompressed}, "the depth topic");
  }
  // The first image's size, before the first frame.
  {
    const BagMessage f = m.first(m.o.image_topic);
    const cv::Mat img = m.at(f, [&] { return colorImageFromMessage(f, m.image_type, m.o.image); });
    m.size0 = ImageSize{img.cols, img.rows};
  }
  if (!m.o.camera_info_topic.empty()) {
    requireTopic(*m.bag, m.o.camera_info_topic, {kInfo}, "the camera info topic");
    const BagMessage f = m.first(m.o.camera_info_topic);
    m.intrinsics = m.at(f, [&] { return intrinsicsFromCameraInfo(decodeCameraInfo(f.data.data(), f.data.size(), f.encoding)); });
    if (m.intrinsics->width != m.size0.width || m.intrinsics->height != m.size0.height)
      m.fail(m.o.camera_info_topic, 0, "the camera info is for " + std::to_string(m.intrinsics->width) + "x" +
                                           std::to_string(m.intrinsics->height) + " images, topic " +
                                           cleanText(m.o.image_topic) + " has " + sizeText(m.size0) + " ones");
  }
  if (m.o.calibration && (m.o.calibration->width != m.size0.width || m.o.calibration->height != m.size0.height))
    throw FileError(bag, "the calibration is for " + std::to_string(m.o.calibration->width) + "x" +
                             std::to_string(m.o.calibration->height) + " images, topic " + cleanText(m.o.image_topic) +
                             " has " + sizeText(m.size0) + " ones");
  std::vector<std::string> topics = {m.o.image_topic};
  if (!m.partner_topic.empty()) topics.push_back(m.partner_topic);
  m.bag->select(topics);
}

BagFrameSource::~BagFrameSource() = default;

bool BagFrameSource::next(Frame& frame, const FrameParts& parts) {
  Impl& m = *impl_;
  const uint64_t dt = uint64_t(m.o.sync.max_dt * 1e9);
  const bool paired = !m.partner_topic.empty();
  for (;;) {
    if (m.o.max_frames && m.yielded >= m.o.max_frames) return false;
    while (m.images.empty() && !m.ended) m.readOne();
    if (m.images.empty()) return false;
    const uint64_t I = m.images.front().stamp;
    std::optional<size_t> take;
    if (paired) {
      // Read on until every partner that could be this image's (stamp <= I + max_dt), and every
      // image that could be nearer to one of them (<= I + 2 max_dt), has been read.
      while (!m.ended && m.images.size() < kMaxHeld && !(m.max_image > I + 2 * dt && m.max_partner > I + dt)) m.readOne();
      while (!m.partners.empty() && m.partners.front().stamp + dt < I) {
        m.partners.pop_front();
        ++m.unused;
      }
      uint64_t best = std::numeric_limits<uint64_t>::max();
      for (size_t k = 0; k < m.partners.size(); ++k) {
        const uint64_t P = m.partners[k].stamp;
        const uint64_t d = P > I ? P - I : I - P;
        if (d > dt || d >= best) continue;
        bool later_nearer = false;  // a later image nearer to this partner takes it
        for (size_t j = 1; j < m.images.size() && !later_nearer; ++j) {
          const uint64_t J = m.images[j].stamp;
          later_nearer = (P > J ? P - J : J - P) < d;
        }
        if (later_nearer) continue;
        best = d;
        take = k;
      }
    }
    Impl::Held img = std::move(m.images.front());
    m.images.pop_front();
    m.last_image = std::max(m.last_image, img.stamp);
    Impl::Held partner;
    if (take) {
      partner = std::move(m.partners[*take]);
      m.partners.erase(m.partners.begin() + std::ptrdiff_t(*take));
    } else if (paired) {
      ++m.unpaired;
      if (m.o.require_partner) continue;
    }
    frame = Frame{};
    frame.index = m.yielded;
    frame.stamp = double(img.stamp) * 1e-9;
    frame.name = rank6(img.msg.index);
    frame.image_path = m.path;
    if (parts.image) {
      frame.image = m.at(img.msg, [&] { return colorImageFromMessage(img.msg, m.image_type, m.o.image); });
      if (frame.image.cols != m.size0.width || frame.image.rows != m.size0.height)
        m.fail(img.msg.topic, img.msg.index, "the image is " + std::to_string(frame.image.cols) + "x" +
                                                 std::to_string(frame.image.rows) + ", the topic's first " + sizeText(m.size0));
    }
    if (take && !m.o.scan_topic.empty()) {
      frame.scan_path = m.path;
      if (parts.scan) {
        frame.scan = m.at(partner.msg, [&] { return decodePointCloud2(partner.msg.data.data(), partner.msg.data.size(), nullptr, partner.msg.encoding); });
        if (frame.scan->points.empty()) m.fail(partner.msg.topic, partner.msg.index, "the scan has no point");
      }
    }
    if (take && !m.o.depth_topic.empty()) {
      frame.depth_path = m.path;
      if (parts.depth) {
        frame.depth = m.at(partner.msg, [&] { return depthImageFromMessage(partner.msg, m.partner_type, m.o.depth_scale, m.o.image); });
        if (frame.depth.cols != m.size0.width || frame.depth.rows != m.size0.height)
          m.fail(partner.msg.topic, partner.msg.index, "the depth image is " + std::to_string(frame.depth.cols) + "x" +
                                                           std::to_string(frame.depth.rows) + ", the colour images " + sizeText(m.size0));
      }
    }
    frame.calibration = m.o.calibration;
    frame.intrinsics = m.intrinsics;
    ++m.yielded;
    return true;
  }
}

size_t BagFrameSource::size() const {
  const Impl& m = *impl_;
  return m.o.max_frames ? std::min(m.o.max_frames, m.image_count) : m.image_count;
}
std::string BagFrameSource::where() const { return impl_->path; }
std::optional<ImageSize> BagFrameSource::imageSize() const { return impl_->size0; }
std::optional<CameraModel> BagFrameSource::calibration() const { return impl_->o.calibration; }
std::optional<PinholeIntrinsics> BagFrameSource::intrinsics() const { return impl_->intrinsics; }
size_t BagFrameSource::unpaired() const { return impl_->unpaired; }
size_t BagFrameSource::unusedPartners() const { return impl_->unused + impl_->partners.size(); }
const BagSummary& BagFrameSource::summary() const { return impl_->bag->summary(); }

}  // namespace terramap::io
