#include "terramap/learning/metrics.hpp"

#include <algorithm>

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

}  // namespace terramap
