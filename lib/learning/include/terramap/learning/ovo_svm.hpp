#pragma once
// One-against-one multi-class RBF SVM (libsvm's scheme): one binary SvmModel per pair of classes,
// MaxWins voting (ties: the lower class id, as libsvm), class weights by count, the parsimonious
// choice of a (C, gamma) cell from a cross-validation grid, and the "pair A B LINES" blocks of the
// model files. Shared by the terrain classifier (Yi, Song & Cho 2014 §3.5,
// terramap/vision/terrain_classifier.hpp) and the object classifier (§3.2,
// terramap/observe/object_classifier.hpp). Header-only.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "terramap/core/error.hpp"
#include "terramap/core/key_value.hpp"
#include "terramap/learning/svm.hpp"

namespace terramap {

/// Class ids an OvO model may hold: 0 .. kMaxOvoClasses - 1.
constexpr int kMaxOvoClasses = 8;

/// One binary SVM of a one-against-one model: decision > 0 votes a, else b.
struct OvoPair {
  int a = 0, b = 0;
  SvmModel svm;
};

/// MaxWins over the pairs (ties: the lower class id) of one raw feature row; `classes` ascending.
inline int ovoMaxWins(const std::vector<OvoPair>& pairs, const std::vector<int>& classes, const float* row) {
  int votes[kMaxOvoClasses] = {};
  for (const OvoPair& p : pairs) ++votes[p.svm.decision(row) > 0 ? p.a : p.b];
  int best = classes.front();
  for (int c : classes)
    if (votes[c] > votes[best]) best = c;
  return best;
}

/// Class weights by count (Yi et al. 2014 §3.5): weight[c] = N / (K N_c) over the `classes`
/// (N rows of y, K classes, N_c rows of class c); 1 for the others (and all when !by_count).
inline std::vector<double> ovoClassWeights(const std::vector<uint8_t>& y, const std::vector<int>& classes, bool by_count) {
  std::vector<double> w(kMaxOvoClasses, 1.0);
  if (!by_count) return w;
  size_t count[kMaxOvoClasses] = {}, n = 0;
  for (uint8_t c : y)
    if (c < kMaxOvoClasses && std::find(classes.begin(), classes.end(), int(c)) != classes.end()) {
      ++count[c];
      ++n;
    }
  for (int c : classes)
    if (count[c] > 0) w[size_t(c)] = double(n) / (double(classes.size()) * double(count[c]));
  return w;
}

/// One binary RBF SVM per pair (classes[i], classes[j]), i < j, on the rows `rows` of X (row-major,
/// `dims` values a row), C of class c scaled by weight[c]. Throws terramap::Error when a pair has
/// rows of only one class (SvmModel::train).
inline std::vector<OvoPair> trainOvoSvm(const std::vector<float>& X, int dims, const std::vector<uint8_t>& y,
                                        const std::vector<size_t>& rows, const std::vector<int>& classes,
                                        const std::vector<double>& weight, double C, double gamma) {
  std::vector<OvoPair> pairs;
  const size_t D = size_t(dims);
  for (size_t i = 0; i < classes.size(); ++i)
    for (size_t j = i + 1; j < classes.size(); ++j) {
      const int a = classes[i], b = classes[j];
      std::vector<float> Xp;
      std::vector<int8_t> yp;
      for (size_t r : rows) {
        if (y[r] != a && y[r] != b) continue;
        Xp.insert(Xp.end(), X.begin() + long(r * D), X.begin() + long((r + 1) * D));
        yp.push_back(y[r] == a ? 1 : -1);
      }
      SvmParams sp;
      sp.kernel = SvmParams::Kernel::kRbf;
      sp.C = C;
      sp.gamma = gamma;
      sp.weight_positive = weight[size_t(a)];
      sp.weight_negative = weight[size_t(b)];
      OvoPair p;
      p.a = a;
      p.b = b;
      p.svm.train(Xp, yp, dims, sp);
      pairs.push_back(std::move(p));
    }
  return pairs;
}

/// Parsimony over a cross-validation grid (cells with members C, gamma, accuracy): of the cells
/// within `tolerance` of the best accuracy, the one of smallest gamma, then smallest C (the
/// smoothest decision function the data allow). Returns its index; `cells` non-empty.
template <class Cell>
size_t parsimoniousCell(const std::vector<Cell>& cells, double tolerance) {
  require(!cells.empty(), "ovo svm: empty cross-validation grid");
  double best = 0;
  for (const Cell& c : cells) best = std::max(best, c.accuracy);
  size_t k = cells.size();
  for (size_t i = 0; i < cells.size(); ++i) {
    const Cell& c = cells[i];
    if (c.accuracy < best - tolerance - 1e-12) continue;
    if (k == cells.size() || c.gamma < cells[k].gamma || (c.gamma == cells[k].gamma && c.C < cells[k].C)) k = i;
  }
  return k;
}

/// Writes each pair as "pair A B LINES" and its SvmModel block of LINES lines.
inline void writeOvoPairs(std::ostream& o, const std::vector<OvoPair>& pairs) {
  for (const OvoPair& p : pairs) {
    const std::string block = p.svm.serialize();
    const size_t lines = size_t(std::count(block.begin(), block.end(), '\n'));
    o << "pair " << p.a << ' ' << p.b << ' ' << lines << "\n" << block;
  }
}

/// Reads the `lines` lines of the SVM block after a "pair A B LINES" line of `in` and parses it
/// (RBF required). Throws terramap::Error("<what>: pair A B is truncated (k of n lines)"), "<what>:
/// the SVMs must be rbf", "<what>: an SVM has N features, expected D" (dims > 0) or SvmModel's
/// errors.
inline OvoPair readOvoPairBlock(KeyValueReader& in, int a, int b, int lines, int dims) {
  OvoPair p;
  p.a = a;
  p.b = b;
  size_t got = 0;
  const std::string_view block = in.rawBlock(size_t(lines), got);
  if (got < size_t(lines))
    in.fail("pair " + std::to_string(a) + " " + std::to_string(b) + " is truncated (" + std::to_string(got) + " of " +
            std::to_string(lines) + " lines)");
  p.svm = SvmModel::deserialize(block);
  if (p.svm.params().kernel != SvmParams::Kernel::kRbf) in.fail("the SVMs must be rbf");
  if (dims > 0 && p.svm.dims() != dims)
    in.fail("an SVM has " + std::to_string(p.svm.dims()) + " features, expected " + std::to_string(dims));
  return p;
}

/// The keys both OvO model formats share, when `in` is on one of them: "classes A B [C]" (2 or 3
/// ascending ids of 0..2), "C", "gamma", and "pair A B LINES" with its SVM block of `dims`
/// features (readOvoPairBlock). False for any other key.
inline bool readOvoKey(KeyValueReader& in, std::vector<int>& classes, double& C, double& gamma,
                       std::vector<OvoPair>& pairs, int dims) {
  const std::string& key = in.key();
  if (key == "classes") {
    if (in.size() != 2 && in.size() != 3) in.fail("'classes' needs 2 or 3 class ids");
    for (size_t k = 0; k < in.size(); ++k) classes.push_back(int(in.integer(k, 0, 2)));
    for (size_t k = 1; k < classes.size(); ++k)
      if (classes[k] <= classes[k - 1]) in.fail("'classes' must be distinct and ascending");
  } else if (key == "C") {
    C = in.oneReal();
  } else if (key == "gamma") {
    gamma = in.oneReal();
  } else if (key == "pair") {
    in.expect(3);
    if (!in.seen("classes")) in.fail("'pair' before 'classes'");
    const int a = int(in.integer(0, 0, 2)), b = int(in.integer(1, 0, 2)), lines = int(in.integer(2, 1, 20000000));
    pairs.push_back(readOvoPairBlock(in, a, b, lines, dims));
  } else {
    return false;
  }
  return true;
}

/// Checks that `pairs` are exactly (classes[i], classes[j]), i < j, in that order; throws
/// terramap::Error("<what>: expected pair A B [(missing)]" / "more pairs than the classes make").
inline void checkOvoPairs(const std::vector<OvoPair>& pairs, const std::vector<int>& classes, const std::string& what) {
  size_t k = 0;
  for (size_t i = 0; i < classes.size(); ++i)
    for (size_t j = i + 1; j < classes.size(); ++j, ++k)
      if (k >= pairs.size() || pairs[k].a != classes[i] || pairs[k].b != classes[j])
        throw Error(what + ": expected pair " + std::to_string(classes[i]) + " " + std::to_string(classes[j]) +
                    (k < pairs.size() ? "" : " (missing)"));
  if (pairs.size() != k) throw Error(what + ": more pairs than the classes make");
}

}  // namespace terramap
