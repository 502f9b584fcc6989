#pragma once
// A line plot as a picture (BGR): named series of (x, y) points, axes with ticks at 1-2-5 steps,
// a grid, a legend (top left, one colour and marker a series), optional half error bars, a title
// and axis labels. Used by `terramap online` (accuracy against frame, Zhou et al. 2012 Fig. 15)
// and by bench/plot_png.cpp (terramap_plot, CSV columns to a PNG). No file I/O.
#include <limits>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace terramap {

struct PlotSeries {
  std::string name;        ///< legend text
  std::vector<double> x;   ///< a NaN x or y leaves the point out
  std::vector<double> y;   ///< same length as x
  std::vector<double> err; ///< empty, or a half error bar per point (NaN: none there)
  bool line = true;        ///< false: markers only (events, e.g. the frames of a retraining)
};

/// A picture's layout and its titles, filled by the apps and reports that draw it: not an
/// algorithm's settings, so it has no settings table (titles are text, and NaN ends mean "from the
/// data"); drawLinePlot() refuses a size that leaves no plot area.
struct LinePlotParams {
  cv::Size size{800, 560};  ///< picture size (px); the plot area must stay at least 50 x 50
  std::string title, xlabel, ylabel;  ///< empty ylabel: the series' name when there is one series
  /// Logarithmic x axis: x must be positive; the ticks are the data's own x values (at most 12).
  bool logx = false;
  /// Linear x ticks at whole numbers only (a step of at least 1: frame numbers).
  bool integer_x = false;
  /// Fixed y range ends; NaN = from the data, rounded out to a tick.
  double ymin = std::numeric_limits<double>::quiet_NaN();
  double ymax = std::numeric_limits<double>::quiet_NaN();
};

/// Draws the plot (CV_8UC3, params.size). Throws terramap::Error on: x and y (or err) of a series
/// of different lengths, no point to plot ("no point to plot"), a non-positive x with logx
/// ("logx needs positive x values"), a size leaving a plot area under 50 x 50 ("too small").
cv::Mat drawLinePlot(const std::vector<PlotSeries>& series, const LinePlotParams& params);

}  // namespace terramap
