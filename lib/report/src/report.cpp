// The report page: scans a run folder and turns each output into a section (see report.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <system_error>

#include "terramap/core/error.hpp"
#include "terramap/core/parse.hpp"
#include "terramap/io/io.hpp"
#include "terramap/report/report.hpp"

namespace terramap::report {

namespace fs = std::filesystem;

namespace {

/// JSON and CSV files above this size are listed, not parsed.
constexpr uint64_t kMaxTextBytes = 64ull << 20;
/// Items of an array of scalars shown in a table cell.
constexpr size_t kMaxInlineItems = 24;
/// Plots of one CSV (one a numeric column).
constexpr size_t kMaxCsvPlots = 12;
/// Rows of a key/value table before it is split into side-by-side tables.
constexpr size_t kKvChunk = 18;

const char* const kCss = R"CSS(
:root{--fg:#1d232a;--muted:#5f6b76;--line:#dde3e8;--bg:#f3f5f7;--card:#fff;--accent:#1f6fb4}
*{box-sizing:border-box}
body{margin:0;background:var(--bg);color:var(--fg);font:14px/1.45 system-ui,-apple-system,"Segoe UI",Roboto,sans-serif}
header.top{background:#1d2a36;color:#fff;padding:18px 28px 14px}
header.top h1{margin:0;font-size:21px;font-weight:600;word-break:break-all}
header.top .meta{margin:4px 0 0;color:#b8c4cf;font-size:12.5px;word-break:break-all}
nav.toc{margin-top:10px;display:flex;flex-wrap:wrap;gap:6px}
nav.toc a{color:#dbe7f1;background:#2c3e4f;border-radius:4px;padding:2px 8px;text-decoration:none;font-size:12px}
nav.toc a:hover{background:#3b5368}
main{max-width:1320px;margin:0 auto;padding:10px 24px 40px}
section.folder>h2{font-size:16px;margin:22px 0 10px;padding-bottom:4px;border-bottom:2px solid var(--line);color:#33414e;word-break:break-all}
.card{background:var(--card);border:1px solid var(--line);border-radius:8px;padding:14px 16px 12px;margin:0 0 16px;box-shadow:0 1px 2px rgba(0,0,0,.04)}
.card h3{margin:0;font-size:15px;word-break:break-all}
.card .sub{color:var(--muted);font-size:12px;margin:1px 0 10px}
.row{display:flex;flex-wrap:wrap;gap:14px;align-items:flex-start;margin:6px 0}
.block{break-inside:avoid;margin:0 0 12px}
table{border-collapse:collapse;font-size:12.5px}
table caption{caption-side:top;text-align:left;font-weight:600;padding:0 0 3px;color:#33414e;font-size:12.5px}
th,td{border-bottom:1px solid #edf0f2;padding:2px 10px 2px 6px;text-align:left;vertical-align:top}
th{background:#f5f7f9;font-weight:600;position:sticky;top:0;white-space:nowrap}
td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
table.kv td.k{color:var(--muted);white-space:nowrap}
table.kv td.v{max-width:420px;word-break:break-word}
table.kv td.v.num{text-align:left}
.scroll{max-height:380px;overflow:auto;border:1px solid var(--line);border-radius:6px;display:inline-block;max-width:100%}
.note{color:#7a5200;background:#fff7e6;border:1px solid #f0d7a0;border-radius:4px;padding:3px 8px;font-size:12.5px;display:inline-block;margin:4px 0}
details{margin:6px 0 0}
details>summary{cursor:pointer;color:var(--accent);font-size:12.5px;margin:2px 0 6px}
svg.tm-plot{border:1px solid var(--line);border-radius:6px;background:#fff;max-width:100%;height:auto}
.gallery{display:grid;grid-template-columns:repeat(auto-fill,minmax(260px,1fr));gap:14px;align-items:start}
figure.pic{margin:0;min-width:0}
figure.pic label{display:block}
figure.pic img{max-width:100%;height:auto;display:block;border:1px solid var(--line);border-radius:4px;cursor:zoom-in;background:#fafafa}
figure.pic figcaption{font-size:12px;color:var(--muted);margin-top:3px;word-break:break-all}
figure.pic figcaption b{color:var(--fg);font-weight:600}
input.zoom{display:none}
input.zoom:checked+.frame{position:fixed;inset:0;z-index:10;overflow:auto;background:rgba(12,16,20,.93);padding:16px;cursor:zoom-out}
input.zoom:checked+.frame img{max-width:none;margin:0 auto;border:0;cursor:zoom-out}
.frame{display:block}
footer{color:var(--muted);font-size:12px;text-align:center;padding:0 0 24px}
)CSS";

std::string lower(std::string s) {
  for (char& c : s)
    if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
  return s;
}

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string humanSize(uint64_t bytes) {
  char b[48];
  if (bytes < 1024) std::snprintf(b, sizeof b, "%llu B", static_cast<unsigned long long>(bytes));
  else if (bytes < (1ull << 20)) std::snprintf(b, sizeof b, "%.1f KB", double(bytes) / 1024.0);
  else if (bytes < (1ull << 30)) std::snprintf(b, sizeof b, "%.1f MB", double(bytes) / double(1ull << 20));
  else std::snprintf(b, sizeof b, "%.2f GB", double(bytes) / double(1ull << 30));
  return b;
}

std::string plural(size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

std::string E(std::string_view s) { return htmlEscape(s); }

enum class Kind { Json, Csv, Params, Picture, Other };

Kind kindOf(const std::string& name) {
  const std::string l = lower(name);
  if (endsWith(l, ".json")) return Kind::Json;
  if (endsWith(l, ".csv")) return Kind::Csv;
  if (l == "params.yaml" || endsWith(l, ".params.yaml")) return Kind::Params;
  if (endsWith(l, ".png") || endsWith(l, ".jpg") || endsWith(l, ".jpeg")) return Kind::Picture;
  return Kind::Other;
}

struct FileEntry {
  fs::path path;     ///< as reached from DIR (used in error messages)
  std::string rel;   ///< relative to DIR, '/' separated
  std::string name;  ///< file name
  uint64_t size = 0;
  Kind kind = Kind::Other;
};

struct Folder {
  std::string rel;  ///< "" for DIR itself
  std::vector<FileEntry> files;
};

std::string canonicalOrSelf(const fs::path& p) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(p, ec);
  return (ec ? p : c).lexically_normal().string();
}

void collect(const fs::path& dir, const std::string& rel, int depth, const ReportOptions& opt,
             const std::set<std::string>& excluded, std::vector<Folder>& out) {
  std::error_code ec;
  fs::directory_iterator it(dir, fs::directory_options::none, ec);
  if (ec) throw FileError(dir.string(), "cannot list the folder: " + ec.message());
  std::vector<fs::directory_entry> entries;
  for (; it != fs::directory_iterator(); it.increment(ec)) {
    if (ec) throw FileError(dir.string(), "cannot list the folder: " + ec.message());
    entries.push_back(*it);
  }
  std::sort(entries.begin(), entries.end(),
            [](const fs::directory_entry& a, const fs::directory_entry& b) { return a.path().filename() < b.path().filename(); });
  Folder f;
  f.rel = rel;
  std::vector<std::pair<fs::path, std::string>> subdirs;
  for (const auto& e : entries) {
    const std::string name = e.path().filename().string();
    if (name.empty() || name[0] == '.') continue;  // hidden files, terramap's temporaries
    const bool link = e.is_symlink(ec);
    const bool is_dir = e.is_directory(ec);
    if (is_dir) {
      if (!link && depth < opt.max_depth) subdirs.emplace_back(e.path(), rel.empty() ? name : rel + "/" + name);
      continue;
    }
    if (!e.is_regular_file(ec)) continue;  // FIFOs, sockets, devices, dangling links
    if (excluded.count(canonicalOrSelf(e.path()))) continue;
    FileEntry fe;
    fe.path = e.path();
    fe.name = name;
    fe.rel = rel.empty() ? name : rel + "/" + name;
    fe.size = e.file_size(ec);
    if (ec) throw FileError(e.path().string(), "cannot read its size: " + ec.message());
    fe.kind = kindOf(name);
    f.files.push_back(std::move(fe));
  }
  if (!f.files.empty()) out.push_back(std::move(f));
  for (const auto& [p, r] : subdirs) collect(p, r, depth + 1, opt, excluded, out);
}

/// The page being built.
struct Page {
  explicit Page(const ReportOptions& o) : opt(o) {}
  const ReportOptions& opt;
  std::string body;
  std::vector<std::pair<std::string, std::string>> toc;  ///< anchor, label
  ReportStats stats;
  std::vector<const FileEntry*> others;  ///< files of no kind above, of every folder
  int next_id = 0;
  std::string newId(const std::string& prefix) { return prefix + "-" + std::to_string(++next_id); }
};

std::string note(const std::string& text) { return "<p class=\"note\">" + E(text) + "</p>"; }

// --------------------------------------------------------------------------------------------
// Tables

struct KvRow {
  std::string key, value;
  bool num = false;
};

std::string kvTable(const std::string& caption, const std::vector<KvRow>& rows, size_t from, size_t to) {
  std::string h = "<table class=\"kv\">";
  if (!caption.empty()) h += "<caption>" + E(caption) + "</caption>";
  for (size_t i = from; i < to; ++i)
    h += "<tr><td class=\"k\">" + E(rows[i].key) + "</td><td class=\"v" + (rows[i].num ? " num" : "") + "\">" +
         E(rows[i].value) + "</td></tr>";
  return h + "</table>";
}

/// Key/value tables as blocks; a long one is split into side-by-side tables of kKvChunk rows.
std::string kvBlocks(const std::string& caption, const std::vector<KvRow>& rows) {
  std::string h;
  const size_t chunks = (rows.size() + kKvChunk - 1) / kKvChunk;
  const size_t per = chunks ? (rows.size() + chunks - 1) / chunks : 0;
  for (size_t c = 0; c < chunks; ++c) {
    const size_t from = c * per, to = std::min(rows.size(), from + per);
    h += "<div class=\"block\">" + kvTable(c == 0 ? caption : (caption.empty() ? "" : caption + " (cont.)"), rows, from, to) +
         "</div>";
  }
  return h;
}

std::string dataTable(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows,
                      const std::vector<bool>& numeric, size_t max_rows, const std::string& caption = "") {
  std::string h = "<div class=\"scroll\"><table class=\"data\">";
  if (!caption.empty()) h += "<caption>" + E(caption) + "</caption>";
  h += "<thead><tr>";
  for (size_t c = 0; c < header.size(); ++c)
    h += "<th" + std::string(c < numeric.size() && numeric[c] ? " class=\"num\"" : "") + ">" +
         E(header[c].empty() ? "(column " + std::to_string(c + 1) + ")" : header[c]) + "</th>";
  h += "</tr></thead><tbody>";
  const size_t n = std::min(rows.size(), max_rows);
  for (size_t r = 0; r < n; ++r) {
    h += "<tr>";
    for (size_t c = 0; c < rows[r].size(); ++c)
      h += std::string(c < numeric.size() && numeric[c] ? "<td class=\"num\">" : "<td>") + E(rows[r][c]) + "</td>";
    h += "</tr>";
  }
  h += "</tbody></table></div>";
  if (rows.size() > n)
    h += "<br>" + note("showing the first " + std::to_string(n) + " of " + std::to_string(rows.size()) + " rows");
  return h;
}

// --------------------------------------------------------------------------------------------
// JSON

std::string scalarText(const JsonValue& v) {
  switch (v.type) {
    case JsonValue::Type::Null: return "null";
    case JsonValue::Type::Bool: return v.boolean ? "true" : "false";
    case JsonValue::Type::Number: return v.text;
    case JsonValue::Type::String: return v.text;
    default: return compactJson(v, 400);
  }
}

struct JsonLayout {
  std::vector<std::string> tables;     ///< key/value blocks
  std::vector<std::string> plots;      ///< svg
  std::vector<std::string> subtables;  ///< tables of arrays of objects
};

bool allScalars(const JsonValue& a) {
  return std::all_of(a.items.begin(), a.items.end(), [](const JsonValue& v) { return v.isScalar(); });
}
bool allNumbers(const JsonValue& a) {
  return std::all_of(a.items.begin(), a.items.end(), [](const JsonValue& v) { return v.isNumber(); });
}
bool allObjects(const JsonValue& a) {
  return !a.items.empty() && std::all_of(a.items.begin(), a.items.end(),
                                         [](const JsonValue& v) { return v.type == JsonValue::Type::Object; });
}

std::string lastKey(const std::string& full) {
  const auto dot = full.rfind('.');
  return dot == std::string::npos ? full : full.substr(dot + 1);
}

std::string timingChart(Page& P, const std::string& full, const JsonValue& obj) {
  std::vector<std::pair<std::string, double>> bars;
  const JsonValue* total = nullptr;
  for (const auto& [k, v] : obj.members) {
    if (k == "total") total = &v;
    else bars.emplace_back(k, v.number);
  }
  PlotSpec spec;
  spec.id = P.newId("plot");
  spec.css_class = "tm-timings";
  spec.title = full + (total ? " (total " + formatNumber(total->number, 5) + " ms)" : "");
  spec.x_label = "milliseconds";
  spec.width = 520;
  ++P.stats.plots;
  return svgBarChart(bars, spec);
}

std::string arrayPlot(Page& P, const std::string& full, const JsonValue& a) {
  Series s;
  s.name = full;
  for (size_t i = 0; i < a.items.size(); ++i) s.x.push_back(double(i)), s.y.push_back(a.items[i].number);
  PlotSpec spec;
  spec.id = P.newId("plot");
  spec.css_class = "tm-array";
  spec.title = full;
  spec.x_label = "index";
  spec.width = 360;
  spec.height = 220;
  spec.markers = a.items.size() <= 1;
  ++P.stats.plots;
  return svgLinePlot({s}, spec);
}

std::string objectArrayTable(const Page& P, const std::string& full, const JsonValue& a) {
  std::vector<std::string> header;
  std::map<std::string, size_t> index;
  for (const auto& item : a.items)
    for (const auto& m : item.members)
      if (!index.count(m.first) && header.size() < 40) index[m.first] = header.size(), header.push_back(m.first);
  std::vector<std::vector<std::string>> rows;
  std::vector<bool> numeric(header.size(), true);
  for (const auto& item : a.items) {
    std::vector<std::string> r(header.size());
    std::vector<bool> seen(header.size(), false);
    for (const auto& m : item.members) {
      auto it = index.find(m.first);
      if (it == index.end()) continue;
      r[it->second] = m.second.isScalar() ? scalarText(m.second) : compactJson(m.second, 160);
      seen[it->second] = true;
      if (!m.second.isNumber()) numeric[it->second] = false;
    }
    rows.push_back(std::move(r));
  }
  return "<div class=\"block\">" +
         dataTable(header, rows, numeric, P.opt.max_table_rows, full + " (" + plural(a.items.size(), "row", "rows") + ")") +
         "</div>";
}

void flatten(Page& P, const JsonValue& v, const std::string& rel, const std::string& full, std::vector<KvRow>& rows,
             JsonLayout& L) {
  if (v.isScalar()) {
    rows.push_back({rel, scalarText(v), v.isNumber()});
    return;
  }
  if (v.type == JsonValue::Type::Array) {
    if (v.items.empty()) {
      rows.push_back({rel, "[]", false});
    } else if (allScalars(v)) {
      std::string text;
      for (size_t i = 0; i < v.items.size() && i < kMaxInlineItems; ++i) text += (i ? ", " : "") + scalarText(v.items[i]);
      if (v.items.size() > kMaxInlineItems) text += ", ... (" + std::to_string(v.items.size()) + " items)";
      rows.push_back({rel, text, false});
      if (allNumbers(v) && v.items.size() >= 4) L.plots.push_back(arrayPlot(P, full, v));
    } else if (allObjects(v)) {
      L.subtables.push_back(objectArrayTable(P, full, v));
    } else {
      rows.push_back({rel, compactJson(v, 400), false});
    }
    return;
  }
  // Object.
  if (v.members.empty()) {
    rows.push_back({rel, "{}", false});
    return;
  }
  if (lastKey(full) == "timings_ms" &&
      std::all_of(v.members.begin(), v.members.end(), [](const auto& m) { return m.second.isNumber(); })) {
    L.plots.push_back(timingChart(P, full, v));
    return;
  }
  for (const auto& [k, m] : v.members)
    flatten(P, m, rel.empty() ? k : rel + "." + k, full.empty() ? k : full + "." + k, rows, L);
}

std::string jsonBody(Page& P, const JsonValue& root) {
  JsonLayout L;
  if (root.type == JsonValue::Type::Object) {
    std::vector<KvRow> top;
    std::vector<std::pair<std::string, std::vector<KvRow>>> groups;
    for (const auto& [k, m] : root.members) {
      if (m.type == JsonValue::Type::Object && !m.members.empty() && k != "timings_ms") {
        std::vector<KvRow> rows;
        for (const auto& [k2, m2] : m.members) flatten(P, m2, k2, k + "." + k2, rows, L);
        if (!rows.empty()) groups.emplace_back(k, std::move(rows));
      } else {
        flatten(P, m, k, k, top, L);
      }
    }
    if (!top.empty()) L.tables.push_back(kvBlocks("", top));
    for (const auto& [k, rows] : groups) L.tables.push_back(kvBlocks(k, rows));
  } else {
    std::vector<KvRow> rows;
    flatten(P, root, "(value)", "value", rows, L);
    if (!rows.empty()) L.tables.push_back(kvBlocks("", rows));
  }
  std::string h;
  if (!L.tables.empty()) {
    h += "<div class=\"row\">";
    for (const auto& t : L.tables) h += t;
    h += "</div>";
  }
  if (!L.subtables.empty() || !L.plots.empty()) {
    h += "<div class=\"row\">";
    for (const auto& t : L.subtables) h += t;
    for (const auto& p : L.plots) h += p;
    h += "</div>";
  }
  return h;
}

// --------------------------------------------------------------------------------------------
// CSV

struct Column {
  bool numeric = false;
  std::vector<double> values;  ///< one a row (NaN for empty cells)
};

Column numericColumn(const CsvTable& t, size_t c) {
  Column col;
  col.values.resize(t.rows.size(), std::numeric_limits<double>::quiet_NaN());
  size_t finite = 0;
  for (size_t r = 0; r < t.rows.size(); ++r) {
    const std::string& cell = t.rows[r][c];
    if (cell.empty()) continue;
    double v;
    if (!parseCell(cell, v)) return Column{};
    col.values[r] = v;
    if (std::isfinite(v)) ++finite;
  }
  col.numeric = finite > 0;
  return col;
}

std::string columnName(const CsvTable& t, size_t c) {
  return t.header[c].empty() ? "(column " + std::to_string(c + 1) + ")" : t.header[c];
}

std::string csvBody(Page& P, const CsvTable& t, const std::string& path) {
  std::vector<Column> cols;
  std::vector<bool> numeric;
  for (size_t c = 0; c < t.header.size(); ++c) {
    cols.push_back(numericColumn(t, c));
    numeric.push_back(cols.back().numeric);
  }
  std::string h;
  const int ci = t.column("classifier"), fi = t.column("fpr"), ti = t.column("tpr"), thi = t.column("threshold");
  const int frame = t.column("frame");

  auto rawTable = [&](bool collapsed) {
    const std::string table = dataTable(t.header, t.rows, numeric, P.opt.max_table_rows);
    if (!collapsed) return table;
    return "<details><summary>data (" + plural(t.rows.size(), "row", "rows") + ")</summary>" + table + "</details>";
  };

  if (ci >= 0 && fi >= 0 && ti >= 0 && thi >= 0) {
    // ROC: one curve per classifier, in order of appearance.
    std::vector<std::string> names;
    std::map<std::string, std::vector<RocPoint>> pts;
    for (size_t r = 0; r < t.rows.size(); ++r) {
      RocPoint p;
      for (auto [idx, dst] : {std::pair<int, double*>{fi, &p.fpr}, {ti, &p.tpr}}) {
        const std::string& cell = t.rows[r][size_t(idx)];
        if (!parseDouble(cell, *dst) || *dst < 0.0 || *dst > 1.0)
          throw FileError(path, "line " + std::to_string(t.lines[r]) + ": " + t.header[size_t(idx)] + " " +
                                    describeBadNumber(cell) + " is not a number in [0, 1]");
      }
      const std::string& name = t.rows[r][size_t(ci)];
      if (!pts.count(name)) names.push_back(name);
      pts[name].push_back(p);
    }
    std::vector<Series> series;
    std::vector<std::vector<std::string>> auc_rows;
    for (const auto& n : names) {
      const double auc = trapezoidAuc(pts[n]);
      char b[32];
      std::snprintf(b, sizeof b, "%.4f", auc);
      Series s;
      s.name = (n.empty() ? std::string("(unnamed)") : n) + " (AUC " + b + ")";
      for (const auto& p : pts[n]) s.x.push_back(p.fpr), s.y.push_back(p.tpr);
      series.push_back(std::move(s));
      auc_rows.push_back({n, std::to_string(pts[n].size()), b});
    }
    PlotSpec spec;
    spec.id = P.newId("plot");
    spec.css_class = "tm-roc";
    spec.title = "ROC";
    spec.x_label = "false positive rate";
    spec.y_label = "true positive rate";
    spec.unit_square = true;
    spec.width = 440;
    spec.height = 440;
    ++P.stats.plots;
    h += "<div class=\"row\">" + svgLinePlot(series, spec) + "<div class=\"block\">" +
         dataTable({"classifier", "points", "AUC (trapezoids)"}, auc_rows, {false, true, true}, 1000) + "</div></div>";
    h += rawTable(true);
    return h;
  }

  if (frame >= 0 && numeric[size_t(frame)]) {
    std::string plots;
    size_t n = 0, skipped = 0;
    for (size_t c = 0; c < t.header.size(); ++c) {
      if (int(c) == frame || !numeric[c]) continue;
      if (n >= kMaxCsvPlots) {
        ++skipped;
        continue;
      }
      Series s;
      s.name = columnName(t, c);
      s.x = cols[size_t(frame)].values;
      s.y = cols[c].values;
      PlotSpec spec;
      spec.id = P.newId("plot");
      spec.css_class = "tm-vs-frame";
      spec.title = columnName(t, c);
      spec.x_label = "frame";
      spec.width = 400;
      spec.height = 240;
      spec.markers = t.rows.size() == 1;
      plots += svgLinePlot({s}, spec);
      ++n;
      ++P.stats.plots;
    }
    if (!plots.empty()) h += "<div class=\"row\">" + plots + "</div>";
    if (skipped) h += note(std::to_string(skipped) + " more numeric column(s) not plotted");
    h += rawTable(true);
    return h;
  }

  h += rawTable(false);
  std::vector<size_t> nums;
  for (size_t c = 0; c < t.header.size(); ++c)
    if (numeric[c]) nums.push_back(c);
  if (nums.size() >= 2) {
    const size_t xc = nums[0];
    // Lines when x never decreases, dots otherwise.
    bool monotone = true;
    double last = -std::numeric_limits<double>::infinity();
    for (double v : cols[xc].values) {
      if (!std::isfinite(v)) continue;
      if (v < last) monotone = false;
      last = v;
    }
    std::string plots;
    size_t n = 0;
    for (size_t k = 1; k < nums.size() && n < kMaxCsvPlots; ++k, ++n) {
      Series s;
      s.name = columnName(t, nums[k]);
      s.x = cols[xc].values;
      s.y = cols[nums[k]].values;
      PlotSpec spec;
      spec.id = P.newId("plot");
      spec.css_class = "tm-csv";
      spec.title = columnName(t, nums[k]) + " against " + columnName(t, xc);
      spec.x_label = columnName(t, xc);
      spec.width = 400;
      spec.height = 240;
      spec.markers = !monotone || t.rows.size() == 1;
      spec.max_points = spec.markers ? 3000 : 4000;
      plots += svgLinePlot({s}, spec);
      ++P.stats.plots;
    }
    h += "<div class=\"row\">" + plots + "</div>";
    if (nums.size() - 1 > n) h += note(std::to_string(nums.size() - 1 - n) + " more numeric column(s) not plotted");
  }
  return h;
}

// --------------------------------------------------------------------------------------------
// params.yaml

std::vector<KvRow> paramsRows(const std::string& text) {
  std::vector<KvRow> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    const size_t colon = line.find(": ");
    KvRow r;
    if (colon != std::string::npos) {
      r.key = line.substr(0, colon);
      r.value = line.substr(colon + 2);
    } else if (line.back() == ':') {
      r.key = line.substr(0, line.size() - 1);
    } else {
      r.value = line;
    }
    double d;
    r.num = parseCell(r.value, d);
    rows.push_back(std::move(r));
  }
  return rows;
}

// --------------------------------------------------------------------------------------------
// Pictures

struct PictureInfo {
  const char* mime = nullptr;
  int width = 0, height = 0;
};

PictureInfo pictureInfo(const std::string& bytes) {
  PictureInfo info;
  const auto b = [&](size_t i) { return uint32_t(static_cast<unsigned char>(bytes[i])); };
  if (bytes.size() >= 24 && bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0) {
    info.mime = "image/png";
    if (bytes.compare(12, 4, "IHDR") == 0) {
      info.width = int(b(16) << 24 | b(17) << 16 | b(18) << 8 | b(19));
      info.height = int(b(20) << 24 | b(21) << 16 | b(22) << 8 | b(23));
    }
  } else if (bytes.size() >= 4 && b(0) == 0xFF && b(1) == 0xD8 && b(2) == 0xFF) {
    info.mime = "image/jpeg";
    size_t i = 2;
    while (i + 9 < bytes.size()) {
      if (b(i) != 0xFF) break;
      const uint32_t m = b(i + 1);
      if (m == 0xFF) {
        ++i;
        continue;
      }
      const size_t len = size_t(b(i + 2) << 8 | b(i + 3));
      if (m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC) {
        info.height = int(b(i + 5) << 8 | b(i + 6));
        info.width = int(b(i + 7) << 8 | b(i + 8));
        break;
      }
      if (len < 2) break;
      i += 2 + len;
    }
  }
  return info;
}

// --------------------------------------------------------------------------------------------

std::string cardOpen(Page& P, const FileEntry& f, const std::string& what) {
  const std::string id = P.newId("sec");
  P.toc.emplace_back(id, f.rel);
  return "<article class=\"card\" id=\"" + id + "\"><h3>" + E(f.name) + "</h3><p class=\"sub\">" + E(f.rel) +
         " &middot; " + E(what) + " &middot; " + E(humanSize(f.size)) + "</p>";
}

std::string readText(const FileEntry& f) { return io::readTextFile(f.path.string()); }

/// Several parameter files of one folder (a batch run: one a item) in one card: the values that
/// all share as a key/value table, the others as a table with one row a file.
std::string paramsGroupCard(Page& P, const Folder& folder, const std::string& dir_label,
                            const std::vector<const FileEntry*>& files) {
  std::vector<std::string> keys;
  std::map<std::string, size_t> index;
  std::vector<std::map<std::string, KvRow>> values;
  for (const FileEntry* f : files) {
    std::map<std::string, KvRow> m;
    for (auto& r : paramsRows(readText(*f))) {
      if (!index.count(r.key)) index[r.key] = keys.size(), keys.push_back(r.key);
      m[r.key] = r;
    }
    values.push_back(std::move(m));
    ++P.stats.params;
  }
  std::vector<KvRow> same;
  std::vector<std::string> differ;
  for (const auto& k : keys) {
    bool all = true;
    for (const auto& m : values) {
      auto it = m.find(k);
      auto first = values[0].find(k);
      if (it == m.end() || first == values[0].end() || it->second.value != first->second.value) all = false;
    }
    if (all) same.push_back(values[0].at(k));
    else differ.push_back(k);
  }
  const std::string id = P.newId("sec");
  const std::string where = folder.rel.empty() ? dir_label : folder.rel + "/";
  P.toc.emplace_back(id, (folder.rel.empty() ? std::string() : folder.rel + "/") + "parameters");
  std::string h = "<article class=\"card\" id=\"" + id + "\"><h3>parameters of " +
                  E(plural(files.size(), "file", "files")) + "</h3><p class=\"sub\">" + E(where) + " &middot; " +
                  E(files.front()->name) + " ... " + E(files.back()->name) + "</p>";
  if (!differ.empty()) {
    std::vector<std::string> header = {"file"};
    std::vector<bool> numeric = {false};
    for (const auto& k : differ) header.push_back(k), numeric.push_back(true);
    std::vector<std::vector<std::string>> rows;
    for (size_t i = 0; i < files.size(); ++i) {
      std::vector<std::string> r = {files[i]->name};
      for (size_t c = 0; c < differ.size(); ++c) {
        auto it = values[i].find(differ[c]);
        r.push_back(it == values[i].end() ? std::string() : it->second.value);
        if (it == values[i].end() || !it->second.num) numeric[c + 1] = false;
      }
      rows.push_back(std::move(r));
    }
    h += "<div class=\"block\">" + dataTable(header, rows, numeric, P.opt.max_table_rows, "differing values") + "</div>";
  }
  if (!same.empty())
    h += "<div class=\"row\">" + kvBlocks("the same in all " + std::to_string(files.size()) + " files", same) + "</div>";
  return h + "</article>";
}

void renderFolder(Page& P, const Folder& folder, const std::string& dir_label) {
  std::string h;  // the folder's cards
  std::vector<const FileEntry*> pictures, others;
  for (const auto& f : folder.files) {
    if (f.kind == Kind::Picture) pictures.push_back(&f);
    else if (f.kind == Kind::Other) others.push_back(&f);
  }
  // One card a JSON / CSV / parameter file; a text file too large to parse is only listed.
  auto textSections = [&](std::initializer_list<Kind> kinds) {
    for (const Kind kind : kinds)
      for (const auto& f : folder.files) {
        if (f.kind != kind) continue;
        if (f.size > kMaxTextBytes) {
          others.push_back(&f);
          continue;
        }
        if (kind == Kind::Json) {
          const JsonValue v = parseJson(readText(f), f.path.string());
          h += cardOpen(P, f, "JSON") + jsonBody(P, v) + "</article>";
          ++P.stats.json;
        } else if (kind == Kind::Csv) {
          const CsvTable t = parseCsv(readText(f), f.path.string());
          h += cardOpen(P, f, "CSV, " + plural(t.rows.size(), "row", "rows") + ", " +
                                  plural(t.header.size(), "column", "columns")) +
               csvBody(P, t, f.path.string()) + "</article>";
          ++P.stats.csv;
        } else {
          const auto rows = paramsRows(readText(f));
          h += cardOpen(P, f, "parameters") + "<div class=\"row\">" + kvBlocks("", rows) + "</div></article>";
          ++P.stats.params;
        }
      }
  };
  // Summaries first, then the pictures, then the tables.
  textSections({Kind::Json});
  if (!pictures.empty()) {
    const std::string id = P.newId("sec");
    const std::string label = (folder.rel.empty() ? std::string() : folder.rel + "/") + "pictures";
    P.toc.emplace_back(id, label);
    h += "<article class=\"card\" id=\"" + id + "\"><h3>pictures</h3><p class=\"sub\">" +
         E(folder.rel.empty() ? dir_label : folder.rel + "/") + " &middot; " +
         E(plural(pictures.size(), "picture", "pictures")) + " &middot; click one for full size, again to close</p>";
    std::string notes, gallery;
    for (const FileEntry* f : pictures) {
      if (f->size > P.opt.max_picture_bytes) {
        notes += note(f->rel + ": " + humanSize(f->size) + ", above the " + humanSize(P.opt.max_picture_bytes) +
                      " limit of embedded pictures: not embedded");
        ++P.stats.pictures_skipped;
        continue;
      }
      const std::string bytes = readText(*f);
      const PictureInfo info = pictureInfo(bytes);
      if (!info.mime) {
        notes += note(f->rel + ": not a PNG or JPEG file (by its content): not embedded");
        ++P.stats.pictures_skipped;
        continue;
      }
      const std::string dims =
          info.width > 0 ? std::to_string(info.width) + " x " + std::to_string(info.height) + " px, " : std::string();
      gallery += "<figure class=\"pic\"><label><input type=\"checkbox\" class=\"zoom\"><span class=\"frame\"><img src=\"data:" +
                 std::string(info.mime) + ";base64," + base64(bytes) + "\" alt=\"" + E(f->rel) + "\" title=\"" +
                 E(f->rel) + "\"></span></label><figcaption><b>" + E(f->name) + "</b> &middot; " + E(dims) +
                 E(humanSize(f->size)) + "</figcaption></figure>";
      ++P.stats.pictures;
    }
    if (!gallery.empty()) h += "<div class=\"gallery\">" + gallery + "</div>";
    h += notes + "</article>";
  }

  textSections({Kind::Csv});
  // Parameter files: one card each, or (batch runs: 3 or more in a folder) one card comparing them.
  std::vector<const FileEntry*> params;
  for (const auto& f : folder.files)
    if (f.kind == Kind::Params && f.size <= kMaxTextBytes) params.push_back(&f);
  if (params.size() >= 3) {
    for (const auto& f : folder.files)
      if (f.kind == Kind::Params && f.size > kMaxTextBytes) others.push_back(&f);
    h += paramsGroupCard(P, folder, dir_label, params);
  } else {
    textSections({Kind::Params});
  }
  P.others.insert(P.others.end(), others.begin(), others.end());
  if (h.empty()) return;  // only other files: listed at the end
  P.body += "<section class=\"folder\" id=\"" + P.newId("folder") + "\"><h2>" +
            E(folder.rel.empty() ? dir_label : folder.rel + "/") + "</h2>" + h + "</section>";
}

/// One card listing every file of no kind above (models, scans, labels), by path.
void renderOthers(Page& P) {
  if (P.others.empty()) return;
  std::sort(P.others.begin(), P.others.end(), [](const FileEntry* a, const FileEntry* b) { return a->rel < b->rel; });
  const std::string id = P.newId("sec");
  P.toc.emplace_back(id, "other files");
  std::string h = "<section class=\"folder\"><h2>other files</h2><article class=\"card\" id=\"" + id +
                  "\"><p class=\"sub\">" + E(plural(P.others.size(), "file", "files")) +
                  " not shown above (models, scans, labels, ...)</p>";
  std::vector<std::vector<std::string>> rows;
  for (const FileEntry* f : P.others) {
    rows.push_back({f->rel, humanSize(f->size)});
    ++P.stats.other;
  }
  h += dataTable({"file", "size"}, rows, {false, true}, P.opt.max_files_listed) + "</article></section>";
  P.body += h;
}

}  // namespace

void ReportOptions::validate() const {
  require(max_depth >= 0 && max_depth <= 32, "report: max_depth must be in [0, 32], got " + std::to_string(max_depth));
  require(max_picture_bytes >= 1, "report: max_picture_bytes must be >= 1");
  require(max_table_rows >= 1, "report: max_table_rows must be >= 1");
  require(max_files_listed >= 1, "report: max_files_listed must be >= 1");
}

std::string renderReport(const std::string& dir, const ReportOptions& options, ReportStats* stats) {
  options.validate();
  std::error_code ec;
  if (!fs::exists(dir, ec)) throw FileError(dir, "no such folder");
  if (!fs::is_directory(dir, ec)) throw FileError(dir, "not a folder");
  std::set<std::string> excluded;
  for (const auto& e : options.exclude) excluded.insert(canonicalOrSelf(e));

  std::vector<Folder> folders;
  collect(fs::path(dir), "", 0, options, excluded, folders);

  fs::path norm = fs::path(dir).lexically_normal();
  std::string dir_name = norm.filename().string();
  if (dir_name.empty()) dir_name = norm.parent_path().filename().string();
  if (dir_name.empty() || dir_name == ".") dir_name = canonicalOrSelf(dir);
  const std::string dir_label = dir_name + "/";

  Page P(options);
  for (const auto& f : folders) renderFolder(P, f, dir_label);
  renderOthers(P);

  const std::string title = options.title.empty() ? "terramap report: " + dir_name : options.title;
  std::string html;
  html.reserve(P.body.size() + 8192);
  html += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
          "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; img-src data:; style-src 'unsafe-inline'\">\n"
          "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
          "<meta name=\"generator\" content=\"terramap report\">\n<title>" +
          E(title) + "</title>\n<style>" + kCss + "</style>\n</head>\n<body>\n";
  html += "<header class=\"top\"><h1>" + E(title) + "</h1><p class=\"meta\">" + E(canonicalOrSelf(dir));
  if (!options.generated_at.empty()) html += " &middot; generated " + E(options.generated_at);
  const ReportStats& s = P.stats;
  html += " &middot; " + E(plural(s.json, "JSON file", "JSON files")) + ", " + E(plural(s.csv, "CSV file", "CSV files")) +
          ", " + E(plural(s.params, "parameter file", "parameter files")) + ", " +
          E(plural(s.pictures, "picture", "pictures")) + ", " + E(plural(s.plots, "plot", "plots")) + "</p>";
  if (!P.toc.empty()) {
    html += "<nav class=\"toc\">";
    for (const auto& [id, label] : P.toc) html += "<a href=\"#" + id + "\">" + E(label) + "</a>";
    html += "</nav>";
  }
  html += "</header>\n<main>\n";
  if (folders.empty()) html += note("no outputs found in " + dir);
  html += P.body;
  html += "\n</main>\n<footer>written by terramap report &middot; self-contained: no script, no network</footer>\n</body>\n</html>\n";
  if (stats) *stats = P.stats;
  return html;
}

}  // namespace terramap::report
