// Inline SVG plots of the report: line / scatter plots (ROC curves, values against frame) and
// horizontal bar charts (timings). Plain SVG 1.1 elements and presentation attributes only, so
// the page needs no script and no style sheet to draw them.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "terramap/report/report.hpp"

namespace terramap::report {

namespace {

const char* const kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                                "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
constexpr size_t kPaletteSize = sizeof(kPalette) / sizeof(kPalette[0]);

/// A coordinate with one decimal ("12.3"; "-0.0" never appears).
std::string coord(double v) {
  if (!std::isfinite(v)) return "0";
  char b[32];
  double r = std::round(v * 10.0) / 10.0;
  if (r == 0.0) r = 0.0;
  if (r == std::floor(r)) std::snprintf(b, sizeof b, "%.0f", r);
  else std::snprintf(b, sizeof b, "%.1f", r);
  return b;
}

/// A tick label: as many decimals as the step needs.
std::string tickLabel(double v, double step) {
  if (std::fabs(v) < step * 1e-9) v = 0.0;
  const double a = std::max(std::fabs(v), step);
  char b[48];
  if (a >= 1e7 || step < 1e-5) {
    std::snprintf(b, sizeof b, "%.3g", v);
  } else {
    const int dec = std::max(0, int(-std::floor(std::log10(step) + 1e-9)));
    std::snprintf(b, sizeof b, "%.*f", dec, v);
  }
  return b;
}

double niceStep(double range, int target) {
  if (!(range > 0.0) || !std::isfinite(range)) return 1.0;
  const double raw = range / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  const double nf = f < 1.5 ? 1.0 : f < 3.5 ? 2.0 : f < 7.5 ? 5.0 : 10.0;
  return nf * mag;
}

struct Range {
  double lo = 0.0, hi = 1.0, step = 0.2;
};

/// The data range widened to whole ticks; a flat range gets some room around its value.
Range axisRange(double lo, double hi, int target, double min_step = 0.0) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) lo = 0.0, hi = 1.0;
  if (hi < lo) std::swap(lo, hi);
  if (hi - lo <= std::max(std::fabs(lo), std::fabs(hi)) * 1e-12) {
    const double pad = lo == 0.0 ? 1.0 : std::fabs(lo) * 0.1;
    lo -= pad;
    hi += pad;
  }
  Range r;
  r.step = std::max(niceStep(hi - lo, target), min_step);
  r.lo = std::floor(lo / r.step + 1e-9) * r.step;
  r.hi = std::ceil(hi / r.step - 1e-9) * r.step;
  if (r.hi <= r.lo) r.hi = r.lo + r.step;
  return r;
}

/// lo, lo + step, ..., hi of an axis range.
std::vector<double> rangeTicks(const Range& r) {
  std::vector<double> t;
  for (int k = 0; k < 1000; ++k) {
    double v = r.lo + k * r.step;
    if (v > r.hi + r.step * 1e-9) break;
    if (std::fabs(v) < r.step * 1e-9) v = 0.0;
    t.push_back(v);
  }
  return t;
}

void svgOpen(std::ostringstream& o, const PlotSpec& spec, int w, int h, const std::string& kind) {
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"tm-plot " << kind;
  if (!spec.css_class.empty()) o << ' ' << htmlEscape(spec.css_class);
  o << '"';
  if (!spec.id.empty()) o << " id=\"" << htmlEscape(spec.id) << '"';
  o << " width=\"" << w << "\" height=\"" << h << "\" viewBox=\"0 0 " << w << ' ' << h
    << "\" role=\"img\" font-family=\"system-ui, -apple-system, 'Segoe UI', Roboto, sans-serif\" font-size=\"11\">";
  o << "<title>" << htmlEscape(spec.title.empty() ? std::string("plot") : spec.title) << "</title>";
  o << "<rect class=\"tm-bg\" x=\"0\" y=\"0\" width=\"" << w << "\" height=\"" << h << "\" fill=\"#ffffff\"/>";
  if (!spec.title.empty())
    o << "<text class=\"tm-title\" x=\"" << w / 2 << "\" y=\"17\" text-anchor=\"middle\" font-size=\"13\""
      << " font-weight=\"600\" fill=\"#222\">" << htmlEscape(spec.title) << "</text>";
}

}  // namespace

std::vector<double> niceTicks(double lo, double hi, int target) {
  std::vector<double> t;
  if (!std::isfinite(lo) || !std::isfinite(hi)) return t;
  if (hi < lo) std::swap(lo, hi);
  const double step = niceStep(hi - lo, target);
  const double first = std::ceil(lo / step - 1e-9) * step;
  for (int k = 0; k < 1000; ++k) {
    double v = first + k * step;
    if (v > hi + step * 1e-9) break;
    if (std::fabs(v) < step * 1e-9) v = 0.0;
    t.push_back(v);
  }
  return t;
}

std::string svgLinePlot(const std::vector<Series>& series, const PlotSpec& spec) {
  // Data range over the finite points.
  double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo, ylo = xlo, yhi = -xlo;
  size_t finite = 0;
  bool integer_x = true;  // frames, indices: no ticks between whole numbers
  for (const auto& s : series)
    for (size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      xlo = std::min(xlo, s.x[i]), xhi = std::max(xhi, s.x[i]);
      ylo = std::min(ylo, s.y[i]), yhi = std::max(yhi, s.y[i]);
      if (s.x[i] != std::floor(s.x[i])) integer_x = false;
      ++finite;
    }
  Range rx, ry;
  if (spec.unit_square || finite == 0) {
    rx = ry = Range{0.0, 1.0, 0.2};
  } else {
    rx = axisRange(xlo, xhi, 6, integer_x ? 1.0 : 0.0);
    ry = axisRange(ylo, yhi, 5);
  }

  // Geometry: plot area [x0, x1] x [y0, y1]; legend below it unless inside (ROC).
  const int W = std::max(160, spec.width);
  const int top = spec.title.empty() ? 12 : 30, left = 58, right = 16, bottom = 44;
  const bool legend = series.size() > 1 || spec.unit_square;
  const bool legend_inside = spec.unit_square;
  int plot_w = W - left - right;
  int plot_h = std::max(60, spec.height - top - bottom);
  if (spec.unit_square) plot_h = plot_w = std::min(plot_w, plot_h);
  const int legend_rows = legend && !legend_inside ? int(series.size()) : 0;
  const int H = top + plot_h + bottom + legend_rows * 16;
  const double x0 = left, x1 = left + plot_w, y0 = top, y1 = top + plot_h;
  auto X = [&](double v) { return x0 + (v - rx.lo) / (rx.hi - rx.lo) * (x1 - x0); };
  auto Y = [&](double v) { return y1 - (v - ry.lo) / (ry.hi - ry.lo) * (y1 - y0); };

  std::ostringstream o;
  svgOpen(o, spec, W, H, spec.markers ? "tm-scatter" : "tm-lines");
  const std::string clip = spec.id.empty() ? std::string() : htmlEscape(spec.id) + "-clip";
  if (!clip.empty())
    o << "<defs><clipPath id=\"" << clip << "\"><rect x=\"" << coord(x0 - 3) << "\" y=\"" << coord(y0 - 3)
      << "\" width=\"" << coord(x1 - x0 + 6) << "\" height=\"" << coord(y1 - y0 + 6) << "\"/></clipPath></defs>";

  // Grid and ticks.
  o << "<g class=\"tm-grid\" stroke=\"#e6e6e6\" stroke-width=\"1\">";
  const auto xt = rangeTicks(rx), yt = rangeTicks(ry);
  for (double v : xt) o << "<line x1=\"" << coord(X(v)) << "\" y1=\"" << y0 << "\" x2=\"" << coord(X(v)) << "\" y2=\"" << y1 << "\"/>";
  for (double v : yt) o << "<line x1=\"" << x0 << "\" y1=\"" << coord(Y(v)) << "\" x2=\"" << x1 << "\" y2=\"" << coord(Y(v)) << "\"/>";
  o << "</g>";
  o << "<g class=\"tm-axis\" fill=\"#444\">";
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : rx.step, ystep = yt.size() > 1 ? yt[1] - yt[0] : ry.step;
  for (double v : xt)
    o << "<text x=\"" << coord(X(v)) << "\" y=\"" << coord(y1 + 15) << "\" text-anchor=\"middle\">"
      << htmlEscape(tickLabel(v, xstep)) << "</text>";
  for (double v : yt)
    o << "<text x=\"" << coord(x0 - 6) << "\" y=\"" << coord(Y(v) + 4) << "\" text-anchor=\"end\">"
      << htmlEscape(tickLabel(v, ystep)) << "</text>";
  o << "</g>";
  o << "<rect class=\"tm-frame\" x=\"" << x0 << "\" y=\"" << y0 << "\" width=\"" << plot_w << "\" height=\"" << plot_h
    << "\" fill=\"none\" stroke=\"#888\" stroke-width=\"1\"/>";
  if (!spec.x_label.empty())
    o << "<text class=\"tm-xlabel\" x=\"" << coord((x0 + x1) / 2) << "\" y=\"" << coord(y1 + 34)
      << "\" text-anchor=\"middle\" font-size=\"12\" fill=\"#222\">" << htmlEscape(spec.x_label) << "</text>";
  if (!spec.y_label.empty())
    o << "<text class=\"tm-ylabel\" transform=\"translate(14 " << coord((y0 + y1) / 2)
      << ") rotate(-90)\" text-anchor=\"middle\" font-size=\"12\" fill=\"#222\">" << htmlEscape(spec.y_label) << "</text>";
  if (spec.unit_square)
    o << "<line class=\"tm-diagonal\" x1=\"" << x0 << "\" y1=\"" << y1 << "\" x2=\"" << x1 << "\" y2=\"" << y0
      << "\" stroke=\"#aaa\" stroke-width=\"1\" stroke-dasharray=\"4 4\"/>";

  // Series.
  o << "<g class=\"tm-data\"" << (clip.empty() ? "" : " clip-path=\"url(#" + clip + ")\"") << ">";
  for (size_t s = 0; s < series.size(); ++s) {
    const Series& sr = series[s];
    const size_t n = std::min(sr.x.size(), sr.y.size());
    const size_t k = spec.max_points > 0 && n > spec.max_points ? (n + spec.max_points - 1) / spec.max_points : 1;
    std::string d;
    d.reserve(n / k * 12 + 16);
    bool pen = false;
    for (size_t i = 0; i < n; ++i) {
      if (i % k != 0 && i + 1 != n) continue;
      if (!std::isfinite(sr.x[i]) || !std::isfinite(sr.y[i])) {
        pen = false;
        continue;
      }
      d += (spec.markers || !pen) ? 'M' : 'L';
      d += coord(X(sr.x[i]));
      d += ' ';
      d += coord(Y(sr.y[i]));
      if (spec.markers) d += "h0";
      pen = true;
    }
    const char* colour = kPalette[s % kPaletteSize];
    o << "<path class=\"tm-series\" data-series=\"" << htmlEscape(sr.name) << "\" d=\"" << d
      << "\" fill=\"none\" stroke=\"" << colour << '"';
    if (spec.markers) o << " stroke-width=\"3.5\" stroke-linecap=\"round\" stroke-opacity=\"0.75\"";
    else o << " stroke-width=\"1.8\" stroke-linejoin=\"round\"";
    o << "/>";
  }
  o << "</g>";

  // Legend.
  if (legend && !series.empty()) {
    o << "<g class=\"tm-legend-box\">";
    size_t longest = 0;
    for (const auto& s : series) longest = std::max(longest, s.name.size());
    const double lw = std::min<double>(plot_w - 8, 30 + 6.3 * double(longest));
    double lx, ly;
    if (legend_inside) {
      lx = x1 - lw - 6;
      ly = y1 - 8 - 16.0 * double(series.size());
      o << "<rect x=\"" << coord(lx - 4) << "\" y=\"" << coord(ly - 4) << "\" width=\"" << coord(lw + 8)
        << "\" height=\"" << coord(16.0 * double(series.size()) + 8)
        << "\" fill=\"#ffffff\" fill-opacity=\"0.9\" stroke=\"#ccc\"/>";
    } else {
      lx = x0;
      ly = y1 + 40;
    }
    for (size_t s = 0; s < series.size(); ++s) {
      const double yy = ly + 16.0 * double(s) + 8;
      o << "<line x1=\"" << coord(lx + 2) << "\" y1=\"" << coord(yy) << "\" x2=\"" << coord(lx + 20) << "\" y2=\""
        << coord(yy) << "\" stroke=\"" << kPalette[s % kPaletteSize] << "\" stroke-width=\"" << (spec.markers ? 4 : 2.5)
        << "\"" << (spec.markers ? " stroke-dasharray=\"1 5\" stroke-linecap=\"round\"" : "") << "/>";
      o << "<text class=\"tm-legend\" x=\"" << coord(lx + 26) << "\" y=\"" << coord(yy + 4) << "\" fill=\"#222\">"
        << htmlEscape(series[s].name) << "</text>";
    }
    o << "</g>";
  }
  o << "</svg>";
  return o.str();
}

std::string svgBarChart(const std::vector<std::pair<std::string, double>>& bars, const PlotSpec& spec) {
  double vmax = 0.0;
  size_t longest = 1;
  for (const auto& b : bars) {
    if (std::isfinite(b.second)) vmax = std::max(vmax, b.second);
    longest = std::max(longest, b.first.size());
  }
  const int W = std::max(220, spec.width);
  const int top = spec.title.empty() ? 10 : 30, bottom = spec.x_label.empty() ? 24 : 40;
  const int left = int(std::min(200.0, 12 + 6.4 * double(longest))), right = 64;
  const int row = 22, bar_h = 15;
  const int H = top + row * int(bars.size()) + bottom;
  const double x0 = left, x1 = W - right;
  const Range r = axisRange(0.0, vmax > 0 ? vmax : 1.0, 5);
  auto X = [&](double v) { return x0 + (std::max(0.0, v) - r.lo) / (r.hi - r.lo) * (x1 - x0); };
  const double y1 = top + row * double(bars.size());

  std::ostringstream o;
  svgOpen(o, spec, W, H, "tm-bars");
  const auto ticks = rangeTicks(r);
  const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : r.step;
  o << "<g class=\"tm-grid\" stroke=\"#e6e6e6\" stroke-width=\"1\">";
  for (double v : ticks) o << "<line x1=\"" << coord(X(v)) << "\" y1=\"" << top << "\" x2=\"" << coord(X(v)) << "\" y2=\"" << coord(y1) << "\"/>";
  o << "</g><g class=\"tm-axis\" fill=\"#444\">";
  for (double v : ticks)
    o << "<text x=\"" << coord(X(v)) << "\" y=\"" << coord(y1 + 14) << "\" text-anchor=\"middle\">"
      << htmlEscape(tickLabel(v, step)) << "</text>";
  o << "</g>";
  for (size_t i = 0; i < bars.size(); ++i) {
    const double yy = top + row * double(i) + (row - bar_h) / 2.0;
    const double v = std::isfinite(bars[i].second) ? bars[i].second : 0.0;
    o << "<text class=\"tm-bar-label\" x=\"" << coord(x0 - 6) << "\" y=\"" << coord(yy + bar_h - 3.5)
      << "\" text-anchor=\"end\" fill=\"#222\">" << htmlEscape(bars[i].first) << "</text>";
    o << "<rect class=\"tm-bar\" data-label=\"" << htmlEscape(bars[i].first) << "\" x=\"" << coord(x0) << "\" y=\""
      << coord(yy) << "\" width=\"" << coord(std::max(0.5, X(v) - x0)) << "\" height=\"" << bar_h << "\" fill=\""
      << kPalette[0] << "\"><title>" << htmlEscape(bars[i].first + ": " + formatNumber(bars[i].second, 6))
      << "</title></rect>";
    o << "<text class=\"tm-bar-value\" x=\"" << coord(X(v) + 4) << "\" y=\"" << coord(yy + bar_h - 3.5)
      << "\" fill=\"#444\">" << htmlEscape(formatNumber(bars[i].second, 4)) << "</text>";
  }
  o << "<line x1=\"" << x0 << "\" y1=\"" << top << "\" x2=\"" << x0 << "\" y2=\"" << coord(y1) << "\" stroke=\"#888\"/>";
  if (!spec.x_label.empty())
    o << "<text class=\"tm-xlabel\" x=\"" << coord((x0 + x1) / 2) << "\" y=\"" << coord(y1 + 32)
      << "\" text-anchor=\"middle\" font-size=\"12\" fill=\"#222\">" << htmlEscape(spec.x_label) << "</text>";
  o << "</svg>";
  return o.str();
}

}  // namespace terramap::report
