// terramap ground-train: train a ground model (linear SVM on f1..f8) from labelled scans.
#include <algorithm>
#include <cstdio>
#include <numeric>
#include <random>
#include <sstream>

#include "commands.hpp"
#include "common.hpp"
#include "terramap/core/error.hpp"
#include "terramap/core/timer.hpp"
#include "terramap/io/io.hpp"
#include "terramap/learning/metrics.hpp"
#include "terramap/pipeline/ground.hpp"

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
  a.option("C", "C", "SVM cost", "100");
  a.option("folds", "K", "k-fold cross-validation on the training columns (0 = skip)", "5");
  a.option("max-samples", "N", "train on at most N column minima, drawn at random", "20000");
  a.option("seed", "N", "random seed for sampling", "1");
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

  GroundModel model;
  model.name = a.str("name");
  GroundParams& P = model.params;
  applyGroundOverrides(a, P);
  SvmParams sp;
  sp.C = a.num("C");
  try { sp.validate(); } catch (const Error& e) { throw cli::UsageError(e.what()); }
  if (!(sp.C > 0)) throw cli::UsageError("--C must be > 0, got " + a.str("C"));
  const int folds = a.integer("folds");
  if (folds != 0 && folds < 2) throw cli::UsageError("--folds must be 0 (skip) or >= 2, got " + a.str("folds"));
  const int max_samples = a.integer("max-samples");
  if (max_samples < 10) throw cli::UsageError("--max-samples must be >= 10");
  if (a.integer("seed") < 0) throw cli::UsageError("--seed must be >= 0");
  std::vector<double> tune;
  if (a.has("tune-height")) tune = cli::parseDoubleList("tune-height", a.str("tune-height"));
  for (double v : tune) {
    GroundParams q = P;
    q.ground_above = v;
    try { q.validate(); } catch (const Error& e) { throw cli::UsageError("--tune-height " + a.str("tune-height") + ": " + e.what()); }
  }
  io::OutputSet outs;
  for (const auto& s : scans) outs.protect(s);
  for (const auto& l : labels) if (l.rfind("field:", 0) != 0) outs.protect(l);
  outs.stage(out);
  outs.stage(paramsYamlPath(out));

  Timer timer;
  std::vector<Scan> loaded;
  std::vector<std::vector<uint32_t>> truths;
  GroundSamples S;
  for (size_t k = 0; k < scans.size(); ++k) {
    loaded.push_back(io::readScan(scans[k]));
    truths.push_back(loadTruth(a, labels[k], scans[k], loaded.back().size()));
    const size_t before = S.y.size();
    blameFile(scans[k], [&] { appendGroundSamples(loaded.back(), truths.back(), P, S); });
    std::printf("  %s: %zu points, %zu labelled column minima\n", scans[k].c_str(), loaded.back().size(), S.y.size() - before);
  }
  if (S.y.empty()) throw Error("no labelled column minimum in the training scans");
  subsampleGroundSamples(S, size_t(max_samples), uint32_t(a.integer("seed")));
  if (folds > 0) model.cv_accuracy = crossValidateSvm(S.X, S.y, S.dims, sp, folds);
  const SvmTrainResult tr = model.svm.train(S.X, S.y, S.dims, sp);
  std::string on;
  for (const auto& s : scans) on += (on.empty() ? "" : " ") + s;
  model.trained_on = on;

  if (!tune.empty()) {
    double best = -1, best_v = P.ground_above;
    for (double v : tune) {
      GroundModel m = model;
      m.params.ground_above = v;
      try { m.params.validate(); } catch (const Error& e) { throw cli::UsageError(e.what()); }
      double f1 = 0;
      for (size_t k = 0; k < loaded.size(); ++k) {
        throwIfInterrupted();
        const GroundResult g = blameFile(scans[k], [&] { return runGround(loaded[k], m); });
        if (g.status != Status::kOk) throw FileError(scans[k], g.message);
        f1 += binaryMetrics(g.labels, truths[k]).f1();
      }
      f1 /= double(loaded.size());
      std::printf("  ground-above %.3f m: mean training F1 %.4f\n", v, f1);
      if (f1 > best) { best = f1; best_v = v; }
    }
    P.ground_above = best_v;
  }
  outs.write(out, [&](const std::string& f) { io::writeTextFile(f, model.serialize()); });
  cli::ParamsYaml y;
  y.add("command", "ground-train");
  y.add("output", out);
  y.add("name", model.name);
  y.add("trained_on", on);
  y.add("C", sp.C);
  y.add("folds", folds);
  y.add("max_samples", max_samples);
  describeGroundParams(P, y);
  outs.write(paramsYamlPath(out), [&](const std::string& f) { io::writeTextFile(f, y.text()); });
  outs.commit();
  std::printf("ground-train: %zu samples (%zu ground, %zu non-ground), %zu support vectors, training accuracy %.4f, "
              "%d-fold CV accuracy %s, ground_above %.3f m; %.1f ms (svm %.1f ms) -> %s\n",
              tr.samples, tr.positives, tr.negatives, tr.support_vectors, tr.train_accuracy, folds,
              folds > 0 ? std::to_string(model.cv_accuracy).c_str() : "skipped", P.ground_above, timer.ms(),
              tr.train_ms, out.c_str());
  return 0;
}

}  // namespace terramap::app
