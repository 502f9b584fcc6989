// terramap_plot: a line plot of CSV columns into a PNG (issue 9: the paper's Fig. 8, accuracy
// against training-set size). Not part of the terramap executable; OpenCV core/imgproc/imgcodecs.
//
//   terramap_plot CSV --x COL --y COL[,COL...] --output OUT.png [--yerr COL[,COL...]]
//                 [--title T] [--xlabel L] [--ylabel L] [--size WxH] [--logx] [--ymin V] [--ymax V]
//
// CSV: a header row of column names, then rows of plain decimal numbers separated by commas; an
// empty cell (or "nan") leaves that point out. --yerr names one column per --y series (a half
// error bar drawn above and below the point; an empty name, as in "sd1,,sd3", draws none).
// Axes with ticks at 1-2-5 steps, a legend of the series names, one colour and marker each: the
// drawing is terramap::drawLinePlot (lib/vision line_plot.hpp), which `terramap online` uses too.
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

#include "terramap/core/error.hpp"
#include "terramap/vision/line_plot.hpp"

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

int plot(const Options& o) {
  const Table t = readCsv(o.csv);
  const int xc = t.column(o.x, o.csv);
  std::vector<int> yc, ec;
  for (const std::string& n : o.y) yc.push_back(t.column(n, o.csv));
  if (!o.yerr.empty() && o.yerr.size() != o.y.size())
    throw InputError("--yerr: " + std::to_string(o.yerr.size()) + " columns for " + std::to_string(o.y.size()) +
                     " series");
  for (const std::string& n : o.yerr) ec.push_back(n.empty() ? -1 : t.column(n, o.csv));

  // One series a --y column over every row; the drawing is terramap::drawLinePlot (line_plot.hpp).
  std::vector<terramap::PlotSeries> series;
  for (size_t s = 0; s < yc.size(); ++s) {
    terramap::PlotSeries ps;
    ps.name = o.y[s];
    for (const auto& r : t.rows) {
      ps.x.push_back(r[size_t(xc)]);
      ps.y.push_back(r[size_t(yc[s])]);
      if (!ec.empty() && ec[s] >= 0) ps.err.push_back(r[size_t(ec[s])]);
    }
    series.push_back(std::move(ps));
  }
  terramap::LinePlotParams lp;
  lp.size = o.size;
  lp.title = o.title;
  lp.xlabel = o.xlabel.empty() ? o.x : o.xlabel;
  lp.ylabel = o.ylabel;
  lp.logx = o.logx;
  lp.ymin = o.ymin;
  lp.ymax = o.ymax;
  cv::Mat im;
  try {
    im = terramap::drawLinePlot(series, lp);
  } catch (const terramap::Error& e) {
    const std::string what = e.what();
    if (what.find("too small") != std::string::npos) throw InputError("--size: " + what);
    throw InputError(o.csv + ": " + (what == "logx needs positive x values" ? "--" + what : what));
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
