// terramap report DIR [--output REPORT.html]: one self-contained HTML page (inline SVG plots,
// pictures as data: URIs, no script, no network) from the CSV / JSON / params.yaml / PNG / JPEG
// outputs of a run folder.
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <string>

#include "cli.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "terramap/core/error.hpp"
#include "terramap/core/timer.hpp"
#include "terramap/io/io.hpp"
#include "terramap/report/report.hpp"

namespace terramap::app {

namespace {

std::string utcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[64];
  std::strftime(b, sizeof b, "%Y-%m-%d %H:%M UTC", &tm);
  return b;
}

}  // namespace

cli::Args reportArgs() {
  cli::Args a("report", "DIR [--output REPORT.html] [options]",
              "Turns the outputs of a run folder into one self-contained HTML page that reads offline\n"
              "(no script, no network): every *.json becomes a section (key/value tables, arrays of numbers\n"
              "as line plots, a \"timings_ms\" object as a bar chart, arrays of objects as tables); every\n"
              "*.csv a section (classifier,threshold,fpr,tpr: ROC curves with the AUC by trapezoids; a\n"
              "`frame` column: each numeric column plotted against frame; otherwise a table of the first\n"
              "rows and plots of the numeric columns); params.yaml / *.params.yaml a table; PNG / JPEG\n"
              "pictures are embedded at full size (shown as thumbnails; click for full size). Folders\n"
              "are scanned down to --max-depth levels; hidden files are left out. Bad input (malformed\n"
              "JSON, a ragged CSV) is an error naming the file and line; no page is written then.");
  a.positional("DIR", "the run folder");
  a.option("output", "REPORT.html", "the page to write (default DIR/report.html); .html or .htm");
  a.option("title", "TEXT", "page title (default \"terramap report: <folder name>\")");
  a.option("max-depth", "N", "folder levels below DIR that are scanned", "3");
  a.option("max-picture-mb", "MB", "pictures larger than this are not embedded (a note says so)", "8");
  a.option("max-rows", "N", "rows shown of a CSV table", "200");
  return a;
}

int cmdReport(int argc, char** argv) {
  cli::Args a = reportArgs();
  if (!a.parse(argc, argv)) return 0;

  const std::string dir = a.positionals()[0];
  if (dir.empty()) throw cli::UsageError("DIR is empty");
  report::ReportOptions opt;
  opt.title = a.str("title");
  opt.max_depth = a.integer("max-depth");
  if (opt.max_depth < 0 || opt.max_depth > 32)
    throw cli::UsageError("--max-depth must be in [0, 32], got " + a.str("max-depth"));
  const double mb = a.num("max-picture-mb");
  if (!(mb > 0.0) || mb > 4096.0) throw cli::UsageError("--max-picture-mb must be in (0, 4096], got " + a.str("max-picture-mb"));
  opt.max_picture_bytes = uint64_t(mb * 1024.0 * 1024.0);
  const int rows = a.integer("max-rows");
  if (rows < 1) throw cli::UsageError("--max-rows must be >= 1, got " + a.str("max-rows"));
  opt.max_table_rows = size_t(rows);
  opt.generated_at = utcNow();

  std::error_code ec;
  if (!std::filesystem::exists(dir, ec)) throw FileError(dir, "no such folder");
  if (!std::filesystem::is_directory(dir, ec)) throw FileError(dir, "not a folder");
  const std::string out =
      a.has("output") ? a.str("output") : (std::filesystem::path(dir) / "report.html").string();
  if (out.empty()) throw cli::UsageError("--output is empty");
  const std::string ext = lowerExt(out);
  if (ext != ".html" && ext != ".htm")
    throw cli::UsageError("--output must end in .html or .htm, got '" + out + "'");
  opt.exclude.push_back(out);

  io::OutputSet outs;
  outs.stage(out);
  Timer t;
  report::ReportStats st;
  const std::string html = report::renderReport(dir, opt, &st);
  const double render_ms = t.lap();
  outs.write(out, [&](const std::string& f) { io::writeTextFile(f, html); });
  outs.commit();
  std::printf("report: %zu JSON, %zu CSV, %zu parameter file(s), %zu picture(s)%s, %zu plot(s), %zu other file(s) -> %s "
              "(%.1f MB); %.0f ms (render %.0f, write %.0f)\n",
              st.json, st.csv, st.params, st.pictures,
              st.pictures_skipped ? (" (" + std::to_string(st.pictures_skipped) + " not embedded)").c_str() : "",
              st.plots, st.other, out.c_str(), double(html.size()) / (1024.0 * 1024.0), render_ms + t.ms(), render_ms,
              t.ms());
  return 0;
}

}  // namespace terramap::app
