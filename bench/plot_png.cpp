// terramap_plot: a line plot of CSV columns into a PNG (issue 9: the paper's Fig. 8, accuracy
// against training-set size). Not part of the terramap executable; OpenCV core/imgproc/imgcodecs.
//
//   terramap_plot CSV --x COL --y COL[,COL...] --output OUT.png [--yerr COL[,COL...]]
//                 [--title T] [--xlabel L] [--ylabel L] [--size WxH] [--logx] [--ymin V] [--ymax V]
//
// CSV: a header row of column names, then rows of plain decimal numbers separated by commas; an
// empty cell (or "nan") leaves that point out. --yerr names one column per --y series (a half
// error bar drawn above and below the point; an empty name, as in "sd1,,sd3", draws none).
// Axes with ticks at 1-2-5 steps, a legend of the series names, one colour and marker each.
// Exit 0 on success, 1 on bad input (one line "terramap_plot: FILE: problem"), 2 on bad usage.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace {

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Options {
  std::string csv, output, x, title, xlabel, ylabel;
  std::vector<std::string> y, yerr;
  cv::Size size{800, 560};
  bool logx = false;
  double ymin = std::numeric_limits<double>::quiet_NaN(), ymax = std::numeric_limits<double>::quiet_NaN();
};

struct Table {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
  int column(const std::string& name, const std::string& path) const {
    for (size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return int(i);
    throw InputError(path + ": no column '" + name + "'");
  }
};

const double kNaN = std::numeric_limits<double>::quiet_NaN();

int usage() {
  std::fprintf(stderr,
               "usage: terramap_plot CSV --x COL --y COL[,COL...] --output OUT.png [--yerr COL[,COL...]]\n"
               "                     [--title T] [--xlabel L] [--ylabel L] [--size WxH] [--logx] [--ymin V] [--ymax V]\n");
  return 2;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(s);
  while (std::getline(in, cur, sep)) out.push_back(cur);
  if (!s.empty() && s.back() == sep) out.emplace_back();
  return out;
}

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r") - a + 1);
}

// Plain decimal numbers only (no hex, inf, exponent overflow).
bool parseNumber(const std::string& s, double& v) {
  if (s.empty()) return false;
  for (char c : s)
    if (!(std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.' || c == 'e' || c == 'E'))
      return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && std::isfinite(v);
}

Table readCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open");
  Table t;
  std::string line;
  if (!std::getline(in, line)) throw InputError(path + ": empty file, expected a header row");
  for (const std::string& n : split(line, ',')) t.names.push_back(trim(n));
  for (int lineno = 2; std::getline(in, line); ++lineno) {
    if (trim(line).empty()) continue;
    const std::vector<std::string> cells = split(line, ',');
    if (cells.size() != t.names.size())
      throw InputError(path + ": line " + std::to_string(lineno) + ": " + std::to_string(cells.size()) +
                       " cells, the header has " + std::to_string(t.names.size()));
    std::vector<double> row;
    for (const std::string& raw : cells) {
      const std::string c = trim(raw);
      double v = kNaN;
      if (!c.empty() && c != "nan" && !parseNumber(c, v))
        throw InputError(path + ": line " + std::to_string(lineno) + ": not a number: '" + c + "'");
      row.push_back(v);
    }
    t.rows.push_back(std::move(row));
  }
  if (t.rows.empty()) throw InputError(path + ": no data rows");
  return t;
}

// Tick step of 1, 2 or 5 times a power of ten giving about `target` intervals over `range`.
double niceStep(double range, int target) {
  const double raw = range / std::max(1, target);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / p;
  return (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * p;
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

int plot(const Options& o) {
  const Table t = readCsv(o.csv);
  const int xc = t.column(o.x, o.csv);
  std::vector<int> yc, ec;
  for (const std::string& n : o.y) yc.push_back(t.column(n, o.csv));
  if (!o.yerr.empty() && o.yerr.size() != o.y.size())
    throw InputError("--yerr: " + std::to_string(o.yerr.size()) + " columns for " + std::to_string(o.y.size()) +
                     " series");
  for (const std::string& n : o.yerr) ec.push_back(n.empty() ? -1 : t.column(n, o.csv));

  auto fx = [&](double v) { return o.logx ? std::log10(v) : v; };
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& r : t.rows) {
    const double xv = r[size_t(xc)];
    if (std::isnan(xv)) continue;
    if (o.logx && xv <= 0) throw InputError(o.csv + ": --logx needs positive x values");
    for (size_t s = 0; s < yc.size(); ++s) {
      const double yv = r[size_t(yc[s])];
      if (std::isnan(yv)) continue;
      const double e = ec.empty() || ec[s] < 0 || std::isnan(r[size_t(ec[s])]) ? 0.0 : std::abs(r[size_t(ec[s])]);
      x0 = std::min(x0, fx(xv));
      x1 = std::max(x1, fx(xv));
      y0 = std::min(y0, yv - e);
      y1 = std::max(y1, yv + e);
    }
  }
  if (!std::isfinite(x0)) throw InputError(o.csv + ": no point to plot");
  if (!std::isnan(o.ymin)) y0 = o.ymin;
  if (!std::isnan(o.ymax)) y1 = o.ymax;
  if (x1 - x0 < 1e-12) x0 -= 0.5, x1 += 0.5;
  if (y1 - y0 < 1e-12) y0 -= 0.5, y1 += 0.5;
  const double ystep = niceStep(y1 - y0, 6);
  if (std::isnan(o.ymin)) y0 = std::floor(y0 / ystep) * ystep;
  if (std::isnan(o.ymax)) y1 = std::ceil(y1 / ystep) * ystep;
  const double xpad = 0.04 * (x1 - x0);
  const double xa = x0 - xpad, xb = x1 + xpad;

  cv::Mat im(o.size, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 80, right = 20, top = o.title.empty() ? 20 : 45, bottom = 65;
  const cv::Rect area(left, top, o.size.width - left - right, o.size.height - top - bottom);
  if (area.width < 50 || area.height < 50) throw InputError("--size: too small for a plot");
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
    for (const auto& r : t.rows)
      if (!std::isnan(r[size_t(xc)])) xticks.push_back(r[size_t(xc)]);
    std::sort(xticks.begin(), xticks.end());
    xticks.erase(std::unique(xticks.begin(), xticks.end()), xticks.end());
    while (xticks.size() > 12) {
      std::vector<double> half;
      for (size_t i = 0; i < xticks.size(); i += 2) half.push_back(xticks[i]);
      xticks = half;
    }
  } else {
    const double xstep = niceStep(x1 - x0, 8);
    for (double v = std::ceil(xa / xstep) * xstep; v <= xb + xstep * 1e-6; v += xstep) xticks.push_back(v);
  }
  for (double v : xticks) {
    const int x = px(v);
    cv::line(im, {x, area.y}, {x, area.y + area.height}, grid, 1);
    cv::line(im, {x, area.y + area.height}, {x, area.y + area.height + 5}, ink, 1);
    const double step = o.logx ? 1.0 : niceStep(x1 - x0, 8);
    putCentred(im, o.logx ? tickLabel(v, v == std::floor(v) ? 1.0 : 0.01) : tickLabel(v, step),
               {x, area.y + area.height + 18}, 0.45);
  }
  cv::rectangle(im, area, ink, 1);

  // Series: error bars, lines, markers.
  static const cv::Scalar colours[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44}, {40, 39, 214},
                                       {189, 103, 148}, {75, 86, 140}, {194, 119, 227}, {127, 127, 127}};
  for (size_t s = 0; s < yc.size(); ++s) {
    const cv::Scalar c = colours[s % 8];
    std::vector<std::pair<double, size_t>> order;
    for (size_t i = 0; i < t.rows.size(); ++i)
      if (!std::isnan(t.rows[i][size_t(xc)]) && !std::isnan(t.rows[i][size_t(yc[s])]))
        order.emplace_back(t.rows[i][size_t(xc)], i);
    std::sort(order.begin(), order.end());
    std::vector<cv::Point> pts;
    for (const auto& oi : order) {
      const auto& r = t.rows[oi.second];
      const cv::Point p(px(r[size_t(xc)]), py(r[size_t(yc[s])]));
      pts.push_back(p);
      if (!ec.empty() && ec[s] >= 0 && !std::isnan(r[size_t(ec[s])])) {
        const double e = std::abs(r[size_t(ec[s])]);
        const int ya = py(r[size_t(yc[s])] - e), yb = py(r[size_t(yc[s])] + e);
        cv::line(im, {p.x, ya}, {p.x, yb}, c, 1, cv::LINE_AA);
        cv::line(im, {p.x - 4, ya}, {p.x + 4, ya}, c, 1, cv::LINE_AA);
        cv::line(im, {p.x - 4, yb}, {p.x + 4, yb}, c, 1, cv::LINE_AA);
      }
    }
    if (pts.size() > 1) cv::polylines(im, pts, false, c, 2, cv::LINE_AA);
    for (const cv::Point& p : pts) drawMarker(im, p, int(s), c);
  }

  // Legend (top left inside the plot area), title and axis labels.
  int lw = 0;
  for (const std::string& n : o.y) {
    int base = 0;
    lw = std::max(lw, cv::getTextSize(n, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &base).width);
  }
  const cv::Rect box(area.x + 10, area.y + 10, lw + 50, int(o.y.size()) * 20 + 8);
  cv::rectangle(im, box, cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(im, box, cv::Scalar(160, 160, 160), 1);
  for (size_t s = 0; s < o.y.size(); ++s) {
    const int y = box.y + 14 + int(s) * 20;
    cv::line(im, {box.x + 6, y}, {box.x + 34, y}, colours[s % 8], 2, cv::LINE_AA);
    drawMarker(im, {box.x + 20, y}, int(s), colours[s % 8]);
    cv::putText(im, o.y[s], {box.x + 42, y + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
  }
  if (!o.title.empty()) putCentred(im, o.title, {o.size.width / 2, 20}, 0.6, 1);
  putCentred(im, o.xlabel.empty() ? o.x : o.xlabel, {area.x + area.width / 2, o.size.height - 18}, 0.5);
  const std::string yl = o.ylabel.empty() ? (o.y.size() == 1 ? o.y[0] : std::string()) : o.ylabel;
  if (!yl.empty()) {
    int base = 0;
    const cv::Size sz = cv::getTextSize(yl, cv::FONT_HERSHEY_SIMPLEX, 0.5, 1, &base);
    cv::Mat label(sz.height + base + 4, sz.width + 4, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(label, yl, {2, sz.height + 1}, cv::FONT_HERSHEY_SIMPLEX, 0.5, ink, 1, cv::LINE_AA);
    cv::rotate(label, label, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int cy = std::max(0, area.y + area.height / 2 - label.rows / 2);
    if (label.rows <= o.size.height - cy && label.cols + 6 <= left) label.copyTo(im(cv::Rect(6, cy, label.cols, label.rows)));
  }
  bool ok = false;
  try {
    ok = cv::imwrite(o.output, im);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) throw InputError(o.output + ": cannot write PNG");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw std::invalid_argument(a);
        return argv[++i];
      };
      if (a == "--x") o.x = value();
      else if (a == "--y") o.y = split(value(), ',');
      else if (a == "--yerr") o.yerr = split(value(), ',');
      else if (a == "--output") o.output = value();
      else if (a == "--title") o.title = value();
      else if (a == "--xlabel") o.xlabel = value();
      else if (a == "--ylabel") o.ylabel = value();
      else if (a == "--logx") o.logx = true;
      else if (a == "--ymin" || a == "--ymax") {
        double v = 0;
        if (!parseNumber(value(), v)) throw std::invalid_argument(a);
        (a == "--ymin" ? o.ymin : o.ymax) = v;
      } else if (a == "--size") {
        const std::string s = value();
        const size_t x = s.find('x');
        double w = 0, h = 0;
        if (x == std::string::npos || !parseNumber(s.substr(0, x), w) || !parseNumber(s.substr(x + 1), h) || w < 1 ||
            h < 1 || w > 10000 || h > 10000)
          throw std::invalid_argument(a);
        o.size = cv::Size(int(w), int(h));
      } else if (!a.empty() && a[0] == '-') throw std::invalid_argument(a);
      else if (o.csv.empty()) o.csv = a;
      else throw std::invalid_argument(a);
    }
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "terramap_plot: bad or incomplete argument '%s'\n", e.what());
    return usage();
  }
  if (o.csv.empty() || o.x.empty() || o.y.empty() || o.output.empty()) return usage();
  try {
    return plot(o);
  } catch (const InputError& e) {
    std::fprintf(stderr, "terramap_plot: %s\n", e.what());
    return 1;
  }
}
