#pragma once
// The human / vehicle classifier of Yi, Song & Cho 2014 (§3.2): an RBF SVM on the edge histogram
// of an object's region (eq. 3: vertical, horizontal, 45°, 135° and non-edge responses, each
// normalised to 0..1) plus size and shape data, C and gamma chosen by cross-validation.
// Classes: 0 person, 1 vehicle, 2 other (optional). The vote of a classification for the tracker
// (eq. 4): +1 person, -1 vehicle, 0 other.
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

enum ObjectClass : uint8_t { kObjectPerson = 0, kObjectVehicle = 1, kObjectOther = 2 };
/// "person", "vehicle", "other" ("?" else).
const char* objectClassName(int cls);
/// +1 person, -1 vehicle, 0 other (eq. 4's label value).
double objectVote(int cls);

struct ObjectFeatureParams {
  /// Eq. (3): a 2x2 block is an edge when its strongest MPEG-7 directional filter response
  /// exceeds this (grey levels); (0, 1000].
  double edge_threshold = 11.0;
  /// The feature frame (pixels, [8, 512]): the region is resized to width x height (fit
  /// kStretch) or to about width * height pixels with its own aspect (kKeepAspect).
  /// 24 x 32 with kKeepAspect: measured best on simulated street blobs (objects 20 - 80 px high)
  /// with the real-crop CV as good as 32 x 48 (stretch 32 x 48: CV 0.958, sim vehicles 0.36).
  int width = 24, height = 32;
  /// How the crop is brought to the feature frame before the histogram:
  /// kStretch resizes it to exactly width x height (the aspect is lost: a wide side-view
  /// vehicle is squeezed and its edges turn steep); kKeepAspect (default) resizes it to about
  /// width * height pixels with the crop's own aspect (each side in [max(8, grid + 1), 512]), so
  /// the grid cells follow the object's shape. (Padding into a fixed frame was tried and left
  /// out: the padding marks the crop's aspect, a per-class constant of crop data sets, and wide
  /// scene vehicles then look like 'other'.) The histograms are shares: the dims are the same in
  /// both modes.
  enum Fit : uint8_t { kStretch = 0, kKeepAspect = 1 };
  Fit fit = kKeepAspect;
  /// Sub-images per side of the local edge histograms (MPEG-7 EHD), 1 = only the global one
  /// of eq. (3); [1, 8].
  int grid = 4;
  /// Append shape data: the aspect ratio w / h of the object's box as a / (1 + a) (0..1). The
  /// box is the bounding box of `mask` when one is given (so a margin the caller adds around a
  /// blob does not change it), else the whole crop. Off by default: in crop data sets the aspect
  /// is the crop's (INRIA persons 96x160 = 0.6, vehicles 64x64 = 1.0), a per-class constant that
  /// separates the training classes trivially and says nothing about scene blobs (a walking
  /// person's tight box is about 0.35 - 0.5, a vehicle's wider). Turn it on only for training
  /// data whose boxes come from the same detector as the scene's (e.g. MOG2 blobs with masks).
  bool shape = false;
  void validate() const;
  /// Feature dimensions these params give.
  int dims() const;
};

/// Features of one object region: crop (CV_8UC3 BGR, CV_8UC4 BGRA or CV_8UC1 grey) of its box,
/// `mask` empty or the object's foreground inside the crop (CV_8UC1, the crop's size, non-zero =
/// object). The grey crop is brought to the feature frame as params.fit says (INTER_AREA); every 2x2 pixel block gets
/// its eq. (3) type (terramap/vision/edge_histogram.hpp); then, in order: the global histogram
/// (v h d45 d135 non, shares of all blocks, summing to 1), for grid > 1 the histograms of the
/// grid x grid sub-images (row-major, each summing to 1), and with params.shape the aspect value.
/// The mask is used only for the shape value (its bounding box; an all-zero mask counts as
/// none): the edge histograms always cover the whole crop, so a model never depends on a mask.
/// Throws terramap::Error on an empty crop, another type or a mask of another size / type.
std::vector<float> objectFeatures(const cv::Mat& crop, const cv::Mat& mask, const ObjectFeatureParams& params);
/// Column names of objectFeatures(): "v", ..., "non", then "v_r0c0", ..., then "aspect".
std::vector<std::string> objectFeatureNames(const ObjectFeatureParams& params);

struct ObjectTrainParams {
  std::vector<double> C_grid{1.0, 10.0, 100.0, 1000.0};       ///< each > 0
  std::vector<double> gamma_grid{0.003, 0.01, 0.03, 0.1, 0.3};  ///< standardised features; each > 0
  int folds = 10;          ///< cross-validation folds (grouped: see trainObjectModel); [2, 50]
  double cv_tolerance = 0.0;  ///< parsimony as TerrainClassifierParams; [0, 0.1]
  bool weight_by_count = true;  ///< C of class c is C N / (K N_c)
  unsigned seed = 1;
  void validate() const;
};

/// ObjectFeatureParams' and ObjectTrainParams' settings (object_settings.hpp) bound to their fields.
const Settings<ObjectFeatureParams>& objectFeatureSettings();
const Settings<ObjectTrainParams>& objectTrainSettings();

/// A trained object classifier: feature settings, the classes and one RBF SVM per class pair
/// (one-against-one, MaxWins).
struct ObjectModel {
  ObjectFeatureParams features;
  std::vector<int> classes;   ///< ascending, 2 or 3 of 0, 1, 2
  using Pair = OvoPair;       ///< a, b, svm: decision > 0 votes a (learning/ovo_svm.hpp)
  std::vector<Pair> pairs;    ///< (classes[i], classes[j]), i < j, in that order
  double C = 0, gamma = 0;
  bool trained() const { return !pairs.empty(); }
  int predict(const float* features) const;
  /// Text "terramap-object-model 1"; deserialize throws terramap::Error("object model: ...") on
  /// anything else (as TerrainModel::deserialize).
  std::string serialize() const;
  static ObjectModel deserialize(const std::string& text);
};

/// Training samples: feature rows, their classes and a group per row. Cross-validation folds
/// never split a group (crops cut from one video are near-duplicates: a group is a run of
/// neighbouring files of one source folder).
struct ObjectSamples {
  int dims = 0;
  std::vector<float> X;        ///< row-major
  std::vector<uint8_t> y;      ///< class per row
  std::vector<int> group;      ///< group per row
  size_t size() const { return y.size(); }
};

struct ObjectTrainResult {
  Status status = Status::kNotRun;
  std::string message;
  std::array<size_t, 3> samples{};
  std::vector<CvCell> cv;      ///< every grid cell
  double C = 0, gamma = 0, cv_accuracy = 0, train_accuracy = 0;
  /// Confusion of the chosen cell's cross-validation: [truth][predicted].
  std::array<std::array<size_t, 3>, 3> confusion{};
  size_t support_vectors = 0;
  double cv_ms = 0, train_ms = 0;
};

/// Grouped, class-stratified folds: fold (0 .. folds - 1) per row; all rows of a group share a
/// fold. The groups of each class (a group's class: its most frequent row class) are taken in a
/// seeded random order and each goes to the fold holding the fewest rows of that class so far
/// (ties: fewest rows in all, then the lower fold). Fewer groups than folds leave folds empty.
std::vector<int> groupedFolds(const ObjectSamples& samples, int folds, unsigned seed);

/// A train / test split with fixed C and gamma (e.g. leave one source folder out).
struct ObjectSplitResult {
  size_t tested = 0, correct = 0;
  double accuracy = 0;  ///< correct / tested (0 when nothing is tested)
  std::array<std::array<size_t, 3>, 3> confusion{};  ///< [truth][predicted]
};
/// Trains the one-against-one SVMs on the rows `train` (the classes present there, weighted as
/// trainObjectModel) and classifies the rows `test`. A training set of one class predicts that
/// class. Throws terramap::Error on bad row indices, an empty training set or bad C / gamma.
ObjectSplitResult evaluateObjectSplit(const ObjectSamples& samples, const std::vector<size_t>& train,
                                      const std::vector<size_t>& test, double C, double gamma,
                                      bool weight_by_count = true);

/// Grid search by grouped k-fold cross-validation, then training on all samples. Fewer than two
/// classes gives kFailed with a message; bad sizes or params throw terramap::Error.
ObjectTrainResult trainObjectModel(const ObjectSamples& samples, const ObjectFeatureParams& features,
                                   const ObjectTrainParams& params, ObjectModel& model);

/// Classifies a region with a model (features computed with the model's settings).
int classifyObject(const ObjectModel& model, const cv::Mat& crop, const cv::Mat& mask);

/// A model prepared for classifying many regions (every blob of every frame): the pair SVMs
/// evaluated in float (terramap::FloatRbfSvm, about 4x faster than SvmModel::decision). The class
/// equals ObjectModel::predict's except for rows within float rounding of a decision boundary.
class ObjectClassifier {
 public:
  /// Throws terramap::Error on an untrained model.
  explicit ObjectClassifier(const ObjectModel& model);
  /// MaxWins class of one raw feature row (model().features.dims() values).
  int predict(const float* features) const;
  /// As classifyObject.
  int classify(const cv::Mat& crop, const cv::Mat& mask) const;
  const ObjectModel& model() const { return model_; }

 private:
  struct PairEval {
    int a = 0, b = 0;  // decision > 0 votes a, else b
    FloatRbfSvm rbf;
  };
  ObjectModel model_;
  std::vector<PairEval> evals_;
};

}  // namespace terramap
