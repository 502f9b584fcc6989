#include "terramap/vision/training_database.hpp"
#include "terramap/vision/online_parts_settings.hpp"

#include <algorithm>
#include <numeric>
#include <random>

#include "terramap/core/error.hpp"
#include "terramap/core/random.hpp"

namespace terramap {

const Settings<TrainingDatabaseParams>& trainingDatabaseSettings() {
  using P = TrainingDatabaseParams;
  static const Settings<P> t = [] {
    const auto& d = trainingDatabaseSettingInfo();
    return Settings<P>{
        setting::bound<P>(d, "capacity", [](auto& p) -> auto& { return p.capacity; }),
        setting::bound<P>(d, "max_new", [](auto& p) -> auto& { return p.max_new; }),
        setting::bound<P>(d, "balance_classes", [](auto& p) -> auto& { return p.balance_classes; }),
    };
  }();
  return t;
}

void TrainingDatabaseParams::validate() const {
  checkSettings(trainingDatabaseSettings(), *this);  // each setting's range, from its description
  require(max_new <= capacity, "training database: max_new must be in [1, capacity]");
}

TrainingDatabase::TrainingDatabase(int dims, const TrainingDatabaseParams& params) : dims_(dims), params_(params) {
  params_.validate();
  require(dims >= 1, "training database: dims must be >= 1");
}

size_t TrainingDatabase::count(int8_t label) const { return size_t(std::count(y_.begin(), y_.end(), label)); }

void TrainingDatabase::reset(const std::vector<float>& X, const std::vector<int8_t>& y) {
  require(X.size() == y.size() * size_t(dims_), "training database: rows and labels differ in number");
  const size_t n = y.size();
  std::vector<size_t> keep(n);
  std::iota(keep.begin(), keep.end(), 0);
  if (n > params_.capacity || params_.balance_classes) {
    // Class-stratified: each class keeps its share of the capacity, drawn by a fixed seed.
    std::mt19937 rng(1);
    std::vector<size_t> pos, neg;
    for (size_t i = 0; i < n; ++i) (y[i] > 0 ? pos : neg).push_back(i);
    if (params_.balance_classes) {
      const size_t k = std::min({pos.size(), neg.size(), params_.capacity / 2});
      takeRandom(pos, k, rng);
      takeRandom(neg, k, rng);
    } else {
      const size_t kp = size_t(double(params_.capacity) * double(pos.size()) / double(n) + 0.5);
      takeRandom(pos, kp, rng);
      takeRandom(neg, params_.capacity - pos.size(), rng);
    }
    keep = pos;
    keep.insert(keep.end(), neg.begin(), neg.end());
    std::sort(keep.begin(), keep.end());
  }
  X_.clear();
  y_.clear();
  for (size_t i : keep) {
    X_.insert(X_.end(), X.begin() + long(i * size_t(dims_)), X.begin() + long((i + 1) * size_t(dims_)));
    y_.push_back(y[i]);
  }
}

TrainingDatabaseUpdate TrainingDatabase::update(const std::vector<float>& X, const std::vector<int8_t>& y,
                                                const SvmModel& model, bool keep_correct, size_t max_new) {
  require(X.size() == y.size() * size_t(dims_), "training database: rows and labels differ in number");
  require(model.dims() == dims_, "training database: the model's dimension differs from the rows'");
  const size_t limit = max_new ? std::min(max_new, params_.capacity) : params_.max_new;
  TrainingDatabaseUpdate u;
  u.candidates = y.size();
  // Eq. (21)-(22): D(x) = f(x) / y (y = +-1, so f(x) * y), the signed distance to the boundary.
  std::vector<std::pair<double, size_t>> cand;
  cand.reserve(y.size());
  for (size_t i = 0; i < y.size(); ++i) {
    const double D = model.decision(&X[i * size_t(dims_)]) * double(y[i]);
    if (D < 0 || keep_correct) cand.emplace_back(D, i);
  }
  const size_t take = std::min(limit, cand.size());
  std::partial_sort(cand.begin(), cand.begin() + long(take), cand.end());
  cand.resize(take);
  // Make room: each added row replaces an old row of its own class (the database keeps its class
  // balance), the one farthest on its right side (largest D), as long as that class has rows.
  const size_t room = params_.capacity > size() ? params_.capacity - size() : 0;
  size_t need[2] = {0, 0};  // [0] ground, [1] non-ground
  for (const auto& c : cand) ++need[y[c.second] > 0 ? 0 : 1];
  size_t overflow = need[0] + need[1] > room ? need[0] + need[1] - room : 0;
  if (overflow > 0) {
    // Split the overflow between the classes in proportion to what each adds.
    size_t drop_n[2];
    drop_n[0] = std::min(need[0], size_t(double(overflow) * double(need[0]) / double(need[0] + need[1]) + 0.5));
    drop_n[1] = overflow - drop_n[0];
    std::vector<std::pair<double, size_t>> old[2];
    for (size_t i = 0; i < size(); ++i) old[y_[i] > 0 ? 0 : 1].emplace_back(-model.decision(&X_[i * size_t(dims_)]) * double(y_[i]), i);
    std::vector<uint8_t> drop(size(), 0);
    for (int k = 0; k < 2; ++k) {
      // A class keeps at least a tenth of the capacity; what it cannot give is taken from the other.
      const size_t floor_rows = params_.capacity / 10;
      const size_t can = old[k].size() > floor_rows ? old[k].size() - floor_rows : 0;
      if (drop_n[k] > can) {
        drop_n[1 - k] += drop_n[k] - can;
        drop_n[k] = can;
      }
    }
    for (int k = 0; k < 2; ++k) {
      const size_t n = std::min(drop_n[k], old[k].size());
      std::partial_sort(old[k].begin(), old[k].begin() + long(n), old[k].end());
      for (size_t j = 0; j < n; ++j) drop[old[k][j].second] = 1;
      u.removed += n;
    }
    size_t w = 0;
    for (size_t i = 0; i < size(); ++i) {
      if (drop[i]) continue;
      if (w != i) {
        std::copy_n(&X_[i * size_t(dims_)], dims_, &X_[w * size_t(dims_)]);
        y_[w] = y_[i];
      }
      ++w;
    }
    X_.resize(w * size_t(dims_));
    y_.resize(w);
  }
  // Neither class could give enough rows (both at their floor): add only what fits.
  if (size() + cand.size() > params_.capacity) cand.resize(params_.capacity > size() ? params_.capacity - size() : 0);
  for (const auto& c : cand) {
    X_.insert(X_.end(), X.begin() + long(c.second * size_t(dims_)), X.begin() + long((c.second + 1) * size_t(dims_)));
    y_.push_back(y[c.second]);
  }
  u.added = cand.size();
  u.size = size();
  u.ground = count(1);
  u.non_ground = count(-1);
  return u;
}

}  // namespace terramap
