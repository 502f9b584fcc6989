// The line plot picture of line_plot.hpp (moved here from bench/plot_png.cpp).
#include "terramap/vision/line_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include <opencv2/imgproc.hpp>

#include "terramap/core/error.hpp"

namespace terramap {

namespace {

// Tick step of 1, 2 or 5 times a power of ten giving about `target` intervals over `range`.
double niceStep(double range, int target) {
  const double raw = range / std::max(1, target);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / p;
  return (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * p;
}

double xStep(double range, bool integer) {
  const double s = niceStep(range, 8);
  return integer ? std::max(1.0, s) : s;
}

std::string tickLabel(double v, double step) {
  char buf[32];
  const int decimals = step >= 1 ? 0 : int(std::ceil(-std::log10(step) - 1e-9));
  std::snprintf(buf, sizeof buf, "%.*f", decimals, std::abs(v) < step * 1e-6 ? 0.0 : v);
  return buf;
}

void putCentred(cv::Mat& im, const std::string& s, cv::Point c, double scale, int thickness = 1) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, scale, thickness, &base);
  cv::putText(im, s, c - cv::Point(sz.width / 2, -sz.height / 2), cv::FONT_HERSHEY_SIMPLEX, scale,
              cv::Scalar(0, 0, 0), thickness, cv::LINE_AA);
}

void drawMarker(cv::Mat& im, cv::Point p, int kind, const cv::Scalar& c) {
  switch (kind % 4) {
    case 0: cv::circle(im, p, 4, c, cv::FILLED, cv::LINE_AA); break;
    case 1: cv::rectangle(im, p - cv::Point(4, 4), p + cv::Point(4, 4), c, cv::FILLED); break;
    case 2: {
      const std::vector<cv::Point> tri{p + cv::Point(0, -5), p + cv::Point(5, 4), p + cv::Point(-5, 4)};
      cv::fillConvexPoly(im, tri, c, cv::LINE_AA);
      break;
    }
    default: cv::drawMarker(im, p, c, cv::MARKER_TILTED_CROSS, 10, 2, cv::LINE_AA);
  }
}

double errAt(const PlotSeries& s, size_t i) {
  return s.err.empty() || std::isnan(s.err[i]) ? 0.0 : std::abs(s.err[i]);
}

}  // namespace

cv::Mat drawLinePlot(const std::vector<PlotSeries>& series, const LinePlotParams& o) {
  for (const PlotSeries& s : series) {
    if (s.x.size() != s.y.size())
      throw Error("series '" + s.name + "': " + std::to_string(s.x.size()) + " x values, " +
                  std::to_string(s.y.size()) + " y values");
    if (!s.err.empty() && s.err.size() != s.x.size())
      throw Error("series '" + s.name + "': " + std::to_string(s.err.size()) + " error bars for " +
                  std::to_string(s.x.size()) + " points");
  }
  auto fx = [&](double v) { return o.logx ? std::log10(v) : v; };
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const PlotSeries& s : series)
    for (size_t i = 0; i < s.x.size(); ++i) {
      const double xv = s.x[i];
      if (std::isnan(xv)) continue;
      if (o.logx && xv <= 0) throw Error("logx needs positive x values");
      const double yv = s.y[i];
      if (std::isnan(yv)) continue;
      const double e = errAt(s, i);
      x0 = std::min(x0, fx(xv));
      x1 = std::max(x1, fx(xv));
      y0 = std::min(y0, yv - e);
      y1 = std::max(y1, yv + e);
    }
  if (!std::isfinite(x0)) throw Error("no point to plot");
  if (!std::isnan(o.ymin)) y0 = o.ymin;
  if (!std::isnan(o.ymax)) y1 = o.ymax;
  if (x1 - x0 < 1e-12) x0 -= 0.5, x1 += 0.5;
  if (y1 - y0 < 1e-12) y0 -= 0.5, y1 += 0.5;
  const double ystep = niceStep(y1 - y0, 6);
  if (std::isnan(o.ymin)) y0 = std::floor(y0 / ystep) * ystep;
  if (std::isnan(o.ymax)) y1 = std::ceil(y1 / ystep) * ystep;
  const double xpad = 0.04 * (x1 - x0);
  const double xa = x0 - xpad, xb = x1 + xpad;

  const int left = 80, right = 20, top = o.title.empty() ? 20 : 45, bottom = 65;
  const cv::Rect area(left, top, o.size.width - left - right, o.size.height - top - bottom);
  if (area.width < 50 || area.height < 50)
    throw Error("plot size " + std::to_string(o.size.width) + "x" + std::to_string(o.size.height) +
                " is too small for a plot");
  cv::Mat im(o.size, CV_8UC3, cv::Scalar(255, 255, 255));
  auto px = [&](double v) { return int(std::lround(area.x + (fx(v) - xa) / (xb - xa) * area.width)); };
  auto py = [&](double v) { return int(std::lround(area.y + area.height - (v - y0) / (y1 - y0) * area.height)); };

  // Grid, ticks and tick labels.
  const cv::Scalar grid(225, 225, 225), ink(0, 0, 0);
  for (double v = y0; v <= y1 + ystep * 1e-6; v += ystep) {
    const int y = py(v);
    cv::line(im, {area.x, y}, {area.x + area.width, y}, grid, 1);
    cv::line(im, {area.x - 5, y}, {area.x, y}, ink, 1);
    int base = 0;
    const std::string s = tickLabel(v, ystep);
    const cv::Size sz = cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &base);
    cv::putText(im, s, {area.x - 9 - sz.width, y + sz.height / 2}, cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
  }
  std::vector<double> xticks;
  if (o.logx) {
    // The data's own x values as ticks (training-set sizes), at most 12.
    for (const PlotSeries& s : series)
      for (double xv : s.x)
        if (!std::isnan(xv)) xticks.push_back(xv);
    std::sort(xticks.begin(), xticks.end());
    xticks.erase(std::unique(xticks.begin(), xticks.end()), xticks.end());
    while (xticks.size() > 12) {
      std::vector<double> half;
      for (size_t i = 0; i < xticks.size(); i += 2) half.push_back(xticks[i]);
      xticks = half;
    }
  } else {
    const double xstep = xStep(x1 - x0, o.integer_x);
    for (double v = std::ceil(xa / xstep) * xstep; v <= xb + xstep * 1e-6; v += xstep) xticks.push_back(v);
  }
  for (double v : xticks) {
    const int x = px(v);
    cv::line(im, {x, area.y}, {x, area.y + area.height}, grid, 1);
    cv::line(im, {x, area.y + area.height}, {x, area.y + area.height + 5}, ink, 1);
    const double step = o.logx ? 1.0 : xStep(x1 - x0, o.integer_x);
    putCentred(im, o.logx ? tickLabel(v, v == std::floor(v) ? 1.0 : 0.01) : tickLabel(v, step),
               {x, area.y + area.height + 18}, 0.45);
  }
  cv::rectangle(im, area, ink, 1);

  // Series: error bars, lines, markers.
  static const cv::Scalar colours[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44}, {40, 39, 214},
                                       {189, 103, 148}, {75, 86, 140}, {194, 119, 227}, {127, 127, 127}};
  for (size_t s = 0; s < series.size(); ++s) {
    const PlotSeries& ser = series[s];
    const cv::Scalar c = colours[s % 8];
    std::vector<std::pair<double, size_t>> order;
    for (size_t i = 0; i < ser.x.size(); ++i)
      if (!std::isnan(ser.x[i]) && !std::isnan(ser.y[i])) order.emplace_back(ser.x[i], i);
    std::sort(order.begin(), order.end());
    std::vector<cv::Point> pts;
    for (const auto& oi : order) {
      const size_t i = oi.second;
      const cv::Point p(px(ser.x[i]), py(ser.y[i]));
      pts.push_back(p);
      if (!ser.err.empty() && !std::isnan(ser.err[i])) {
        const double e = std::abs(ser.err[i]);
        const int ya = py(ser.y[i] - e), yb = py(ser.y[i] + e);
        cv::line(im, {p.x, ya}, {p.x, yb}, c, 1, cv::LINE_AA);
        cv::line(im, {p.x - 4, ya}, {p.x + 4, ya}, c, 1, cv::LINE_AA);
        cv::line(im, {p.x - 4, yb}, {p.x + 4, yb}, c, 1, cv::LINE_AA);
      }
    }
    if (ser.line && pts.size() > 1) cv::polylines(im, pts, false, c, 2, cv::LINE_AA);
    for (const cv::Point& p : pts) drawMarker(im, p, int(s), c);
  }

  // Legend (top left inside the plot area), title and axis labels.
  int lw = 0;
  for (const PlotSeries& ser : series) {
    int base = 0;
    lw = std::max(lw, cv::getTextSize(ser.name, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &base).width);
  }
  const cv::Rect box(area.x + 10, area.y + 10, lw + 50, int(series.size()) * 20 + 8);
  cv::rectangle(im, box, cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(im, box, cv::Scalar(160, 160, 160), 1);
  for (size_t s = 0; s < series.size(); ++s) {
    const int y = box.y + 14 + int(s) * 20;
    if (series[s].line) cv::line(im, {box.x + 6, y}, {box.x + 34, y}, colours[s % 8], 2, cv::LINE_AA);
    drawMarker(im, {box.x + 20, y}, int(s), colours[s % 8]);
    cv::putText(im, series[s].name, {box.x + 42, y + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
  }
  if (!o.title.empty()) putCentred(im, o.title, {o.size.width / 2, 20}, 0.6, 1);
  if (!o.xlabel.empty()) putCentred(im, o.xlabel, {area.x + area.width / 2, o.size.height - 18}, 0.5);
  const std::string yl = o.ylabel.empty() ? (series.size() == 1 ? series[0].name : std::string()) : o.ylabel;
  if (!yl.empty()) {
    int base = 0;
    const cv::Size sz = cv::getTextSize(yl, cv::FONT_HERSHEY_SIMPLEX, 0.5, 1, &base);
    cv::Mat label(sz.height + base + 4, sz.width + 4, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(label, yl, {2, sz.height + 1}, cv::FONT_HERSHEY_SIMPLEX, 0.5, ink, 1, cv::LINE_AA);
    cv::rotate(label, label, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int cy = std::max(0, area.y + area.height / 2 - label.rows / 2);
    if (label.rows <= o.size.height - cy && label.cols + 6 <= left) label.copyTo(im(cv::Rect(6, cy, label.cols, label.rows)));
  }
  return im;
}

}  // namespace terramap
