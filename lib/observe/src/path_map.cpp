// Yi, Song & Cho 2014 §3.3, Algorithm 2 (path extraction): objects observed at least M times are
// movers (lines 2-3; fewer is noise, lines 15-16); their accumulated vote l says human (l > 0,
// sidewalk map, lines 7-10) or vehicle (l < 0, road map, lines 11-14); lines join consecutive
// path points (bottom centres, line 5); the non-zero map pixels are the path data (lines 18-21).
#include "terramap/observe/path_map.hpp"
#include "terramap/observe/observe_settings.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "terramap/core/error.hpp"

namespace terramap {

namespace {

cv::Point toPixel(const cv::Point2f& p) { return cv::Point(int(std::lround(p.x)), int(std::lround(p.y))); }

void drawPath(cv::Mat& map, const std::vector<cv::Point2f>& path, int thickness) {
  if (path.size() == 1) {
    cv::circle(map, toPixel(path[0]), std::max(0, thickness / 2), cv::Scalar(255), cv::FILLED);
    return;
  }
  for (size_t k = 0; k + 1 < path.size(); ++k)
    cv::line(map, toPixel(path[k]), toPixel(path[k + 1]), cv::Scalar(255), thickness, cv::LINE_8);
}

/// The diagonal of the bounding box of the non-zero pixels over the image diagonal (both between
/// pixel centres, so a line corner to corner spans 1).
double span(const cv::Mat& map, size_t pixels) {
  if (pixels == 0) return 0;
  std::vector<cv::Point> nz;
  cv::findNonZero(map, nz);
  const cv::Rect bb = cv::boundingRect(nz);
  const double diag = std::hypot(double(map.cols - 1), double(map.rows - 1));
  if (diag <= 0) return 1;
  return std::hypot(double(bb.width - 1), double(bb.height - 1)) / diag;
}

}  // namespace

const Settings<PathParams>& pathSettings() {
  using P = PathParams;
  static const Settings<P> t = [] {
    const auto& d = pathSettingInfo();
    Settings<P> v = {
        setting::bound<P>(d, "min_observations", [](auto& p) -> auto& { return p.min_observations; }),
        setting::bound<P>(d, "line_thickness", [](auto& p) -> auto& { return p.line_thickness; }),
        setting::bound<P>(d, "min_span", [](auto& p) -> auto& { return p.min_span; }),
        setting::bound<P>(d, "min_vote_share", [](auto& p) -> auto& { return p.min_vote_share; }),
    };
    require(v.size() == d.size(), "pathSettings: a described setting has no field");
    return v;
  }();
  return t;
}

void PathParams::validate() const {
  checkSettings(pathSettings(), *this);  // each setting's range, from its description
}

PathMaps extractPaths(const std::vector<TrackedObject>& objects, cv::Size size, const PathParams& params) {
  params.validate();
  require(size.width > 0 && size.height > 0, "paths: empty map size");
  PathMaps m;
  m.sidewalk = cv::Mat::zeros(size, CV_8UC1);
  m.road = cv::Mat::zeros(size, CV_8UC1);
  for (const TrackedObject& o : objects) {
    // Lines 2-3, 15-16: fewer than M observations is noise.
    if (o.observations < params.min_observations || o.path.empty()) {
      ++m.noise;
      continue;
    }
    const double share = std::abs(o.vote) / double(std::max(1, o.observations));
    if (o.vote == 0 || share < params.min_vote_share) {
      ++m.undecided;
    } else if (o.vote > 0) {  // lines 7-10: a human walks on the sidewalk
      ++m.humans;
      drawPath(m.sidewalk, o.path, params.line_thickness);
    } else {  // lines 11-14: a vehicle drives on the road
      ++m.vehicles;
      drawPath(m.road, o.path, params.line_thickness);
    }
  }
  // Lines 18-21: the non-zero pixels are P_S and P_R.
  m.sidewalk_pixels = size_t(cv::countNonZero(m.sidewalk));
  m.road_pixels = size_t(cv::countNonZero(m.road));
  m.sidewalk_span = span(m.sidewalk, m.sidewalk_pixels);
  m.road_span = span(m.road, m.road_pixels);
  return m;
}

cv::Mat drawPathMaps(const cv::Mat& bgr8, const PathMaps& maps) {
  require(!bgr8.empty() && bgr8.type() == CV_8UC3, "paths: the picture needs an 8-bit BGR image");
  require(maps.sidewalk.size() == bgr8.size() && maps.road.size() == bgr8.size(),
          "paths: the path maps and the image differ in size");
  cv::Mat out = bgr8.clone();
  out.setTo(cv::Scalar(255, 0, 0), maps.sidewalk);
  out.setTo(cv::Scalar(0, 255, 0), maps.road);
  return out;
}

}  // namespace terramap
