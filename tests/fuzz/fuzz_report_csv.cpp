// libFuzzer harness: CSV files through terramap::report::parseCsv (as `terramap report` reads
// roc.csv, frames.csv, training.csv) and parseCell on every cell; then the report page of a
// folder holding only that file (terramap::report::renderReport: ROC curves and AUC, plots
// against `frame`, tables and column plots), which may refuse it (a ROC rate outside [0, 1])
// with a terramap::Error only.
#include <filesystem>

#include "fuzz_util.hpp"
#include "terramap/io/io.hpp"
#include "terramap/report/report.hpp"

namespace {

/// <workDir>/report_csv: the folder rendered (the input is its only file).
const std::string& folder() {
  static const std::string d = [] {
    const std::string dir = terramap::fuzz::workDir() + "/report_csv";
    std::filesystem::create_directories(dir);
    return dir;
  }();
  return d;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace terramap;
  folder();
  const std::string path = fuzz::writeInput(data, size, ".csv", "report_csv/table");
  fuzz::run([&] {
    const report::CsvTable t = report::parseCsv(io::readTextFile(path), path);
    fuzz::expect(t.lines.size() == t.rows.size(), "parseCsv: one line number a row");
    for (size_t r = 0; r < t.rows.size(); ++r) {
      fuzz::expect(t.rows[r].size() == t.header.size(), "parseCsv returned a ragged row");
      fuzz::expect(t.lines[r] >= 2 && (r == 0 || t.lines[r] > t.lines[r - 1]), "parseCsv: row lines not increasing");
      double v;
      for (const std::string& cell : t.rows[r]) (void)report::parseCell(cell, v);
    }
  });
  fuzz::run([&] { (void)report::renderReport(folder()); }, false);
  return 0;
}
