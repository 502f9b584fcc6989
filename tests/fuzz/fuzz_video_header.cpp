// libFuzzer harness: video container headers (RIFF AVI, ISO base media MP4 / MOV) through
// terramap::io::readVideoHeader, which observe --video calls before FFmpeg opens the file.
#include "fuzz_util.hpp"
#include "terramap/io/video_header.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace terramap;
  // Half the inputs as .avi, half as .mp4: the reader goes by content, the name only varies.
  const std::string path = fuzz::writeInput(data, size, fuzz::pick(data, size, 2) ? ".avi" : ".mp4");
  fuzz::run([&] {
    const io::VideoHeader h = io::readVideoHeader(path);
    fuzz::expect(h.width >= 0 && h.height >= 0, "a negative declared frame size");
    fuzz::expect(h.container.empty() ? h.width == 0 && h.height == 0 && h.frames == 0 : true,
                 "a size declared by an unrecognised container");
  });
  return 0;
}
