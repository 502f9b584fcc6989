// drawLinePlot (lib/vision line_plot.hpp): a markers-only series (PlotSeries::line false) draws its
// points and no line between them; bad series are refused.
#include "terramap/vision/line_plot.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "terramap/core/error.hpp"

namespace terramap {
namespace {

/// Pixels of `im` that are not white.
int inked(const cv::Mat& im) {
  int n = 0;
  for (int y = 0; y < im.rows; ++y)
    for (int x = 0; x < im.cols; ++x) n += im.at<cv::Vec3b>(y, x) != cv::Vec3b(255, 255, 255);
  return n;
}

TEST(LinePlot, MarkersOnlySeries) {
  LinePlotParams p;
  p.ymin = 0;
  p.ymax = 1;
  const PlotSeries curve{"curve", {0, 10}, {0.9, 0.9}, {}};
  PlotSeries events{"events", {0, 10}, {0.1, 0.1}, {}};
  const cv::Mat with_line = drawLinePlot({curve, events}, p);
  events.line = false;
  const cv::Mat markers = drawLinePlot({curve, events}, p);
  EXPECT_EQ(with_line.size(), cv::Size(800, 560));
  // The same picture but for the events' line (across the plot) and its legend stroke.
  EXPECT_GT(inked(with_line) - inked(markers), 500);
  // The middle of the events' row (x 4.5, y 0.1; off the grid) is inked only with the line. The plot area spans
  // x 80..780 (x -0.4..10.4) and y 45..495 (y 1..0).
  const int u = int(std::lround(80 + (4.5 + 0.4) / 10.8 * 700)), v = int(std::lround(45 + 0.9 * 450));
  EXPECT_NE(with_line.at<cv::Vec3b>(v, u), cv::Vec3b(255, 255, 255));
  EXPECT_EQ(markers.at<cv::Vec3b>(v, u), cv::Vec3b(255, 255, 255));
  EXPECT_THROW(drawLinePlot({PlotSeries{"bad", {0, 1}, {0.5}, {}}}, p), Error);
  EXPECT_THROW(drawLinePlot({PlotSeries{"empty", {std::nan("")}, {0.5}, {}}}, p), Error);
}

}  // namespace
}  // namespace terramap
