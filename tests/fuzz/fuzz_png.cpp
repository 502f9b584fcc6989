// libFuzzer harness: PNG images through terramap::io::readColorImage, readGrayImage and
// readDepthImage (the readers sniff the format; the file is named .png).
#include "fuzz_util.hpp"
#include "terramap/io/image.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace terramap;
  const std::string path = fuzz::writeInput(data, size, ".png");
  bool any = false;
  any |= fuzz::run(
             [&] {
               const cv::Mat m = io::readColorImage(path);
               fuzz::expect(!m.empty() && m.type() == CV_8UC3, "readColorImage did not return CV_8UC3");
             },
             false) == fuzz::Outcome::kAccepted;
  any |= fuzz::run(
             [&] {
               const cv::Mat m = io::readGrayImage(path);
               fuzz::expect(!m.empty() && m.type() == CV_8UC1, "readGrayImage did not return CV_8UC1");
             },
             false) == fuzz::Outcome::kAccepted;
  any |= fuzz::run(
             [&] {
               const cv::Mat m = io::readDepthImage(path);
               fuzz::expect(!m.empty() && m.type() == CV_16UC1, "readDepthImage did not return CV_16UC1");
             },
             false) == fuzz::Outcome::kAccepted;
  fuzz::record(any);
  return 0;
}
