// libFuzzer harness: one message decoded as a sensor_msgs type terramap reads, in ROS 1
// serialization or CDR. The input's first byte chooses: bit 0 the encoding (CDR when set), bits
// 1-2 the type (PointCloud2, Image, CompressedImage, CameraInfo), bit 3 for an image whether it is
// turned into a depth image instead of a colour one, as the bag frame source turns them
// (terramap::io::colorImageFromMessage, depthImageFromMessage; a pixel limit keeps a declared
// size from allocating much). The rest is the message.
#include "fuzz_util.hpp"
#include "terramap/io/bag_frames.hpp"
#include "terramap/io/ros_messages.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace terramap;
  if (size == 0) return 0;
  const uint8_t sel = data[0];
  io::BagMessage m;
  m.data.assign(data + 1, data + size);
  m.encoding = (sel & 1) ? io::MessageEncoding::Cdr : io::MessageEncoding::Ros1;
  const uint8_t* d = m.data.data();
  const size_t n = m.data.size();
  io::ImageReadOptions small;
  small.max_pixels = 1 << 16;
  const bool depth = (sel & 8) != 0;
  fuzz::run([&] {
    io::headerStampNs(d, n, m.encoding);
    switch ((sel >> 1) & 3) {
      case 0: {
        io::PointCloud2Info info;
        std::vector<uint8_t> points;
        const Scan scan = io::decodePointCloud2(d, n, &info, m.encoding, &points);
        fuzz::expect(scan.size() == size_t(info.width) * info.height, "a point count other than width x height");
        fuzz::expect(points.size() == size_t(info.point_step) * scan.size(), "point data of another size");
        break;
      }
      case 1:
      case 2: {
        const char* type = ((sel >> 1) & 3) == 1 ? "sensor_msgs/Image" : "sensor_msgs/CompressedImage";
        if (depth) {
          const cv::Mat z = io::depthImageFromMessage(m, type, 1000, small);
          fuzz::expect(z.type() == CV_32FC1 && !z.empty(), "a depth image that is not float metres");
        } else {
          const cv::Mat c = io::colorImageFromMessage(m, type, small);
          fuzz::expect(c.type() == CV_8UC3 && !c.empty(), "a colour image that is not 8-bit BGR");
        }
        break;
      }
      default: {
        const io::CameraInfoMessage c = io::decodeCameraInfo(d, n, m.encoding);
        fuzz::expect(c.D.size() <= 64, "more distortion terms than the limit");
      }
    }
  });
  return 0;
}
