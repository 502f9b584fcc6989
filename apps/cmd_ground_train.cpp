// terramap ground-train: train a ground model (linear SVM on f1..f8) from labelled scans: reads
// the scans and truths, runs trainGroundModel (and tuneGroundAbove), writes the model.
#include <cstdio>
#include <string>
#include <vector>

#include "commands.hpp"
#include "common.hpp"
#include "terramap/core/error.hpp"
#include "terramap/core/timer.hpp"
#include "terramap/io/io.hpp"
#include "terramap/pipeline/ground_train.hpp"

namespace terramap::app {

cli::Args groundTrainArgs() {
  cli::Args a("ground-train", "--scan S --labels L [--scan S --labels L ...] --output MODEL [options]",
              "Trains a ground model: the column minima of every scan, their features f1..f8 and their\n"
              "truth train a linear SVM (Zhou et al. 2012 sec. 5.4: C = 100). The model file stores the\n"
              "features, their scaling, the SVM and every pipeline parameter. --labels, one per --scan\n"
              "in the same order, is a .label file (class ids; with --ground-classes), field:NAME (a\n"
              "field of the scan, e.g. field:classification), or an ISPRS ground-point .pcd.");
  a.option("scan", "FILE", "training scan", "", true);
  a.option("labels", "TRUTH", "truth of the scan before it", "", true);
  addTruthOptions(a, "");
  a.option("output", "MODEL", "model file to write");
  a.option("name", "NAME", "model name stored in the file", "custom");
  addSettingOptions(a, GroundTrainParams::settings(), GroundTrainParams{});  // C, folds, max-samples, seed
  addUnitsOption(a);
  addGroundOverrideOptions(a, true);  // the settings stored in the model (defaults: GroundParams)
  a.option("tune-height", "LIST", "choose ground-above from these values (m) by the mean F1 of the whole pipeline on the training scans");
  return a;
}

int cmdGroundTrain(int argc, char** argv) {
  cli::Args a = groundTrainArgs();
  if (!a.parse(argc, argv)) return 0;
  const auto scans = a.all("scan"), labels = a.all("labels");
  if (scans.empty()) throw cli::UsageError("at least one --scan is needed");
  if (labels.size() != scans.size())
    throw cli::UsageError(std::to_string(scans.size()) + " --scan but " + std::to_string(labels.size()) + " --labels: give one --labels per --scan");
  if (!a.has("output")) throw cli::UsageError("--output is required");
  const std::string out = a.str("output");

  GroundParams P;
  applyGroundOverrides(a, P);
  GroundTrainParams tp;
  applySettingFlags(a, GroundTrainParams::settings(), tp);
  try {
    tp.validate();
  } catch (const Error& e) {
    throw cli::UsageError(e.what());
  }
  std::vector<double> tune;
  if (a.has("tune-height")) tune = cli::parseDoubleList("tune-height", a.str("tune-height"));
  try {
    if (!tune.empty()) checkGroundAboveCandidates(P, tune);
  } catch (const Error& e) {
    throw cli::UsageError("--tune-height " + a.str("tune-height") + ": " + e.what());
  }
  io::OutputSet outs;
  for (const auto& s : scans) outs.protect(s);
  for (const auto& l : labels) if (l.rfind("field:", 0) != 0) outs.protect(l);
  outs.stage(out);
  outs.stage(paramsYamlPath(out));

  Timer timer;
  std::vector<Scan> loaded;
  std::vector<std::vector<uint32_t>> truths;
  for (size_t k = 0; k < scans.size(); ++k) {
    const io::CloudUnits units = resolveUnits(a, scans[k], false);
    printUnitsNote("ground-train", scans[k], units);
    loaded.push_back(io::readScan(scans[k], readOptionsFor(units)));
    truths.push_back(loadTruth(a, labels[k], scans[k], loaded.back().size()));
  }
  std::vector<LabelledScan> labelled;
  for (size_t k = 0; k < scans.size(); ++k) labelled.push_back({&loaded[k], &truths[k]});
  const auto failed = [&scans](int scan, const std::string& message) -> Error {
    if (scan < 0) return Error(message);
    return FileError(scans[size_t(scan)], message);
  };
  const GroundTrainResult r = trainGroundModel(labelled, P, tp, a.str("name"));
  for (size_t k = 0; k < r.scan_samples.size(); ++k)
    std::printf("  %s: %zu points, %zu labelled column minima\n", scans[k].c_str(), loaded[k].size(), r.scan_samples[k]);
  if (r.status != Status::kOk) throw failed(r.failed_scan, r.message);
  GroundModel model = r.model;
  std::string on;
  for (const auto& s : scans) on += (on.empty() ? "" : " ") + s;
  model.trained_on = on;
  if (!tune.empty()) {
    const GroundAboveTuning t = tuneGroundAbove(model, labelled, tune);
    if (t.status != Status::kOk) throw failed(t.failed_scan, t.message);
    for (size_t k = 0; k < t.candidates.size(); ++k)
      std::printf("  ground-above %.3f m: mean training F1 %.4f\n", t.candidates[k], t.mean_f1[k]);
    model.params.ground_above = t.best;
  }
  outs.write(out, [&](const std::string& f) { io::writeTextFile(f, model.serialize()); });
  cli::ParamsYaml y;
  y.add("command", "ground-train");
  y.add("output", out);
  y.add("name", model.name);
  y.add("trained_on", on);
  y.addSettings(GroundTrainParams::settings(), tp);
  if (!tune.empty()) y.addList("tune_height", tune);
  describeGroundParams(model.params, y);
  outs.write(paramsYamlPath(out), [&](const std::string& f) { io::writeTextFile(f, y.text()); });
  outs.commit();
  std::printf("ground-train: %zu samples (%zu ground, %zu non-ground), %zu support vectors, training accuracy %.4f, "
              "%d-fold CV accuracy %s, ground_above %.3f m; %.1f ms (svm %.1f ms) -> %s\n",
              r.svm.samples, r.svm.positives, r.svm.negatives, r.svm.support_vectors, r.svm.train_accuracy, tp.folds,
              tp.folds > 0 ? std::to_string(model.cv_accuracy).c_str() : "skipped", model.params.ground_above, timer.ms(),
              r.svm.train_ms, out.c_str());
  return 0;
}

}  // namespace terramap::app
