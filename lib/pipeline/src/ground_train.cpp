#include "terramap/pipeline/ground_train.hpp"

#include "terramap/core/error.hpp"
#include "terramap/core/interrupt.hpp"
#include "terramap/core/timer.hpp"
#include "terramap/learning/metrics.hpp"

namespace terramap {

const Settings<GroundTrainParams>& GroundTrainParams::settings() {
  using P = GroundTrainParams;
  using setting::number;
  static const Settings<P> t = {
      setting::memberAs<P>(*findSetting(SvmParams::settings(), "C"), [](auto& p) -> auto& { return p.svm; },
                           setting::renamed(setting::findInfo(SvmParams::settings(), "C"), "C",
                                            "SVM cost (sec. 5.4: 100)", "100")),
      number<P>("folds", [](auto& p) -> auto& { return p.folds; }, "", range::closed(0, 100),
                "k-fold cross-validation on the training columns (0 = skip, else at least 2)"),
      number<P>("max_samples", [](auto& p) -> auto& { return p.max_samples; }, "", range::closed(10, 1e8),
                "train on at most N column minima, drawn at random"),
      number<P>("seed", [](auto& p) -> auto& { return p.seed; }, "", range::closed(0, 4294967295.0),
                "random seed for sampling"),
  };
  return t;
}

void GroundTrainParams::validate() const {
  checkSettings(settings(), *this, "training");
  require(folds != 1, "training: folds must be 0 (skip) or >= 2, got 1");
  svm.validate();
}

GroundTrainResult trainGroundModel(const std::vector<LabelledScan>& scans, const GroundParams& params,
                                   const GroundTrainParams& train, const std::string& name) {
  params.validate();
  train.validate();
  Timer total, t;
  GroundTrainResult r;
  r.model.name = name;
  r.model.params = params;
  const auto fail = [&r](int scan, std::string message) {
    r.status = Status::kFailed;
    r.failed_scan = scan;
    r.message = std::move(message);
    return r;
  };
  GroundSamples S;
  for (size_t k = 0; k < scans.size(); ++k) {
    throwIfInterrupted();
    const size_t before = S.y.size();
    try {  // a truth of the wrong size among them
      appendGroundSamples(*scans[k].scan, *scans[k].truth, params, S);
    } catch (const Interrupted&) {
      throw;
    } catch (const Error& e) {  // the scan's own problem, named by the caller
      return fail(int(k), e.what());
    }
    r.scan_samples.push_back(S.y.size() - before);
  }
  if (S.y.empty()) return fail(-1, "no labelled column minimum in the training scans");
  subsampleGroundSamples(S, train.max_samples, uint32_t(train.seed));
  r.samples = S.y.size();
  r.samples_ms = t.lap();
  if (train.folds > 0) r.model.cv_accuracy = crossValidateSvm(S.X, S.y, S.dims, train.svm, train.folds);
  r.cv_ms = t.lap();
  r.svm = r.model.svm.train(S.X, S.y, S.dims, train.svm);
  r.status = Status::kOk;
  r.total_ms = total.ms();
  return r;
}

void checkGroundAboveCandidates(const GroundParams& params, const std::vector<double>& candidates) {
  require(!candidates.empty(), "tune ground_above: no candidate");
  for (double v : candidates) {
    GroundParams q = params;
    q.ground_above = v;
    q.validate();
  }
}

GroundAboveTuning tuneGroundAbove(const GroundModel& model, const std::vector<LabelledScan>& scans,
                                  const std::vector<double>& candidates) {
  checkGroundAboveCandidates(model.params, candidates);
  GroundAboveTuning r;
  r.candidates = candidates;
  double best = -1;
  for (double v : candidates) {
    GroundModel m = model;
    m.params.ground_above = v;
    GroundEstimator estimator(m);
    double f1 = 0;
    for (size_t k = 0; k < scans.size(); ++k) {
      throwIfInterrupted();
      const GroundResult g = estimator.run(*scans[k].scan);
      if (g.status != Status::kOk) {
        r.status = Status::kFailed;
        r.failed_scan = int(k);
        r.message = g.message;
        return r;
      }
      f1 += binaryMetrics(g.labels, *scans[k].truth).f1();
    }
    f1 /= double(std::max<size_t>(1, scans.size()));
    r.mean_f1.push_back(f1);
    if (f1 > best) {
      best = f1;
      r.best = v;
    }
  }
  r.status = Status::kOk;
  return r;
}

}  // namespace terramap
