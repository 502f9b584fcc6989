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

namespace {

void checkImage(const ByteImage& m, const char* what) {
  require(m.width >= 0 && m.height >= 0, std::string(what) + " has a negative size");
  if (m.width == 0 || m.height == 0) return;
  require(m.data != nullptr, std::string(what) + " has no data");
  require(m.stride >= size_t(m.width), std::string(what) + ": row stride " + std::to_string(m.stride) +
                                           " is below the width " + std::to_string(m.width));
}

}  // namespace

BinaryMetrics maskMetrics(const ByteImage& mask, const ByteImage& truth) {
  checkImage(mask, "mask");
  checkImage(truth, "truth");
  require(mask.width == truth.width && mask.height == truth.height,
          "mask is " + std::to_string(mask.width) + "x" + std::to_string(mask.height) + ", truth " +
              std::to_string(truth.width) + "x" + std::to_string(truth.height));
  BinaryMetrics m;
  for (int y = 0; y < truth.height; ++y) {
    const uint8_t* t = truth.data + size_t(y) * truth.stride;
    const uint8_t* p = mask.data + size_t(y) * mask.stride;
    for (int x = 0; x < truth.width; ++x) {
      if (t[x] > 1) { ++m.ignored; continue; }
      const bool g = p[x] > 127;
      if (t[x] == 1) (g ? m.tp : m.fn)++;
      else (g ? m.fp : m.tn)++;
    }
  }
  return m;
}

BestRowResult bestRowOracle(const ByteImage& truth) {
  checkImage(truth, "truth");
  const size_t H = size_t(truth.height);
  std::vector<size_t> ground(H, 0), non_ground(H, 0);
  size_t ignored = 0;
  for (size_t y = 0; y < H; ++y) {
    const uint8_t* t = truth.data + y * truth.stride;
    size_t g = 0, n = 0;
    for (int x = 0; x < truth.width; ++x) {
      g += t[x] == 1;
      n += t[x] == 0;
    }
    ground[y] = g;
    non_ground[y] = n;
    ignored += size_t(truth.width) - g - n;
  }
  const size_t all_ground = std::accumulate(ground.begin(), ground.end(), size_t(0));
  const size_t all_non_ground = std::accumulate(non_ground.begin(), non_ground.end(), size_t(0));
  BestRowResult best;
  best.metrics.ignored = ignored;
  if (all_ground + all_non_ground == 0) return best;
  // Row r: rows < r predicted non-ground (their ground pixels false negatives), rows >= r ground.
  size_t g_above = 0, n_above = 0;
  double best_miou = -1;
  for (size_t r = 0; r <= H; ++r) {
    BinaryMetrics m;
    m.ignored = ignored;
    m.fn = g_above;
    m.tn = n_above;
    m.tp = all_ground - g_above;
    m.fp = all_non_ground - n_above;
    const double v = m.miou();
    if (v > best_miou) {
      best_miou = v;
      best.row = int(r);
      best.metrics = m;
    }
    if (r < H) {
      g_above += ground[r];
      n_above += non_ground[r];
    }
  }
  return best;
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
