// Bag reading speed and memory (issue 25): every message of one topic of a bag read in time order
// through io::openBag (each chunk decompressed once), repeated from the page cache; prints the
// median and best rate in MB/s of the bag file and of the message bytes, the chunks decompressed,
// and the process's peak RSS. With --decode, every message is also decoded as a PointCloud2.
//
// usage: bench_bag BAG TOPIC [--reps N] [--decode]
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "terramap/core/error.hpp"
#include "terramap/io/bag.hpp"
#include "terramap/io/ros_messages.hpp"

namespace {

uint64_t fileBytes(const std::string& p) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(p)) return fs::file_size(p);
  uint64_t n = 0;
  for (const auto& e : fs::directory_iterator(p))
    if (e.is_regular_file()) n += e.file_size();
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace terramap;
  if (argc < 3) {
    std::fprintf(stderr, "usage: bench_bag BAG TOPIC [--reps N] [--decode]\n");
    return 2;
  }
  const std::string path = argv[1], topic = argv[2];
  int reps = 5;
  bool decode = false;
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--reps" && i + 1 < argc) reps = std::max(1, std::atoi(argv[++i]));
    else if (a == "--decode") decode = true;
    else {
      std::fprintf(stderr, "bench_bag: unknown argument '%s'\n", a.c_str());
      return 2;
    }
  }
  try {
    const uint64_t file = fileBytes(path);
    std::vector<double> s;
    uint64_t payload = 0, messages = 0, points = 0;
    size_t chunks = 0;
    std::string format, compression;
    for (int r = 0; r < reps; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      std::unique_ptr<io::Bag> bag = io::openBag(path);
      bag->select({topic});
      io::BagMessage m;
      payload = messages = points = 0;
      while (bag->next(m)) {
        payload += m.data.size();
        ++messages;
        if (decode) points += io::decodePointCloud2(m.data.data(), m.data.size(), nullptr, m.encoding).size();
      }
      s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      chunks = bag->chunksDecompressed();
      const io::BagSummary& sum = bag->summary();
      format = sum.format;
      compression = sum.chunks_lz4 ? "lz4" : sum.chunks_bz2 ? "bz2" : sum.chunks_zstd ? "zstd" : "none";
    }
    std::vector<double> sorted = s;
    std::sort(sorted.begin(), sorted.end());
    const double med = sorted[sorted.size() / 2], best = sorted.front();
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    std::printf("bag: %s (%s, chunks %s): %llu messages of %s, %.1f MB of messages in %.1f MB; %zu chunks decompressed a "
                "pass; median %.3f s (best %.3f s) of %d passes: %.0f MB/s of the file, %.0f MB/s of messages%s%s; peak RSS %.1f MB\n",
                path.c_str(), format.c_str(), compression.c_str(), static_cast<unsigned long long>(messages), topic.c_str(),
                double(payload) / 1e6, double(file) / 1e6, chunks, med, best, reps, double(file) / 1e6 / med,
                double(payload) / 1e6 / med, decode ? ", PointCloud2 decoded: " : "",
                decode ? (std::to_string(points / 1000000) + " M points").c_str() : "", double(ru.ru_maxrss) / 1024.0);
  } catch (const Error& e) {
    std::fprintf(stderr, "bench_bag: %s\n", e.what());
    return 1;
  }
  return 0;
}
