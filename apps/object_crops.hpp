#pragma once
// The crop folders of object-train and object-eval (Yi, Song & Cho 2014 sec. 3.2): each class's
// folder walked once, recursively, its crops grouped by the folder holding them; and the crops
// read with their size checked on the file's header first.
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace terramap::app {

/// Crop sizes accepted (checked on each file's header, before it is decoded): each side at least
/// kMinCropSide pixels (the smallest feature frame, ObjectFeatureParams), at most kMaxCropPixels
/// pixels in all (a 4K video frame is 8.3 Mpx).
inline constexpr int kMinCropSide = 8;
inline constexpr uint64_t kMaxCropPixels = 16'000'000;

/// One source folder of a class: its files in natural name order.
struct SourceFolder {
  std::string name;  ///< "<class>/<path below the class folder>" ("<class>" for the folder itself)
  std::vector<std::string> files;
};

/// A class folder of the command line.
struct ClassFolder {
  std::string flag;  ///< "person", "vehicle", "other"
  int cls = 0;       ///< ObjectClass
  std::string dir;
};

/// The crops (.png, .jpg, .jpeg, any case) below each class folder, recursively, by the folder
/// holding them; result[i] belongs to classes[i]. Links to folders are followed, each folder
/// (device, inode) walked once and a file reached twice counted once. FileError naming the path
/// on: a class folder that is missing or not a folder; a link to a folder above it (a loop:
/// "a -> .", "up -> .."); a folder or crop reached from two classes (the same folder given twice,
/// under another spelling or through a link, or one class folder inside another); an entry named
/// like a crop that is not a regular file (a FIFO, a folder, a device, a broken link); a class
/// folder without crops. Honours interrupts (SIGINT / SIGTERM) at every entry.
std::vector<std::vector<SourceFolder>> listClassCrops(const std::vector<ClassFolder>& classes);

/// A crop as CV_8UC3 BGR: its size read from the header first and refused ("crop is 1x1, smaller
/// than the minimum of 8 pixels a side" / "crop is 10000x10000 (100 Mpx), more than the crop limit
/// of 16 Mpx") before anything is decoded. FileError naming the file.
cv::Mat readCrop(const std::string& path);

}  // namespace terramap::app
