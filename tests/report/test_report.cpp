// terramap report: the JSON and CSV parsers, HTML escaping, base64, AUC, the SVG plots, the page
// of a fixture run folder, the command, and (when Debian's chromium is installed) the page as a
// browser renders it: the dumped DOM holds the plots and pictures, the screenshot is not blank.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <regex>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "terramap/core/error.hpp"
#include "terramap/io/image.hpp"
#include "terramap/io/io.hpp"
#include "terramap/report/report.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;
using namespace terramap;
using namespace terramap::report;

namespace {

size_t count(const std::string& hay, const std::string& needle) {
  size_t n = 0;
  for (size_t p = hay.find(needle); p != std::string::npos; p = hay.find(needle, p + needle.size())) ++n;
  return n;
}

/// The message of the FileError that f() throws ("" when it throws none).
template <class F>
std::string fileErrorOf(F&& f) {
  try {
    f();
  } catch (const FileError& e) {
    return e.what();
  }
  return "";
}

struct RunResult {
  int status = -1;
  std::string out, err;
};

/// Runs a shell command; stdout and stderr captured through files.
RunResult run(const std::string& cmd, const std::string& scratch) {
  const std::string o = scratch + "/.run.out", e = scratch + "/.run.err";
  RunResult r;
  const int st = std::system((cmd + " >'" + o + "' 2>'" + e + "' </dev/null").c_str());
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.out = io::readTextFile(o);
  r.err = io::readTextFile(e);
  fs::remove(o);
  fs::remove(e);
  return r;
}

/// The chromium executable, or "" when it is not installed.
std::string findChromium() {
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser"})
    if (fs::exists(p)) return p;
  return "";
}

// ---------------------------------------------------------------------------------------------
// The fixture: a small run folder.

const char* kSummary = R"({
  "command": "online",
  "note": "<b>\"bold\"</b> & 'quoted'",
  "frames": 4,
  "accuracy": [0.5, 0.75, 0.8, 0.9, 0.95],
  "timings_ms": {"learn": 120.5, "classify": 40, "total": 160.5},
  "svm": {"C": 10, "cv": [{"C": 1, "accuracy": 0.8}, {"C": 10, "accuracy": 0.9}]}
})";

void writeFixture(const fs::path& d) {
  fs::create_directories(d / "frames");
  io::writeTextFile((d / "roc.csv").string(),
                    "classifier,threshold,fpr,tpr\n"
                    "good,inf,0,0\ngood,0.5,0,1\ngood,-inf,1,1\n"
                    "chance,inf,0,0\nchance,-inf,1,1\n");
  io::writeTextFile((d / "frames.csv").string(),
                    "frame,EAFP,EAFN,EAF,retrained,training_size,accuracy,ms\n"
                    "0,0.1,0.2,0.15,1,100,0.80,12.5\n"
                    "1,0.08,0.1,0.09,0,100,0.85,11\n"
                    "2,0.05,0.07,0.06,1,180,0.90,13\n"
                    "3,0.04,0.05,0.045,0,180,0.93,12\n");
  io::writeTextFile((d / "summary.json").string(), kSummary);
  io::writeTextFile((d / "params.yaml").string(), "command: online\nsmoothing: 31\nhaar_sizes: [9, 21, 33]\n");
  cv::Mat img(48, 64, CV_8UC3);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) img.at<cv::Vec3b>(y, x) = cv::Vec3b(uint8_t(x * 4), uint8_t(y * 5), 128);
  io::writeImage((d / "frames" / "000000.png").string(), img);
  io::writeTextFile((d / "frames" / "results.csv").string(), "item,error\nscan a,0.25\nscan <b>,0.5\n");
  // Left out: hidden files, folders deeper than 3 levels.
  io::writeTextFile((d / ".hidden.json").string(), "{not json");
  fs::create_directories(d / "a" / "b" / "c" / "d");
  io::writeTextFile((d / "a" / "b" / "c" / "d" / "deep.json").string(), "{broken");
  io::writeTextFile((d / "a" / "b" / "c" / "ok.json").string(), "{\"depth\": 3}");
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// JSON

TEST(ReportJson, ParsesValuesStringsAndNumbers) {
  const JsonValue v = parseJson(
      "\xEF\xBB\xBF {\"s\": \"a\\\"b\\\\c\\/d\\b\\f\\n\\r\\t\\u00e9\\ud83d\\ude00\", \"n\": [-0, 1.5e3, 0.25, 1E-5, 12],"
      " \"t\": true, \"f\": false, \"z\": null, \"o\": {}, \"a\": [], \"u\": \"\xC3\xA9\"}\n",
      "x.json");
  ASSERT_EQ(v.type, JsonValue::Type::Object);
  ASSERT_EQ(v.members.size(), 8u);
  EXPECT_EQ(v.members[0].first, "s");  // file order kept
  EXPECT_EQ(v.members[7].first, "u");
  EXPECT_EQ(v.find("s")->text, "a\"b\\c/d\b\f\n\r\t\xC3\xA9\xF0\x9F\x98\x80");
  const JsonValue& n = *v.find("n");
  ASSERT_EQ(n.items.size(), 5u);
  EXPECT_EQ(n.items[0].number, 0.0);
  EXPECT_TRUE(std::signbit(n.items[0].number));
  EXPECT_EQ(n.items[1].number, 1500.0);
  EXPECT_EQ(n.items[1].text, "1.5e3");  // the literal as written
  EXPECT_EQ(n.items[3].number, 1e-5);
  EXPECT_TRUE(v.find("t")->boolean);
  EXPECT_EQ(v.find("f")->type, JsonValue::Type::Bool);
  EXPECT_FALSE(v.find("f")->boolean);
  EXPECT_EQ(v.find("z")->type, JsonValue::Type::Null);
  EXPECT_EQ(v.find("o")->type, JsonValue::Type::Object);
  EXPECT_EQ(v.find("a")->type, JsonValue::Type::Array);
  EXPECT_EQ(v.find("u")->text, "\xC3\xA9");
  EXPECT_EQ(v.find("missing"), nullptr);
  EXPECT_EQ(parseJson("42", "x.json").number, 42.0);
  EXPECT_EQ(parseJson(" \"top\" ", "x.json").text, "top");
  EXPECT_EQ(compactJson(parseJson("{\"a\": [1, \"x\", null]}", "x.json")), "{\"a\": [1, \"x\", null]}");
  EXPECT_EQ(compactJson(parseJson("[1111, 2222, 3333]", "x.json"), 8), "[1111, 2...");
}

TEST(ReportJson, ParsesWhatSelfsupWrites) {
  // The selfsup summary of the README (writer: apps/vision_common.cpp Json).
  const std::string text =
      "{\n  \"command\": \"selfsup\",\n  \"image_size\": [\n    1920,\n    1200],\n  \"svm\": {\n"
      "    \"cv\": [\n      {\n        \"C\": 1,\n        \"gamma\": 0.1,\n        \"accuracy\": 0.8866666667\n"
      "      }]\n  },\n  \"timings_ms\": {\n    \"ground\": 84.874052,\n    \"total\": 14023.92233\n  }\n}\n";
  const JsonValue v = parseJson(text, "summary.json");
  EXPECT_EQ(v.find("image_size")->items[1].number, 1200.0);
  EXPECT_DOUBLE_EQ(v.find("svm")->find("cv")->items[0].find("accuracy")->number, 0.8866666667);
  EXPECT_DOUBLE_EQ(v.find("timings_ms")->find("total")->number, 14023.92233);
}

TEST(ReportJson, RefusesBadInputNamingFileLineAndColumn) {
  struct Case {
    std::string text, where, problem;
  };
  const std::vector<Case> cases = {
      {"", "line 1, column 1", "empty file"},
      {"   \n  ", "line 2, column 3", "empty file"},
      {"{\"a\": 1,}", "line 1, column 9", "trailing comma"},
      {"[1, 2,]", "line 1, column 7", "trailing comma"},
      {"{'a': 1}", "line 1, column 2", "double-quoted key"},
      {"['a']", "line 1, column 2", "double quotes"},
      {"{\"a\" 1}", "line 1, column 6", "expected ':'"},
      {"{\"a\": 1 \"b\": 2}", "line 1, column 9", "expected ',' or '}'"},
      {"[1 2]", "line 1, column 4", "expected ',' or ']'"},
      {"01", "line 1, column 1", "leading zeros"},
      {"1.", "line 1, column 3", "after the decimal point"},
      {".5", "line 1, column 1", "a value was expected"},
      {"+1", "line 1, column 1", "a value was expected"},
      {"-", "line 1, column 2", "a digit was expected"},
      {"1e", "line 1, column 3", "exponent"},
      {"0x10", "line 1, column 2", "in a number"},
      {"NaN", "line 1, column 1", "a value was expected"},
      {"-Infinity", "line 1, column 2", "a digit was expected"},
      {"[1e400]", "line 1, column 2", "out of range"},
      {"[1e-400]", "line 1, column 2", "out of range"},
      {"\"abc", "line 1, column 1", "unterminated string"},
      {"\"a\tb\"", "line 1, column 3", "control character"},
      {"\"\\x\"", "line 1, column 2", "unknown escape"},
      {"\"\\u12G4\"", "line 1, column 6", "four hex digits"},
      {"\"\\ud800\"", "line 1, column 2", "without its low surrogate"},
      {"\"\\ud800\\u0041\"", "line 1, column 2", "without its low surrogate"},
      {"\"\\udc00\"", "line 1, column 2", "unpaired low surrogate"},
      {"\"\xFF\"", "line 1, column 2", "invalid UTF-8"},
      {"\"\xC0\xAF\"", "line 1, column 2", "invalid UTF-8"},           // overlong '/'
      {"\"\xED\xA0\x80\"", "line 1, column 2", "invalid UTF-8"},       // an encoded surrogate
      {"{\"a\": 1, \"a\": 2}", "line 1, column 10", "duplicate key \"a\""},
      {"[1] 2", "line 1, column 5", "after the JSON value"},
      {"{} /* c */", "line 1, column 4", "after the JSON value"},
      {"tru", "line 1, column 1", "unknown word"},
      {"truex", "line 1, column 5", "unknown word after 'true'"},
      {"nul", "line 1, column 1", "unknown word"},
      {"[", "line 1, column 2", "unexpected end of file"},
      {"{\"a\": [1, 2}", "line 1, column 12", "expected ',' or ']'"},
      {"{\n  \"a\": 1,\n  \"b\": ]\n}", "line 3, column 8", "a value was expected"},
      {"{\"\xC3\xA9\xC3\xA9\": x}", "line 1, column 8", "a value was expected"},  // columns count characters
      {std::string(300, '['), "line 1, column 258", "nesting deeper than 256"},
  };
  for (const auto& c : cases) {
    const std::string msg = fileErrorOf([&] { parseJson(c.text, "/run/summary.json"); });
    EXPECT_EQ(msg.rfind("/run/summary.json: " + c.where + ": ", 0), 0u) << "input: " << c.text << "\n got: " << msg;
    EXPECT_NE(msg.find(c.problem), std::string::npos) << "input: " << c.text << "\n got: " << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;  // one line
  }
  // Nesting up to the limit is fine.
  EXPECT_NO_THROW(parseJson(std::string(200, '[') + std::string(200, ']'), "x.json"));
}

// Keys can hold any character through escapes and an escape can be followed by any byte; the
// messages that quote them must stay one line (fuzz_report_json found these).
TEST(ReportJson, MessagesQuotingKeysAndEscapesHaveNoControlCharacters) {
  struct Case {
    std::string text, problem;
  };
  const std::vector<Case> cases = {
      {"[\"\\\x02q\"]", "unknown escape: '\\' followed by byte 0x02"},
      {"[\"\\\n\"]", "unknown escape: '\\' followed by byte 0x0A"},
      {"{\"a\\u000a\": 1, \"a\\n\": 2}", "duplicate key \"a\\x0a\""},
      {"{\"k\\r\\n\" 1}", "expected ':' after the key \"k\\x0d\\x0a\""},
      {"{\"" + std::string(70, 'k') + "\": 1, \"" + std::string(70, 'k') + "\": 2}",
       "duplicate key \"" + std::string(60, 'k') + "...\""},
  };
  for (const auto& c : cases) {
    const std::string msg = fileErrorOf([&] { parseJson(c.text, "/run/summary.json"); });
    EXPECT_NE(msg.find(c.problem), std::string::npos) << "got: " << msg;
    for (const char ch : msg) EXPECT_FALSE(static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) << msg;
  }
}

// ---------------------------------------------------------------------------------------------
// CSV

TEST(ReportCsv, ParsesQuotesCrlfAndBlankLines) {
  const CsvTable t = parseCsv("a,b,c\r\n1,\"x, \"\"y\"\"\",\r\n\n\"multi\nline\",2,3\n", "t.csv");
  ASSERT_EQ(t.header, (std::vector<std::string>{"a", "b", "c"}));
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[0], (std::vector<std::string>{"1", "x, \"y\"", ""}));
  EXPECT_EQ(t.rows[1][0], "multi\nline");
  EXPECT_EQ(t.lines, (std::vector<size_t>{2, 4}));
  EXPECT_EQ(t.column("c"), 2);
  EXPECT_EQ(t.column("d"), -1);
  EXPECT_TRUE(parseCsv("only\n", "t.csv").rows.empty());
}

TEST(ReportCsv, RefusesRaggedRowsAndBadQuotes) {
  EXPECT_EQ(fileErrorOf([] { parseCsv("a,b\n1,2\n\n3\n", "/r/t.csv"); }), "/r/t.csv: line 4: 1 field(s), the header has 2");
  EXPECT_EQ(fileErrorOf([] { parseCsv("a,b\n1,2,3\n", "/r/t.csv"); }), "/r/t.csv: line 2: 3 field(s), the header has 2");
  EXPECT_EQ(fileErrorOf([] { parseCsv("a,b\n1,\"2\n", "/r/t.csv"); }), "/r/t.csv: line 2: unterminated quoted field");
  EXPECT_EQ(fileErrorOf([] { parseCsv("a,b\n1,2\"x\n", "/r/t.csv"); }), "/r/t.csv: line 2: '\"' inside an unquoted field");
  EXPECT_EQ(fileErrorOf([] { parseCsv("a,b\n\"1\"x,2\n", "/r/t.csv"); }), "/r/t.csv: line 2: unexpected 'x' after a closing quote");
  EXPECT_EQ(fileErrorOf([] { parseCsv("\n\n", "/r/t.csv"); }), "/r/t.csv: empty CSV file (no header line)");
}

TEST(ReportCsv, NumericCellsAreStrict) {
  double v = 0;
  EXPECT_TRUE(parseCell("1.5", v));
  EXPECT_EQ(v, 1.5);
  EXPECT_TRUE(parseCell("-2e3", v));
  EXPECT_EQ(v, -2000.0);
  EXPECT_TRUE(parseCell("inf", v));
  EXPECT_TRUE(std::isinf(v) && v > 0);
  EXPECT_TRUE(parseCell("-Inf", v));
  EXPECT_TRUE(std::isinf(v) && v < 0);
  EXPECT_TRUE(parseCell("nan", v));
  EXPECT_TRUE(std::isnan(v));
  for (const char* bad : {"", " 1", "1 ", "0x10", "1e400", "1,5", "abc", "infx", "--1"}) {
    v = 7;
    EXPECT_FALSE(parseCell(bad, v)) << bad;
    EXPECT_EQ(v, 7) << bad;
  }
}

// ---------------------------------------------------------------------------------------------
// Text

TEST(ReportText, HtmlEscapeEscapesMarkupAndCleansBytes) {
  EXPECT_EQ(htmlEscape("<script>alert(\"x\")&'</script>"),
            "&lt;script&gt;alert(&quot;x&quot;)&amp;&#39;&lt;/script&gt;");
  EXPECT_EQ(htmlEscape("caf\xC3\xA9 \xE2\x9C\x93 \xF0\x9F\x98\x80"), "caf\xC3\xA9 \xE2\x9C\x93 \xF0\x9F\x98\x80");
  EXPECT_EQ(htmlEscape("a\tb\nc"), "a\tb\nc");
  EXPECT_EQ(htmlEscape(std::string("a\0b\x1b\x7f", 5)), "a\xEF\xBF\xBD" "b\xEF\xBF\xBD\xEF\xBF\xBD");
  EXPECT_EQ(htmlEscape("x\xFFy\xC3"), "x\xEF\xBF\xBDy\xEF\xBF\xBD");  // invalid and truncated UTF-8
  EXPECT_EQ(htmlEscape("\xC2\x85"), "\xEF\xBF\xBD");                   // C1 control
  EXPECT_EQ(htmlEscape("&amp;"), "&amp;amp;");                          // never "already escaped"
}

TEST(ReportText, Base64MatchesRfc4648) {
  const std::map<std::string, std::string> v = {{"", ""},         {"f", "Zg=="},         {"fo", "Zm8="},
                                                {"foo", "Zm9v"},  {"foob", "Zm9vYg=="},  {"fooba", "Zm9vYmE="},
                                                {"foobar", "Zm9vYmFy"}};
  for (const auto& [in, out] : v) EXPECT_EQ(base64(in), out) << in;
  EXPECT_EQ(base64(std::string("\x00\xFF\xFE", 3)), "AP/+");
}

TEST(ReportText, FormatNumber) {
  EXPECT_EQ(formatNumber(14023.92233), "14024");
  EXPECT_EQ(formatNumber(84.874052), "84.87");
  EXPECT_EQ(formatNumber(0.93891), "0.9389");
  EXPECT_EQ(formatNumber(0.5), "0.5");
  EXPECT_EQ(formatNumber(120), "120");
  EXPECT_EQ(formatNumber(-0.0), "0");
  EXPECT_EQ(formatNumber(1.5e-7), "1.5e-07");
  EXPECT_EQ(formatNumber(std::numeric_limits<double>::quiet_NaN()), "nan");
}

// ---------------------------------------------------------------------------------------------
// AUC

TEST(ReportAuc, TrapezoidsOverSortedPoints) {
  EXPECT_DOUBLE_EQ(trapezoidAuc({{0, 0}, {0, 1}, {1, 1}}), 1.0);
  EXPECT_DOUBLE_EQ(trapezoidAuc({{0, 0}, {1, 1}}), 0.5);
  EXPECT_DOUBLE_EQ(trapezoidAuc({{0, 0}, {0.5, 0.8}, {1, 1}}), 0.5 * 0.4 + 0.5 * 0.9);
  EXPECT_DOUBLE_EQ(trapezoidAuc({{1, 1}, {0.5, 0.8}, {0, 0}}), 0.65);  // order does not matter
  EXPECT_DOUBLE_EQ(trapezoidAuc({{1, 1}, {0, 1}, {0, 0}}), 1.0);      // vertical step: (0,0) before (0,1)
  EXPECT_DOUBLE_EQ(trapezoidAuc({{0, 0}, {1, 0}}), 0.0);
  EXPECT_DOUBLE_EQ(trapezoidAuc({{0.3, 0.7}}), 0.0);
  EXPECT_DOUBLE_EQ(trapezoidAuc({}), 0.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_DOUBLE_EQ(trapezoidAuc({{0, 0}, {nan, 0.5}, {1, 1}}), 0.5);
  // No end points are added: a curve that stops at fpr 0.5 has the area up to there.
  EXPECT_DOUBLE_EQ(trapezoidAuc({{0, 0}, {0, 1}, {0.5, 1}}), 0.5);
}

// ---------------------------------------------------------------------------------------------
// SVG

TEST(ReportSvg, NiceTicks) {
  const auto u = niceTicks(0, 1, 5);
  ASSERT_EQ(u.size(), 6u);
  for (size_t i = 0; i < u.size(); ++i) EXPECT_NEAR(u[i], 0.2 * double(i), 1e-12);
  const auto t = niceTicks(0, 14024, 5);
  ASSERT_EQ(t.size(), 8u);
  EXPECT_EQ(t.front(), 0);
  EXPECT_EQ(t[1], 2000);
  EXPECT_EQ(t.back(), 14000);
  const auto n = niceTicks(-0.37, 0.41, 4);
  EXPECT_DOUBLE_EQ(n.front(), -0.2);
  EXPECT_DOUBLE_EQ(n.back(), 0.4);
}

TEST(ReportSvg, RocPlotHasCurvesLegendAndExactPathData) {
  PlotSpec spec;
  spec.id = "roc1";
  spec.css_class = "tm-roc";
  spec.title = "ROC <test>";
  spec.unit_square = true;
  spec.width = 440;
  spec.height = 440;
  const std::vector<Series> s = {{"perfect (AUC 1.0000)", {0, 0, 1}, {0, 1, 1}}, {"a<b", {0, 1}, {0, 1}}};
  const std::string svg = svgLinePlot(s, spec);
  EXPECT_EQ(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"tm-plot tm-lines tm-roc\" id=\"roc1\"", 0), 0u);
  EXPECT_EQ(svg.substr(svg.size() - 6), "</svg>");
  // Plot area: left 58, top 30, a 366 px square: (0,0) -> (58, 396), (1,1) -> (424, 30).
  EXPECT_NE(svg.find("data-series=\"perfect (AUC 1.0000)\" d=\"M58 396L58 30L424 30\""), std::string::npos) << svg;
  EXPECT_NE(svg.find("data-series=\"a&lt;b\" d=\"M58 396L424 30\""), std::string::npos);
  EXPECT_EQ(count(svg, "class=\"tm-series\""), 2u);
  EXPECT_EQ(count(svg, "class=\"tm-legend\""), 2u);
  EXPECT_NE(svg.find(">perfect (AUC 1.0000)</text>"), std::string::npos);
  EXPECT_NE(svg.find("class=\"tm-diagonal\""), std::string::npos);
  EXPECT_NE(svg.find("ROC &lt;test&gt;"), std::string::npos);
  EXPECT_EQ(svg.find("<test>"), std::string::npos);
  EXPECT_NE(svg.find(">0.2</text>"), std::string::npos);  // tick labels
  EXPECT_NE(svg.find(">1.0</text>"), std::string::npos);
}

TEST(ReportSvg, LinesBreakAtNonFiniteValuesScatterUsesDotsLongSeriesAreThinned) {
  PlotSpec spec;
  spec.id = "p";
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::string lines = svgLinePlot({{"y", {0, 1, 2, 3}, {1, nan, 3, 4}}}, spec);
  const std::smatch m = [&] {
    std::smatch r;
    std::regex_search(lines, r, std::regex("class=\"tm-series\" data-series=\"y\" d=\"([^\"]*)\""));
    return r;
  }();
  ASSERT_EQ(m.size(), 2u);
  const std::string d = m[1];
  EXPECT_EQ(count(d, "M"), 2u) << d;  // the NaN breaks the line
  EXPECT_EQ(count(d, "L"), 1u) << d;
  EXPECT_EQ(count(lines, "class=\"tm-legend\""), 0u);  // one series: the title says it

  spec.markers = true;
  const std::string dots = svgLinePlot({{"y", {0, 1, 2}, {1, 2, 3}}}, spec);
  EXPECT_NE(dots.find("tm-scatter"), std::string::npos);
  EXPECT_EQ(count(dots, "h0"), 3u);

  spec.markers = false;
  spec.max_points = 100;
  Series big{"big", {}, {}};
  for (int i = 0; i < 10000; ++i) big.x.push_back(i), big.y.push_back(std::sin(i * 0.01));
  const std::string thin = svgLinePlot({big}, spec);
  const size_t segments = count(thin, "L");
  EXPECT_GE(segments, 99u);
  EXPECT_LE(segments, 101u);

  // Whole-number x (frames): no ticks between whole numbers.
  const std::string frames = svgLinePlot({{"acc", {0, 1, 2}, {0.5, 0.6, 0.7}}}, spec);
  EXPECT_EQ(frames.find(">0.5</text>"), std::string::npos);
  EXPECT_NE(frames.find(">2</text>"), std::string::npos);
  // No finite data: still a valid, empty plot.
  const std::string empty = svgLinePlot({{"e", {nan}, {nan}}}, spec);
  EXPECT_NE(empty.find("d=\"\""), std::string::npos);
}

TEST(ReportSvg, BarChartBarsScaleWithValues) {
  PlotSpec spec;
  spec.id = "t";
  spec.title = "timings";
  const std::string svg = svgBarChart({{"learn", 100.0}, {"classify", 50.0}, {"<io>", 0.0}}, spec);
  EXPECT_EQ(count(svg, "class=\"tm-bar\""), 3u);
  EXPECT_NE(svg.find("data-label=\"&lt;io&gt;\""), std::string::npos);
  std::regex w("class=\"tm-bar\" data-label=\"([^\"]*)\" x=\"[^\"]*\" y=\"[^\"]*\" width=\"([0-9.]+)\"");
  std::map<std::string, double> width;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), w); it != std::sregex_iterator(); ++it)
    width[(*it)[1]] = std::stod((*it)[2]);
  ASSERT_EQ(width.size(), 3u);
  EXPECT_NEAR(width["learn"], 2.0 * width["classify"], 1.0);
  EXPECT_LT(width["&lt;io&gt;"], 1.0);
  EXPECT_NE(svg.find(">100</text>"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// The page

TEST(ReportPage, FixtureFolderBecomesSections) {
  terramap::testing::TempDir tmp("report_page");
  writeFixture(tmp.path());
  ReportStats st;
  const std::string html = renderReport(tmp.path().string(), {}, &st);
  EXPECT_EQ(st.json, 2u);  // summary.json and a/b/c/ok.json (depth 3); not deep.json nor .hidden.json
  EXPECT_EQ(st.csv, 3u);
  EXPECT_EQ(st.params, 1u);
  EXPECT_EQ(st.pictures, 1u);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("http://") , html.find("http://www.w3.org/2000/svg"));  // no link but the SVG namespace
  EXPECT_NE(html.find("default-src 'none'"), std::string::npos);
  // ROC: one curve per classifier, the AUC in the legend.
  EXPECT_EQ(count(html, "tm-roc"), 1u);
  EXPECT_NE(html.find("data-series=\"good (AUC 1.0000)\""), std::string::npos);
  EXPECT_NE(html.find("data-series=\"chance (AUC 0.5000)\""), std::string::npos);
  // frames.csv: every numeric column but frame against frame.
  EXPECT_EQ(count(html, "tm-vs-frame"), 7u);
  EXPECT_NE(html.find("data-series=\"accuracy\""), std::string::npos);
  // summary.json: the timings bar chart (total in the title, not a bar), an array plot, the cv table.
  EXPECT_EQ(count(html, "class=\"tm-bar\""), 2u);
  EXPECT_NE(html.find("timings_ms (total 160.5 ms)"), std::string::npos);
  EXPECT_EQ(count(html, "tm-array"), 1u);
  EXPECT_NE(html.find("svm.cv (2 rows)"), std::string::npos);
  // Strings from files are escaped.
  EXPECT_NE(html.find("&lt;b&gt;&quot;bold&quot;&lt;/b&gt; &amp; &#39;quoted&#39;"), std::string::npos);
  EXPECT_EQ(html.find("<b>\"bold\""), std::string::npos);
  EXPECT_NE(html.find("scan &lt;b&gt;"), std::string::npos);
  // The picture, embedded whole.
  const std::string png = io::readTextFile((tmp.path() / "frames" / "000000.png").string());
  EXPECT_NE(html.find("<img src=\"data:image/png;base64," + base64(png) + "\""), std::string::npos);
  EXPECT_NE(html.find("64 x 48 px"), std::string::npos);
  // params.yaml as a table.
  EXPECT_NE(html.find("<td class=\"k\">smoothing</td><td class=\"v num\">31</td>"), std::string::npos);
  EXPECT_NE(html.find(">a/b/c/ok.json<"), std::string::npos);
  EXPECT_EQ(html.find("deep.json"), std::string::npos);
}

TEST(ReportPage, LargePicturesAreSkippedWithANote) {
  terramap::testing::TempDir tmp("report_big");
  cv::Mat img(40, 40, CV_8UC3, cv::Scalar(10, 200, 30));
  io::writeImage((tmp.path() / "big.png").string(), img);
  io::writeTextFile((tmp.path() / "fake.png").string(), "not a picture");
  ReportOptions opt;
  opt.max_picture_bytes = 20;
  ReportStats st;
  const std::string html = renderReport(tmp.path().string(), opt, &st);
  EXPECT_EQ(st.pictures, 0u);
  EXPECT_EQ(st.pictures_skipped, 2u);
  EXPECT_EQ(html.find("<img"), std::string::npos);
  EXPECT_NE(html.find("big.png: "), std::string::npos);
  EXPECT_NE(html.find("limit of embedded pictures: not embedded"), std::string::npos);
  opt.max_picture_bytes = 8u << 20;
  const std::string html2 = renderReport(tmp.path().string(), opt, &st);
  EXPECT_EQ(st.pictures, 1u);
  EXPECT_NE(html2.find("fake.png: not a PNG or JPEG file"), std::string::npos);
}

TEST(ReportPage, CsvTablesShowTheFirstRowsAndPlotNumericColumns) {
  terramap::testing::TempDir tmp("report_csv");
  std::string csv = "u,v,name\n";
  for (int i = 0; i < 250; ++i) csv += std::to_string(250 - i) + "," + std::to_string(i * i) + ",p" + std::to_string(i) + "\n";
  io::writeTextFile((tmp.path() / "training.csv").string(), csv);
  const std::string html = renderReport(tmp.path().string());
  EXPECT_NE(html.find("showing the first 200 of 250 rows"), std::string::npos);
  EXPECT_NE(html.find(">p199<"), std::string::npos);
  EXPECT_EQ(html.find(">p200<"), std::string::npos);
  EXPECT_EQ(count(html, "tm-csv"), 1u);                // v against u; name is not numeric
  EXPECT_NE(html.find("tm-plot tm-scatter tm-csv"), std::string::npos);  // u decreases: dots
}

TEST(ReportPage, ManyParameterFilesAreComparedInOneTable) {
  // A batch run: one OUT.params.yaml an item.
  terramap::testing::TempDir tmp("report_params");
  for (int i = 0; i < 4; ++i)
    io::writeTextFile((tmp.path() / ("00000" + std::to_string(i) + ".label.params.yaml")).string(),
                      "command: ground\ninput: scan" + std::to_string(i) + ".bin\nground_above: 0.3\n" +
                          (i == 2 ? "extra: <x>\n" : ""));
  ReportStats st;
  const std::string html = renderReport(tmp.path().string(), {}, &st);
  EXPECT_EQ(st.params, 4u);
  EXPECT_EQ(count(html, "<article class=\"card\""), 1u);
  EXPECT_NE(html.find("parameters of 4 files"), std::string::npos);
  EXPECT_NE(html.find("<caption>differing values</caption><thead><tr><th>file</th><th>input</th><th>extra</th></tr>"),
            std::string::npos);
  EXPECT_NE(html.find("<td>000002.label.params.yaml</td><td>scan2.bin</td><td>&lt;x&gt;</td>"), std::string::npos);
  EXPECT_NE(html.find("the same in all 4 files"), std::string::npos);
  EXPECT_NE(html.find("<td class=\"k\">ground_above</td><td class=\"v num\">0.3</td>"), std::string::npos);
}

TEST(ReportPage, BadFilesFailNamingFileAndLine) {
  terramap::testing::TempDir tmp("report_bad");
  io::writeTextFile((tmp.path() / "summary.json").string(), "{\n  \"a\": 1,\n}\n");
  const std::string p = (tmp.path() / "summary.json").string();
  EXPECT_EQ(fileErrorOf([&] { renderReport(tmp.path().string()); }), p + ": line 3, column 1: trailing comma in an object");
  fs::remove(p);
  io::writeTextFile((tmp.path() / "roc.csv").string(), "classifier,threshold,fpr,tpr\nx,1,0.5,0.5\nx,0,1.5,1\n");
  EXPECT_EQ(fileErrorOf([&] { renderReport(tmp.path().string()); }),
            (tmp.path() / "roc.csv").string() + ": line 3: fpr '1.5' is not a number in [0, 1]");
  EXPECT_EQ(fileErrorOf([&] { renderReport((tmp.path() / "none").string()); }), (tmp.path() / "none").string() + ": no such folder");
  ReportOptions bad;
  bad.max_depth = -1;
  EXPECT_THROW(renderReport(tmp.path().string(), bad), Error);
}

// ---------------------------------------------------------------------------------------------
// The command

TEST(ReportCommand, WritesTheDefaultPageAndFailsCleanly) {
  terramap::testing::TempDir tmp("report_cmd");
  const fs::path d = tmp.path() / "run";
  writeFixture(d);
  const std::string exe = TERRAMAP_EXE;
  RunResult r = run("'" + exe + "' report '" + d.string() + "'", tmp.path().string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("report: 2 JSON, 3 CSV, 1 parameter file(s), 1 picture(s)"), std::string::npos) << r.out;
  const std::string page = io::readTextFile((d / "report.html").string());
  EXPECT_NE(page.find("tm-roc"), std::string::npos);
  // Again: the page itself is not listed among the other files.
  r = run("'" + exe + "' report '" + d.string() + "' --title 'Run <1>'", tmp.path().string());
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string page2 = io::readTextFile((d / "report.html").string());
  EXPECT_EQ(page2.find(">report.html<"), std::string::npos);
  EXPECT_NE(page2.find("<title>Run &lt;1&gt;</title>"), std::string::npos);

  r = run("'" + exe + "' report '" + d.string() + "' --output '" + (tmp.path() / "x.txt").string() + "'", tmp.path().string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(".html or .htm"), std::string::npos) << r.err;
  r = run("'" + exe + "' report", tmp.path().string());
  EXPECT_EQ(r.status, 2);
  r = run("'" + exe + "' report --help", tmp.path().string());
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("usage: terramap report DIR"), std::string::npos);
  r = run("'" + exe + "' report '" + (tmp.path() / "nothing").string() + "'", tmp.path().string());
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "terramap report: " + (tmp.path() / "nothing").string() + ": no such folder\n");

  // A malformed JSON: one line naming the file and line; the previous page is left as it was.
  io::writeTextFile((d / "frames" / "bad.json").string(), "{\"a\": [1, 2}\n");
  const std::string out = (tmp.path() / "page.html").string();
  r = run("'" + exe + "' report '" + d.string() + "' --output '" + out + "'", tmp.path().string());
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "terramap report: " + (d / "frames" / "bad.json").string() +
                       ": line 1, column 12: expected ',' or ']' in an array, got '}'\n");
  EXPECT_FALSE(fs::exists(out));
  r = run("'" + exe + "' report '" + d.string() + "'", tmp.path().string());
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(io::readTextFile((d / "report.html").string()), page2);
  for (const auto& e : fs::directory_iterator(d)) EXPECT_NE(e.path().filename().string().rfind(".terramap-", 0), 0u);
}

// ---------------------------------------------------------------------------------------------
// In a browser (Debian's chromium, headless)

TEST(ReportBrowser, ChromiumRendersPlotsAndPictures) {
  const std::string chromium = findChromium();
  if (chromium.empty()) GTEST_SKIP() << "chromium is not installed (Debian package chromium; scripts/setup installs it)";
  terramap::testing::TempDir tmp("report_browser");
  const fs::path d = tmp.path() / "run";
  writeFixture(d);
  const std::string page = (d / "report.html").string();
  io::writeTextFile(page, renderReport(d.string()));
  const std::string base = "timeout 180 '" + chromium + "' --headless --disable-gpu --no-sandbox --no-first-run "
                           "--disable-extensions --user-data-dir='" + (tmp.path() / "profile").string() + "' ";
  const std::string url = "'file://" + fs::absolute(page).string() + "'";

  const RunResult dom = run(base + "--dump-dom " + url, tmp.path().string());
  ASSERT_EQ(dom.status, 0) << dom.err;
  const std::string& D = dom.out;
  ASSERT_NE(D.find("<svg"), std::string::npos) << D.substr(0, 2000);
  // The ROC plot with both curves; the dumped DOM keeps the path data as written.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(D, m, std::regex("<svg[^>]*class=\"tm-plot tm-lines tm-roc\"[^>]*id=\"(plot-[0-9]+)\"")));
  const std::string good = "class=\"tm-series\" data-series=\"good (AUC 1.0000)\" d=\"M58 396L58 30L424 30\"";
  EXPECT_NE(D.find(good), std::string::npos);
  EXPECT_NE(D.find("data-series=\"chance (AUC 0.5000)\" d=\"M58 396L424 30\""), std::string::npos);
  EXPECT_NE(D.find(">good (AUC 1.0000)</text>"), std::string::npos);
  // Accuracy against frame, and the other frame plots.
  EXPECT_EQ(count(D, "class=\"tm-plot tm-lines tm-vs-frame\""), 7u);
  EXPECT_TRUE(std::regex_search(D, std::regex("data-series=\"accuracy\" d=\"M[0-9.]+ [0-9.]+L[0-9.]+ [0-9.]+L[0-9.]+ [0-9.]+L[0-9.]+ [0-9.]+\"")));
  EXPECT_EQ(count(D, "class=\"tm-bar\""), 2u);
  EXPECT_EQ(count(D, "<img src=\"data:image/png;base64,"), 1u);
  EXPECT_EQ(count(D, "<script"), 0u);

  // A screenshot: the page is drawn (not blank), with the plots' colour in it.
  const std::string shot = (tmp.path() / "shot.png").string();
  const RunResult s = run(base + "--hide-scrollbars --window-size=1200,1600 --screenshot='" + shot + "' " + url,
                          tmp.path().string());
  ASSERT_EQ(s.status, 0) << s.err;
  const cv::Mat img = io::readColorImage(shot);
  ASSERT_EQ(img.cols, 1200);
  ASSERT_EQ(img.rows, 1600);
  std::map<uint32_t, size_t> colours;
  size_t blue = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      ++colours[uint32_t(p[0]) << 16 | uint32_t(p[1]) << 8 | p[2]];
      if (std::abs(p[0] - 0xb4) < 12 && std::abs(p[1] - 0x77) < 12 && std::abs(p[2] - 0x1f) < 12) ++blue;  // #1f77b4
    }
  size_t most = 0;
  for (const auto& c : colours) most = std::max(most, c.second);
  const double total = double(img.total());
  EXPECT_LT(double(most) / total, 0.9) << "the screenshot is (nearly) one colour";
  EXPECT_GT(colours.size(), 200u);
  EXPECT_GT(blue, 100u) << "no plot line or bar in the screenshot";
}
