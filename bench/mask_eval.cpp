// terramap_mask_eval: hand-drawn truth masks and their scores (issue 9, the PETS 2009 check).
//
//   terramap_mask_eval draw POLYGONS OUT.png [--size WxH] [--overlay IMAGE OVERLAY.png]
//     Rasterises a polygon file (one polygon a line: "<value> <name> x,y x,y ...", '#' comments;
//     filled in order with cv::fillPoly, boundary included; uncovered pixels are 0) into an 8-bit
//     PNG of WxH (768x576). --overlay also writes IMAGE with the pixels of value 1 tinted red and
//     every polygon's outline (value 1 yellow, value 0 cyan) with its name, for review.
//   terramap_mask_eval compare PREDICTION TRUTH [--paved]
//     Compares two 8-bit label PNGs of one size pixel by pixel. --paved: binary, non-zero means
//     paved in both (a terrain map's 1 sidewalk and 2 road are paved, 0 background is not; a truth
//     of 0/1 or 0/255). Without --paved the labels must be equal. Prints one line:
//     "pixels N error_rate E precision P recall R iou I" (precision, recall and IoU of the
//     non-zero class; "nan" when undefined).
//
// Exit 0 on success, 1 on bad input (one line "terramap_mask_eval: FILE: problem"), 2 on bad usage.
// Not part of the terramap executable: OpenCV core/imgproc/imgcodecs only.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace {

struct Polygon {
  int value = 0;
  std::string name;
  std::vector<cv::Point> points;
};

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

int usage() {
  std::fprintf(stderr,
               "usage: terramap_mask_eval draw POLYGONS OUT.png [--size WxH] [--overlay IMAGE OVERLAY.png]\n"
               "       terramap_mask_eval compare PREDICTION TRUTH [--paved]\n");
  return 2;
}

int parseInt(const std::string& s, const std::string& what) {
  size_t used = 0;
  int v = 0;
  try {
    v = std::stoi(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != s.size()) throw InputError(what + ": not an integer: '" + s + "'");
  return v;
}

std::vector<Polygon> readPolygons(const std::string& path, cv::Size size) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open");
  std::vector<Polygon> polys;
  std::string line;
  for (int lineno = 1; std::getline(in, line); ++lineno) {
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream ls(line);
    std::string value;
    if (!(ls >> value)) continue;
    const std::string where = path + ": line " + std::to_string(lineno);
    Polygon p;
    p.value = parseInt(value, where);
    if (p.value < 0 || p.value > 255) throw InputError(where + ": value must be 0..255");
    if (!(ls >> p.name)) throw InputError(where + ": missing polygon name");
    std::string xy;
    while (ls >> xy) {
      const size_t comma = xy.find(',');
      if (comma == std::string::npos) throw InputError(where + ": vertex is not x,y: '" + xy + "'");
      const cv::Point q(parseInt(xy.substr(0, comma), where), parseInt(xy.substr(comma + 1), where));
      if (q.x < 0 || q.y < 0 || q.x >= size.width || q.y >= size.height)
        throw InputError(where + ": vertex " + xy + " outside the " + std::to_string(size.width) + "x" +
                         std::to_string(size.height) + " image");
      p.points.push_back(q);
    }
    if (p.points.size() < 3) throw InputError(where + ": a polygon needs at least 3 vertices");
    polys.push_back(std::move(p));
  }
  if (polys.empty()) throw InputError(path + ": no polygons");
  return polys;
}

void writePng(const std::string& path, const cv::Mat& m) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, m);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) throw InputError(path + ": cannot write PNG");
}

cv::Mat readGray(const std::string& path) {
  cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (m.empty()) throw InputError(path + ": cannot read image");
  if (m.type() != CV_8UC1) throw InputError(path + ": not an 8-bit single-channel label image");
  return m;
}

int draw(const std::vector<std::string>& args) {
  if (args.size() < 2) return usage();
  cv::Size size(768, 576);
  std::string overlay_in, overlay_out;
  for (size_t i = 2; i < args.size(); ++i) {
    if (args[i] == "--size" && i + 1 < args.size()) {
      const std::string s = args[++i];
      const size_t x = s.find('x');
      if (x == std::string::npos) return usage();
      size = cv::Size(parseInt(s.substr(0, x), "--size"), parseInt(s.substr(x + 1), "--size"));
      if (size.width <= 0 || size.height <= 0) throw InputError("--size: must be positive");
    } else if (args[i] == "--overlay" && i + 2 < args.size()) {
      overlay_in = args[++i];
      overlay_out = args[++i];
    } else {
      return usage();
    }
  }
  const std::vector<Polygon> polys = readPolygons(args[0], size);
  cv::Mat mask = cv::Mat::zeros(size, CV_8UC1);
  for (const Polygon& p : polys) cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{p.points}, cv::Scalar(p.value));
  if (!overlay_in.empty()) {
    cv::Mat im = cv::imread(overlay_in, cv::IMREAD_COLOR);
    if (im.empty()) throw InputError(overlay_in + ": cannot read image");
    if (im.size() != size) throw InputError(overlay_in + ": size differs from --size");
    cv::Mat tint = im.clone();
    tint.setTo(cv::Scalar(0, 0, 255), mask == 1);
    cv::addWeighted(im, 0.6, tint, 0.4, 0.0, im);
    for (const Polygon& p : polys) {
      const cv::Scalar colour = p.value == 1 ? cv::Scalar(0, 255, 255) : cv::Scalar(255, 255, 0);
      cv::polylines(im, std::vector<std::vector<cv::Point>>{p.points}, true, colour, 1, cv::LINE_8);
      cv::putText(im, p.name, p.points[p.points.size() / 2] + cv::Point(3, -3), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                  colour, 1, cv::LINE_AA);
    }
    writePng(overlay_out, im);
  }
  writePng(args[1], mask);
  std::printf("%s: %d polygons, %dx%d, %d pixels non-zero (%.2f %%)\n", args[1].c_str(), int(polys.size()),
              size.width, size.height, cv::countNonZero(mask), 100.0 * cv::countNonZero(mask) / double(size.area()));
  return 0;
}

int compare(const std::vector<std::string>& args) {
  if (args.size() < 2 || args.size() > 3) return usage();
  bool paved = false;
  if (args.size() == 3) {
    if (args[2] != "--paved") return usage();
    paved = true;
  }
  const cv::Mat pred = readGray(args[0]);
  const cv::Mat truth = readGray(args[1]);
  if (pred.size() != truth.size())
    throw InputError(args[1] + ": size " + std::to_string(truth.cols) + "x" + std::to_string(truth.rows) +
                     " differs from " + args[0] + " (" + std::to_string(pred.cols) + "x" +
                     std::to_string(pred.rows) + ")");
  long tp = 0, fp = 0, fn = 0, wrong = 0;
  for (int y = 0; y < pred.rows; ++y) {
    const uchar* p = pred.ptr<uchar>(y);
    const uchar* t = truth.ptr<uchar>(y);
    for (int x = 0; x < pred.cols; ++x) {
      const bool pp = p[x] != 0, tt = t[x] != 0;
      tp += pp && tt;
      fp += pp && !tt;
      fn += !pp && tt;
      wrong += paved ? pp != tt : p[x] != t[x];
    }
  }
  const double n = double(pred.total());
  const double nan = std::nan("");
  const double precision = tp + fp ? double(tp) / double(tp + fp) : nan;
  const double recall = tp + fn ? double(tp) / double(tp + fn) : nan;
  const double iou = tp + fp + fn ? double(tp) / double(tp + fp + fn) : nan;
  std::printf("pixels %ld error_rate %.4f precision %.4f recall %.4f iou %.4f\n", long(n), double(wrong) / n,
              precision, recall, iou);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage();
  const std::string cmd = argv[1];
  const std::vector<std::string> args(argv + 2, argv + argc);
  try {
    if (cmd == "draw") return draw(args);
    if (cmd == "compare") return compare(args);
  } catch (const InputError& e) {
    std::fprintf(stderr, "terramap_mask_eval: %s\n", e.what());
    return 1;
  }
  return usage();
}
