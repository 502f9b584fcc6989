// libFuzzer harness: the TUM RGB-D lists rgb.txt and depth.txt ("timestamp filename" lines, '#'
// comments) through terramap::io::openRgbdSequence, which reads both and associates them in time.
// The input is split at its first line "=====": rgb.txt before it, depth.txt after it (all of it
// is rgb.txt, and depth.txt is a copy, when there is no such line). The folder holds rgb/1.png ..
// rgb/3.png and depth/1.png .. depth/3.png (empty files: the index is checked, no image is read),
// so listed names can exist.
#include <filesystem>
#include <fstream>
#include <string>

#include "fuzz_util.hpp"
#include "terramap/io/rgbd_sequence.hpp"

namespace {

const std::string& sequenceDir() {
  static const std::string dir = [] {
    const std::string d = terramap::fuzz::workDir() + "/tum";
    std::error_code ec;
    for (const char* sub : {"rgb", "depth"}) {
      std::filesystem::create_directories(d + "/" + sub, ec);
      for (int k = 1; k <= 3; ++k) std::ofstream(d + "/" + sub + "/" + std::to_string(k) + ".png");
    }
    return d;
  }();
  return dir;
}

void writeFile(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << text;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace terramap;
  const std::string& dir = sequenceDir();
  const std::string text(reinterpret_cast<const char*>(data), size);
  const size_t cut = text.find("\n=====\n");
  const std::string rgb = cut == std::string::npos ? text : text.substr(0, cut + 1);
  const std::string depth = cut == std::string::npos ? text : text.substr(cut + 7);
  writeFile(dir + "/rgb.txt", rgb);
  writeFile(dir + "/depth.txt", depth);
  fuzz::run([&] {
    const io::RgbdSequence seq = io::openRgbdSequence(dir);
    fuzz::expect(!seq.frames.empty(), "openRgbdSequence returned no frame");
    for (size_t k = 1; k < seq.frames.size(); ++k)
      fuzz::expect(seq.frames[k].stamp > seq.frames[k - 1].stamp, "frames not in time order");
  });
  return 0;
}
