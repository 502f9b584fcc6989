#include "terramap/learning/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "terramap/core/error.hpp"

namespace terramap {

BinaryMetrics binaryMetrics(const std::vector<uint32_t>& pred, const std::vector<uint32_t>& truth) {
  require(pred.size() == truth.size(), "prediction has " + std::to_string(pred.size()) +
                                           " labels, truth " + std::to_string(truth.size()));
  BinaryMetrics m;
  for (size_t k = 0; k < pred.size(); ++k) {
    const uint32_t t = truth[k];
    if (t > 1) { ++m.ignored; continue; }
    const bool p = pred[k] == 1;
    if (t == 1) (p ? m.tp : m.fn)++;
    else (p ? m.fp : m.tn)++;
  }
  return m;
}

std::vector<uint32_t> groundTruthFromClasses(const std::vector<uint32_t>& classes,
                                             const std::vector<uint32_t>& ground,
                                             const std::vector<uint32_t>& ignore) {
  std::vector<uint32_t> out(classes.size());
  for (size_t k = 0; k < classes.size(); ++k) {
    const uint32_t c = classes[k];
    if (std::find(ignore.begin(), ignore.end(), c) != ignore.end()) out[k] = 2;
    else out[k] = std::find(ground.begin(), ground.end(), c) != ground.end() ? 1u : 0u;
  }
  return out;
}

RocCurve rocCurve(const std::vector<float>& scores, const std::vector<int8_t>& labels,
                  size_t max_points) {
  require(scores.size() == labels.size(), "ROC: scores and labels differ in count");
  RocCurve c;
  for (size_t i = 0; i < scores.size(); ++i) {
    require(!std::isnan(scores[i]), "ROC: a score is NaN");
    (labels[i] > 0 ? c.positives : c.negatives)++;
  }
  require(c.positives > 0 && c.negatives > 0, "ROC needs both classes in the truth");
  std::vector<size_t> order(scores.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return scores[a] > scores[b]; });
  std::vector<RocPoint> steps;
  steps.push_back({std::numeric_limits<double>::infinity(), 0.0, 0.0});
  size_t tp = 0, fp = 0;
  for (size_t k = 0; k < order.size();) {
    const float s = scores[order[k]];
    while (k < order.size() && scores[order[k]] == s) {
      (labels[order[k]] > 0 ? tp : fp)++;
      ++k;
    }
    const double threshold = k < order.size() ? 0.5 * (double(s) + scores[order[k]]) : -std::numeric_limits<double>::infinity();
    const RocPoint p{threshold, double(fp) / double(c.negatives), double(tp) / double(c.positives)};
    c.auc += (p.fpr - steps.back().fpr) * (p.tpr + steps.back().tpr) / 2;
    steps.push_back(p);
  }
  if (steps.size() <= max_points + 2 || max_points < 2) {
    c.points = std::move(steps);
  } else {
    for (size_t i = 0; i < max_points; ++i) c.points.push_back(steps[i * (steps.size() - 1) / (max_points - 1)]);
  }
  return c;
}

}  // namespace terramap
