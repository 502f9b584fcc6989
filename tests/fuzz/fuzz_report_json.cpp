// libFuzzer harness: JSON files through terramap::report::parseJson (strict RFC 8259, as
// `terramap report` reads summary.json and the like) and compactJson of the result; then the
// report page of a folder holding only that file (terramap::report::renderReport: key/value
// tables, tables of object arrays, plots of number arrays, the timings_ms bar chart), which must
// accept every JSON file parseJson accepts.
#include <filesystem>

#include "fuzz_util.hpp"
#include "terramap/io/io.hpp"
#include "terramap/report/report.hpp"

namespace {

/// <workDir>/report_json: the folder rendered (the input is its only file).
const std::string& folder() {
  static const std::string d = [] {
    const std::string dir = terramap::fuzz::workDir() + "/report_json";
    std::filesystem::create_directories(dir);
    return dir;
  }();
  return d;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace terramap;
  folder();
  const std::string path = fuzz::writeInput(data, size, ".json", "report_json/summary");
  bool accepted = false;
  fuzz::run([&] {
    const report::JsonValue v = report::parseJson(io::readTextFile(path), path);
    fuzz::expect(report::compactJson(v, 400).size() <= 403, "compactJson is longer than max_chars + \"...\"");
    accepted = true;
  });
  const fuzz::Outcome page = fuzz::run([&] { (void)report::renderReport(folder()); }, false);
  fuzz::expect(!accepted || page == fuzz::Outcome::kAccepted, "renderReport refuses a JSON file parseJson accepts");
  return 0;
}
