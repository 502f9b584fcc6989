// libFuzzer harness: sensor_msgs/PointCloud2 messages (ROS 1 serialization) through
// terramap::io::decodePointCloud2, the decoder of the scans in bags.
#include "fuzz_util.hpp"
#include "terramap/io/ros_messages.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace terramap;
  fuzz::run([&] {
    io::PointCloud2Info info;
    const Scan scan = io::decodePointCloud2(data, size, &info);
    fuzz::expect(scan.size() == size_t(info.width) * info.height, "a point count other than width x height");
  });
  return 0;
}
