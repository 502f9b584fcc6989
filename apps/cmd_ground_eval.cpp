// terramap ground-eval: metrics of ground labels against truth.
#include <cstdio>

#include "commands.hpp"
#include "common.hpp"
#include "terramap/core/error.hpp"
#include "terramap/io/io.hpp"
#include "terramap/learning/metrics.hpp"
#include "terramap/pipeline/ground.hpp"

namespace terramap::app {

cli::Args groundEvalArgs() {
  cli::Args a("ground-eval", "--pred P --truth T [--scan S] [options]",
              "Scores predicted ground labels (a .label file, or a .pcd/.ply with a label field, as\n"
              "written by 'terramap ground'; 1 = ground, anything else = not ground) against truth:\n"
              "a .label file of class ids (with --ground-classes), field:NAME of the scan, or an ISPRS\n"
              "ground-point .pcd (needs --scan). With --scan also prints the column analysis of Zhou\n"
              "et al. Table I (what the column-minimum filter keeps).");
  a.option("pred", "P", "predicted labels");
  a.option("truth", "T", "truth");
  a.option("scan", "S", "the scan (needed for field:NAME, ISPRS truth and the column analysis)");
  a.option("column-size", "M", "column edge for the column analysis (m)", "0.5");
  addTruthOptions(a, "0");
  return a;
}

int cmdGroundEval(int argc, char** argv) {
  cli::Args a = groundEvalArgs();
  if (!a.parse(argc, argv)) return 0;
  if (!a.has("pred") || !a.has("truth")) throw cli::UsageError("--pred and --truth are required");
  ColumnGridParams cp;
  cp.cell_size = a.num("column-size");
  try { cp.validate(); } catch (const Error& e) { throw cli::UsageError(e.what()); }
  const std::string pred_path = a.str("pred"), truth_spec = a.str("truth");
  const std::string pext = lowerExt(pred_path);
  std::vector<uint32_t> pred;
  if (pext == ".label") {
    pred = io::readLabelFile(pred_path);
  } else if (pext == ".las") {  // `ground --output X.las`: ASPRS classification, 2 = ground
    pred = io::readScanField(pred_path, "classification");
    for (uint32_t& v : pred) v = v == 2 ? 1u : 0u;
  } else {
    pred = io::readScanField(pred_path, "label");
  }
  Scan scan;
  const bool have_scan = a.has("scan");
  if (have_scan) {
    scan = io::readScan(a.str("scan"));
    if (scan.size() != pred.size())
      throw FileError(pred_path, std::to_string(pred.size()) + " labels, scan has " + std::to_string(scan.size()) + " points");
  } else if (truth_spec.rfind("field:", 0) == 0 || lowerExt(truth_spec) != ".label") {
    throw cli::UsageError("--scan is needed with truth '" + truth_spec + "'");
  }
  const std::vector<uint32_t> truth = loadTruth(a, truth_spec, have_scan ? a.str("scan") : "", pred.size());
  const BinaryMetrics m = binaryMetrics(pred, truth);
  if (m.total() == 0)
    throw FileError(truth_spec, "no point is left to evaluate (every point is ignored)");
  size_t unclassified = 0;
  for (size_t k = 0; k < pred.size(); ++k) unclassified += (pred[k] == kUnclassified && truth[k] <= 1);
  std::printf("points %zu, evaluated %zu, ignored %zu, predicted not classified among evaluated %zu\n",
              pred.size(), m.total(), m.ignored, unclassified);
  std::printf("TP %zu  FP %zu  TN %zu  FN %zu\n", m.tp, m.fp, m.tn, m.fn);
  std::printf("precision %.4f  recall %.4f  F1 %.4f  accuracy %.4f\n", m.precision(), m.recall(), m.f1(), m.accuracy());
  std::printf("Type I %.2f %%  Type II %.2f %%  total error %.2f %%\n", 100 * m.typeI(), 100 * m.typeII(), 100 * m.totalError());
  if (have_scan) {
    const ColumnAnalysis c = analyzeColumns(scan, truth, cp);
    std::printf("column analysis (Zhou et al. Table I), %.2f m columns:\n", cp.cell_size);
    std::printf("  points %zu  columns %zu  only-ground %zu  only-non-ground %zu  both/ground-selected %zu  "
                "both/non-ground-selected %zu  accuracy-of-both %.2f %%  (no truth %zu)\n",
                c.points, c.columns, c.only_ground, c.only_non_ground, c.both_ground_selected,
                c.both_non_ground_selected, 100 * c.accuracyBoth(), c.no_truth);
  }
  return 0;
}

}  // namespace terramap::app
