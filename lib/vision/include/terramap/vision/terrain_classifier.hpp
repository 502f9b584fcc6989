#pragma once
// The terrain classifier of Yi, Song & Cho 2014 (§3.4 - 3.5): 12x12 image patches described by
// eq. (8) (RGB means, Lab means and a 5-bin edge histogram, each normalised to 0..1), a
// one-against-one RBF SVM over the three terrain classes (0 background, 1 sidewalk, 2 road) with
// MaxWins voting and class weights by count, C and gamma by cross-validation; dense
// classification of a whole image from the patch features of a stride grid (integral images),
// then a class for every pixel. Also the supervised baseline's patch sampling from a truth image
// (Table 1: 400 background, 200 sidewalk, 200 road patches).
//
// Eq. (8) features, in order: r g b (RGB means), L a b (Lab means, OpenCV's 8-bit Lab), then the
// edge histogram of eq. (3) over the patch's 2x2 pixel blocks: v (vertical edges), h
// (horizontal), d45, d135 and non (blocks whose strongest directional response, MPEG-7 edge
// filters, stays under edge_threshold). Colour means are divided by 255, the histogram is the
// share of the patch's (patch - 1)^2 blocks in each bin (the five sum to 1).
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "terramap/core/settings.hpp"
#include "terramap/core/types.hpp"
#include "terramap/learning/ovo_svm.hpp"
#include "terramap/learning/svm.hpp"
#include "terramap/vision/float_rbf.hpp"

namespace terramap {

enum TerrainClass : uint8_t { kTerrainBackground = 0, kTerrainSidewalk = 1, kTerrainRoad = 2 };
constexpr int kNumTerrainClasses = 3;
constexpr int kTerrainFeatureDims = 11;
/// "background", "sidewalk", "road" (another id: "?").
const char* terrainClassName(int cls);
/// The eq. (8) feature names in column order: r g b L a bb v h d45 d135 non.
const std::vector<std::string>& terrainFeatureNames();
/// Colours of terramap's terrain images (BGR; the paper's Fig. 9 (c)): background red,
/// sidewalk blue, road green; another id black.
std::array<uint8_t, 3> terrainClassColorBgr(int cls);

/// How a pixel takes its class from the patches of the stride grid.
enum class TerrainFill {
  kNearest,  ///< the class of the patch whose centre is nearest
  kVote,     ///< the class most of the patches covering the pixel have (ties: the nearest)
};

struct TerrainClassifierParams {
  // Features (eq. 8).
  int patch = 12;                ///< patch edge (pixels); paper 12 (§3.4); [4, 64]
  double edge_threshold = 24.0;  ///< eq. (3): a 2x2 block is an edge when its strongest directional
                                 ///< MPEG-7 filter response exceeds this (grey levels 0..255, e.g.
                                 ///< |a + c - b - d| for vertical); (0, 1000]
  // Dense classification.
  int stride = 6;                ///< patch grid step (pixels); [1, patch]. 6 keeps 768x576 < 50 ms
  TerrainFill fill = TerrainFill::kVote;
  // Training (§3.5).
  std::vector<double> C_grid{1.0, 10.0, 100.0};          ///< candidate C, each > 0
  std::vector<double> gamma_grid{0.03, 0.1, 0.3, 1.0};   ///< candidate gamma (standardised features), each > 0
  int cv_folds = 5;              ///< folds of the (class-stratified) cross-validation; [2, 20]
  /// Parsimony: of the cells within cv_tolerance of the best CV accuracy, the one of smallest
  /// gamma, then smallest C, wins (as VisualTrainParams). 0 = the best cell; [0, 0.1].
  double cv_tolerance = 0.01;
  /// §3.5: C of class c is C x N / (K N_c) (N patches, K classes, N_c of class c).
  bool weight_by_count = true;
  /// A class with fewer training patches than this is left out (a 2-class model); >= 2.
  size_t min_class_patches = 5;
  unsigned seed = 1;             ///< fold split
  void validate() const;
};

/// TerrainClassifierParams' settings (terrainClassifierSettingInfo(), terrain_settings.hpp) bound
/// to their fields.
const Settings<TerrainClassifierParams>& terrainClassifierSettings();

/// One training patch: its top-left corner and class.
struct TerrainPatch {
  int x = 0, y = 0;
  uint8_t cls = 0;
};

struct TerrainSamplingParams {
  int patch = 12;  ///< patch edge (pixels), [4, 64]
  /// Patches wanted per class (background, sidewalk, road); paper 400, 200, 200 (§5.1). >= 0.
  std::array<size_t, 3> per_class{400, 200, 200};
  unsigned seed = 1;
  /// Each setting described once (key, unit, range, help); validate() checks their ranges.
  static const Settings<TerrainSamplingParams>& settings();
  void validate() const;
};

struct TerrainSamplingResult {
  Status status = Status::kNotRun;
  std::array<size_t, 3> candidates{};  ///< positions whose patch lies wholly inside the class
  std::array<size_t, 3> sampled{};     ///< min(per_class, candidates)
  size_t ignored_pixels = 0;           ///< truth values other than 0, 1, 2
};

/// Random patches wholly inside one class of `truth` (CV_8UC1 ids 0/1/2; other values belong to
/// no class), per_class[c] of class c (all of them when fewer exist), distinct positions, in class
/// order then random order. The same truth and seed give the same patches. Throws
/// terramap::Error on an empty or non-CV_8UC1 truth or invalid params.
std::vector<TerrainPatch> sampleTerrainPatches(const cv::Mat& truth, const TerrainSamplingParams& params,
                                               TerrainSamplingResult* result = nullptr);

/// The eq. (8) features of one patch image (CV_8UC3 BGR, at least 2x2): the reference the
/// integral-image path is checked against.
std::array<float, kTerrainFeatureDims> terrainPatchFeatures(const cv::Mat& patch_bgr8, double edge_threshold);

/// Integral images of an image's colour channels (BGR, Lab) and edge-type indicators: the eq. (8)
/// features of any patch in O(1).
class TerrainFeatureImage {
 public:
  /// Throws terramap::Error on an empty or non-CV_8UC3 image.
  void compute(const cv::Mat& bgr8, double edge_threshold);
  /// Features of the patch x..x+p-1, y..y+p-1 (must lie inside the image, p >= 2).
  void features(int x, int y, int p, float* out) const;
  int width() const { return w_; }
  int height() const { return h_; }

 private:
  int w_ = 0, h_ = 0;
  // Integrals in unsigned 32 bits: they wrap on images over 16 Mpx, but a patch's sum (a
  // difference of four, modulo 2^32) is exact.
  std::vector<uint32_t> colour_;  // (h+1) x (w+1) x 6 integral: B G R L a b
  std::vector<uint32_t> edges_;   // h x w x 4 integral of the block-origin edge types v h 45 135
  cv::Mat lab_, gray_;
};

/// A trained terrain classifier: feature and dense settings, the classes it knows and one binary
/// RBF SVM per pair of them (one-against-one; 3 pairs, or 1 for a 2-class model).
struct TerrainModel {
  int patch = 12;
  double edge_threshold = 24.0;
  int stride = 6;
  TerrainFill fill = TerrainFill::kVote;
  std::vector<int> classes;  ///< ascending, 2 or 3 of 0, 1, 2
  using Pair = OvoPair;     ///< classes a, b; decision > 0 votes a, else b (learning/ovo_svm.hpp)
  std::vector<Pair> pairs;   ///< (classes[i], classes[j]), i < j, in that order
  double C = 0, gamma = 0;   ///< chosen by cross-validation

  bool trained() const { return !pairs.empty(); }
  bool twoClass() const { return classes.size() == 2; }
  /// MaxWins over the pairs (ties: the lower class id, as libsvm) of one raw feature row.
  int predict(const float* features) const;

  /// Text "terramap-terrain-model 1": settings, classes, then each pair's SVM block.
  std::string serialize() const;
  /// Parses serialize() output; throws terramap::Error ("terrain model: ...") on anything else:
  /// a wrong first line, no final newline, unknown or repeated keys, non-strict numbers, values
  /// out of TerrainClassifierParams' ranges, classes not 2 or 3 distinct ids of 0..2, pairs
  /// missing or not matching the classes, an SVM block that is not rbf over 11 features.
  static TerrainModel deserialize(const std::string& text);
};

struct TerrainTrainResult {
  Status status = Status::kNotRun;
  std::string message;                 ///< why status is kFailed
  std::array<size_t, 3> patches{};     ///< training patches given, per class
  std::vector<int> classes;            ///< the classes trained
  bool two_class = false;              ///< only two classes had patches: a 2-class model
  std::vector<CvCell> cv;              ///< every cell, grid order (C outer)
  double C = 0, gamma = 0, cv_accuracy = 0, train_accuracy = 0;
  size_t support_vectors = 0;          ///< summed over the pairs
  double features_ms = 0, cv_ms = 0, train_ms = 0, total_ms = 0;
};

/// Trains `model` on the patches of `bgr8` (§3.5). Fewer than two classes with
/// min_class_patches patches gives status kFailed with a message naming the counts; an empty or
/// non-CV_8UC3 image, a patch outside the image, a class id > 2 or invalid params throw
/// terramap::Error.
TerrainTrainResult trainTerrainModel(const cv::Mat& bgr8, const std::vector<TerrainPatch>& patches,
                                     const TerrainClassifierParams& params, TerrainModel& model);

struct TerrainResult {
  Status status = Status::kNotRun;
  size_t pixels = 0, patches = 0;      ///< classified pixels, grid patches evaluated
  std::array<size_t, 3> counts{};      ///< pixels of each class
  double features_ms = 0, predict_ms = 0, labels_ms = 0, total_ms = 0;
};

/// Dense classification with a model: the stride grid's patches (integral-image features, RBF
/// sums over float support vectors), then a class for every pixel (fill). Buffers are reused
/// between calls; one thread.
class TerrainClassifier {
 public:
  /// Throws terramap::Error on an untrained model.
  explicit TerrainClassifier(const TerrainModel& model);
  /// Overrides the model's grid step ([1, patch]) and fill.
  void setStride(int stride);
  void setFill(TerrainFill fill) { fill_ = fill; }
  int stride() const { return stride_; }
  /// `labels` becomes CV_8UC1 of the image's size, class ids 0 / 1 / 2. Images smaller than a
  /// patch, empty or not CV_8UC3 throw terramap::Error.
  TerrainResult classify(const cv::Mat& bgr8, cv::Mat& labels);
  const TerrainModel& model() const { return model_; }

 private:
  struct PairEval {
    int a = 0, b = 0;  // decision > 0 votes a, else b
    FloatRbfSvm rbf;
  };
  int predictRow(const float* raw) const;
  TerrainModel model_;
  std::vector<PairEval> evals_;
  int stride_ = 6;
  TerrainFill fill_ = TerrainFill::kVote;
  TerrainFeatureImage fimg_;
  cv::Mat grid_;                      // CV_8UC1 class of each grid patch
  std::vector<int32_t> votes_;        // integral of the grid's class indicators
};

/// One-shot dense classification (a TerrainClassifier built for the call, the model's stride and
/// fill): CV_8UC1 class ids of the image's size. Thread-safe (no shared state).
cv::Mat classifyTerrainDense(const cv::Mat& bgr8, const TerrainModel& model, TerrainResult* result = nullptr);

}  // namespace terramap
