#pragma once
// terramap report: one self-contained HTML page (no JavaScript, no network at view time) from
// the CSV / JSON / params.yaml / PNG / JPEG outputs of a run folder. Plots are inline SVG drawn
// here; pictures are embedded as base64 data: URIs. PCL-free, so it can be unit tested alone.
//
// Every string that comes from a file goes through htmlEscape(). Bad input (malformed JSON, a
// ragged CSV, a ROC CSV whose rates are not numbers in [0, 1]) throws
// terramap::FileError("<path>: line L[, column C]: problem").
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace terramap::report {

// ---------------------------------------------------------------------------------------------
// JSON (strict RFC 8259)

struct JsonValue {
  enum class Type { Null, Bool, Number, String, Array, Object };
  Type type = Type::Null;
  bool boolean = false;
  double number = 0.0;  ///< Number: the value (parsed through terramap::parseDouble)
  std::string text;     ///< String: the decoded UTF-8 text; Number: the literal as written
  std::vector<JsonValue> items;                             ///< Array
  std::vector<std::pair<std::string, JsonValue>> members;  ///< Object, in file order

  bool isNumber() const { return type == Type::Number; }
  bool isScalar() const { return type != Type::Array && type != Type::Object; }
  /// The member `key` of an object; nullptr when absent or not an object.
  const JsonValue* find(std::string_view key) const;
};

/// Parses a whole JSON text. Strict: one value and nothing but white space after it; no comments,
/// trailing commas, single quotes, NaN / Infinity, leading zeros or '+'; numbers that overflow or
/// underflow a double are refused; strings must be valid UTF-8 without raw control characters,
/// \u escapes must pair surrogates; duplicate object keys are refused; nesting is limited to 256.
/// Errors: FileError(path, "line L, column C: problem").
JsonValue parseJson(std::string_view text, const std::string& path);

/// A JSON value as compact one-line text (strings quoted), cut after `max_chars` with "...".
std::string compactJson(const JsonValue& v, size_t max_chars = 400);

// ---------------------------------------------------------------------------------------------
// CSV

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<size_t> lines;  ///< 1-based line of each row in the file (for error messages)
  /// Index of column `name`, or -1.
  int column(std::string_view name) const;
};

/// Parses CSV text: the first line is the header; fields separated by ',', optionally quoted with
/// '"' ("" inside quotes is one quote); blank lines are skipped; CRLF accepted. Every row must
/// have as many fields as the header. Errors: FileError(path, "line L: problem").
CsvTable parseCsv(std::string_view text, const std::string& path);

/// A numeric cell: true for a decimal number (terramap::parseDouble), and for nan / inf / -inf
/// (any case, stored as NaN / +-infinity: plots leave them out). Empty cells are not numeric.
bool parseCell(std::string_view cell, double& out);

// ---------------------------------------------------------------------------------------------
// Text

/// Escapes & < > " ' for HTML text and attribute values. Bytes that are not valid UTF-8 and control
/// characters other than tab and newline become U+FFFD.
std::string htmlEscape(std::string_view s);

/// Standard base64 (RFC 4648, with padding).
std::string base64(std::string_view bytes);

/// A number for labels: %.*g with `significant` digits ("-0" shown as "0").
std::string formatNumber(double v, int significant = 4);

// ---------------------------------------------------------------------------------------------
// ROC

struct RocPoint {
  double fpr = 0.0, tpr = 0.0;
};

/// Area under a ROC curve by trapezoids over the points sorted by (fpr, tpr); no end points are
/// added. Fewer than two points: 0.
double trapezoidAuc(std::vector<RocPoint> points);

// ---------------------------------------------------------------------------------------------
// SVG plots (svg.cpp). Each returns one <svg> element with class "tm-plot" (plus spec.css_class)
// and id spec.id; every series is one <path class="tm-series"> (data-series = its name), bars are
// <rect class="tm-bar">, the legend entries <text class="tm-legend">.

struct Series {
  std::string name;
  std::vector<double> x, y;  ///< same length; non-finite points break a line / are left out
};

struct PlotSpec {
  std::string id, title, x_label, y_label;
  std::string css_class;  ///< extra classes of the <svg>, e.g. "tm-roc"
  int width = 460, height = 300;
  bool markers = false;      ///< dots (scatter) instead of lines
  bool unit_square = false;  ///< x and y fixed to [0, 1], square, a dashed diagonal (ROC)
  size_t max_points = 4000;  ///< a longer series is thinned to every k-th point (last kept)
};

/// Line (or scatter) plot of several series with axes, 1-2-5 ticks, grid and legend.
std::string svgLinePlot(const std::vector<Series>& series, const PlotSpec& spec);

/// Horizontal bar chart (label, value); values must be >= 0 (negatives drawn as 0).
std::string svgBarChart(const std::vector<std::pair<std::string, double>>& bars, const PlotSpec& spec);

/// "Nice" tick values covering [lo, hi] (about `target` of them, steps 1, 2, 5 x 10^k).
std::vector<double> niceTicks(double lo, double hi, int target = 5);

// ---------------------------------------------------------------------------------------------
// The report

struct ReportOptions {
  std::string title;                        ///< page title; empty: "terramap report: <dir name>"
  int max_depth = 3;                        ///< folders below DIR scanned (0: DIR only)
  uint64_t max_picture_bytes = 8ull << 20;  ///< larger pictures are skipped with a note
  size_t max_table_rows = 200;              ///< rows shown of a CSV table (then a note)
  size_t max_files_listed = 200;            ///< other files listed per folder
  std::vector<std::string> exclude;         ///< paths never read (the report's own output)
  std::string generated_at;                 ///< shown in the header when not empty
  /// Throws terramap::Error on a bad value.
  void validate() const;
};

struct ReportStats {
  size_t json = 0, csv = 0, params = 0, pictures = 0, pictures_skipped = 0, plots = 0, other = 0;
};

/// Scans `dir` (recursively up to options.max_depth; hidden files and folders and symlinked
/// folders are left out) and returns the page: per folder, in name order,
///  - *.json: key/value tables (one a top-level object, nested keys dotted), arrays of objects as
///    tables, arrays of 4+ numbers as line plots, an object "timings_ms" of numbers as a bar chart
///    ("total" in its title);
///  - PNG / JPEG (by content) embedded as data: URIs, thumbnails that open full size on a click
///    (a CSS toggle of the same <img>: the data is in the page once); larger than
///    max_picture_bytes: a note;
///  - *.csv: columns classifier,threshold,fpr,tpr: a ROC plot, one curve a classifier, AUC by
///    trapezoids in the legend; a numeric `frame` column: each other numeric column against frame;
///    otherwise a table of the first max_table_rows rows and plots of each numeric column against
///    the first one (dots unless it never decreases);
///  - params.yaml / *.params.yaml: key/value tables; 3 or more in a folder (a batch run): one table
///    of the values that differ, one of those all share;
///  - every other file listed (path, size) at the end. JSON / CSV files above 64 MB are listed too.
/// Throws FileError on a file it cannot read or parse.
std::string renderReport(const std::string& dir, const ReportOptions& options = {},
                         ReportStats* stats = nullptr);

}  // namespace terramap::report
