#include "terramap/io/frame_source.hpp"

#include <filesystem>
#include <vector>

#include "terramap/core/error.hpp"
#include "terramap/core/error_context.hpp"
#include "terramap/io/io.hpp"
#include "terramap/io/rgbd_frames.hpp"

namespace terramap::io {

namespace {

namespace fs = std::filesystem;

std::string sizeOf(const cv::Mat& m) { return std::to_string(m.cols) + "x" + std::to_string(m.rows); }

class ImageFolderSource : public FrameSource {
 public:
  ImageFolderSource(const std::string& dir, const ImageReadOptions& options) : dir_(dir), options_(options) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw FileError(dir, "not a folder of frames");
    // io::listFiles reports a FIFO, folder, device or broken link named like a frame.
    for (const std::string& name : listFiles(dir, {".png", ".jpg", ".jpeg"})) files_.push_back((fs::path(dir) / name).string());
    if (files_.empty()) throw FileError(dir, "no frame images (.png, .jpg, .jpeg)");
  }
  bool next(Frame& frame, const FrameParts& parts) override {
    if (k_ >= files_.size()) return false;
    const std::string& f = files_[k_];
    frame = Frame{};
    frame.index = k_;
    frame.stamp = double(k_);
    frame.name = fs::path(f).stem().string();
    frame.image_path = f;
    // The size from the header first: a small file declaring a huge image is refused before
    // anything is decoded.
    const ImageSize s = readImageSize(f, options_);
    if (k_ > 0 && s != first_)
      throw FileError(f, "frame " + std::to_string(k_) + " is " + sizeText(s) + ", frame 0 is " + sizeText(first_));
    if (k_ == 0) first_ = s;
    if (parts.image) frame.image = readColorImage(f, options_);
    ++k_;
    return true;
  }
  size_t size() const override { return files_.size(); }
  std::string where() const override { return dir_; }

 private:
  std::string dir_;
  ImageReadOptions options_;
  std::vector<std::string> files_;
  size_t k_ = 0;
  ImageSize first_;
};

class CameraSequenceSource : public FrameSource {
 public:
  explicit CameraSequenceSource(const CameraSequence& seq) : seq_(seq) {
    const CameraSequenceFrame& f0 = seq_.frames.front();
    // Sizes from the images' headers before any is decoded: frame 0's against its calibration
    // (a YAML one names its image size), every later frame's against frame 0's.
    size0_ = withContext(f0.image, "frame " + f0.name + ": ", [&] { return readImageSize(f0.image); });
    cameras_.push_back(readFrameCalibration(seq_, 0, size0_.width, size0_.height));
    // KITTI object folders (calib/NNNNNN.txt a frame): every frame's calibration is read and
    // checked here, before the first frame.
    if (seq_.calibration == SequenceCalibration::kKittiFrames)
      for (size_t i = 1; i < seq_.frames.size(); ++i)
        cameras_.push_back(readFrameCalibration(seq_, i, size0_.width, size0_.height));
  }
  bool next(Frame& frame, const FrameParts& parts) override {
    if (k_ >= seq_.frames.size()) return false;
    const CameraSequenceFrame& f = seq_.frames[k_];
    const std::string context = "frame " + f.name + ": ";
    frame = Frame{};
    frame.index = k_;
    frame.stamp = double(k_);
    frame.name = f.name;
    frame.image_path = f.image;
    frame.scan_path = f.scan;
    frame.truth_path = f.truth;
    frame.calibration = cameras_[cameras_.size() == 1 ? 0 : k_];
    const std::string same = " (all images of a sequence have one size)";
    const std::string& name0 = seq_.frames.front().name;
    if (k_ > 0) {
      const ImageSize si = withContext(f.image, context, [&] { return readImageSize(f.image); });
      if (si != size0_)
        throw FileError(f.image, "frame " + f.name + " is " + sizeText(si) + ", frame " + name0 + " is " + sizeText(size0_) + same);
    }
    if (parts.image) {
      frame.image = withContext(f.image, context, [&] { return readColorImage(f.image); });
      if (frame.image.cols != size0_.width || frame.image.rows != size0_.height)
        throw FileError(f.image, "frame " + f.name + " is " + sizeOf(frame.image) + ", frame " + name0 + " is " +
                                     sizeText(size0_) + same);
    }
    if (parts.scan && !f.scan.empty())
      frame.scan = withContext(f.scan, context, [&] {
        Scan s = readScan(f.scan);
        if (s.empty()) throw FileError(f.scan, "scan has no points");
        return s;
      });
    ++k_;
    return true;
  }
  size_t size() const override { return seq_.frames.size(); }
  std::string where() const override { return seq_.dir; }
  std::optional<ImageSize> imageSize() const override { return size0_; }
  std::optional<CameraModel> calibration() const override { return cameras_.front(); }

 private:
  CameraSequence seq_;
  ImageSize size0_;
  std::vector<CameraModel> cameras_;  // one shared, or one a frame
  size_t k_ = 0;
};

class RgbdSource : public FrameSource {
 public:
  RgbdSource(const RgbdSequence& seq, int width, int height) : seq_(seq), width_(width), height_(height) {}
  bool next(Frame& frame, const FrameParts& parts) override {
    if (k_ >= seq_.frames.size()) return false;
    const RgbdFrameFiles& f = seq_.frames[k_];
    frame = Frame{};
    frame.index = k_;
    frame.stamp = f.stamp;
    frame.name = std::to_string(f.index);
    frame.image_path = f.color;
    frame.depth_path = f.depth;
    frame.intrinsics = seq_.intrinsics;
    if (parts.image || parts.depth) {
      RgbdImages im = readRgbdFrame(seq_, k_, width_, height_);
      if (k_ == 0) width_ = im.color.cols, height_ = im.color.rows;  // every later frame: frame 0's size
      if (parts.image) frame.image = im.color;
      if (parts.depth) frame.depth = im.depth;
    }
    ++k_;
    return true;
  }
  size_t size() const override { return seq_.frames.size(); }
  std::string where() const override { return seq_.dir; }

 private:
  RgbdSequence seq_;
  int width_, height_;
  size_t k_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> openImageFolderSource(const std::string& dir, const ImageReadOptions& options) {
  return std::make_unique<ImageFolderSource>(dir, options);
}

std::unique_ptr<FrameSource> openCameraSequenceSource(const CameraSequence& seq) {
  require(!seq.frames.empty(), "camera sequence source: the sequence has no frame");
  return std::make_unique<CameraSequenceSource>(seq);
}

std::unique_ptr<FrameSource> openRgbdSource(const RgbdSequence& seq, int width, int height) {
  require(!seq.frames.empty(), "rgbd source: the sequence has no frame");
  return std::make_unique<RgbdSource>(seq, width, height);
}

}  // namespace terramap::io
