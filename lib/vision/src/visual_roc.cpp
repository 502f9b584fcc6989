#include "terramap/vision/visual_roc.hpp"

#include <algorithm>

#include "terramap/core/error.hpp"
#include "terramap/core/interrupt.hpp"
#include "terramap/core/timer.hpp"
#include "terramap/vision/visual_features.hpp"
#include "terramap/vision/visual_train_settings.hpp"

namespace terramap {

const Settings<FeatureSetRocParams>& FeatureSetRocParams::settings() {
  using P = FeatureSetRocParams;
  static const Settings<P> t = {
      setting::bound<P>(featureSetRocSettingInfo(), "roc_pixels", [](auto& p) -> auto& { return p.roc_pixels; }),
  };
  return t;
}

void FeatureSetRocParams::validate() const { checkSettings(settings(), *this, "ROC"); }

FeatureSetRocResult compareFeatureSets(const cv::Mat& bgr8, const std::vector<TrainingPixel>& pixels,
                                       const VisualModel& selected, const cv::Mat& truth,
                                       const FeatureSetRocParams& params) {
  params.validate();
  require(bgr8.type() == CV_8UC3, "compareFeatureSets: the image must be CV_8UC3");
  require(truth.type() == CV_8UC1 && truth.size() == bgr8.size(),
          "compareFeatureSets: the truth must be CV_8UC1 of the image's size");
  FeatureSetRocResult r;
  // Regular sample of the evaluated truth pixels.
  size_t evaluated = 0;
  for (int y = 0; y < truth.rows; ++y)
    for (int x = 0; x < truth.cols; ++x) evaluated += truth.at<uint8_t>(y, x) != 2;
  const size_t step = std::max<size_t>(1, evaluated / params.roc_pixels);
  std::vector<cv::Point> sample;
  std::vector<int8_t> labels;
  size_t k = 0;
  for (int y = 0; y < truth.rows; ++y)
    for (int x = 0; x < truth.cols; ++x) {
      const uint8_t t = truth.at<uint8_t>(y, x);
      if (t == 2) continue;
      if (k++ % step == 0) {
        sample.push_back({x, y});
        labels.push_back(t == 1 ? 1 : -1);
      }
    }
  r.sampled = sample.size();
  std::vector<cv::Mat> maps;
  computeVisualFeatures(bgr8, selected.features, maps);
  std::vector<int> all(kNumVisualFeatures), rest;
  for (int f = 0; f < kNumVisualFeatures; ++f) {
    all[size_t(f)] = f;
    if (std::find(selected.selected.begin(), selected.selected.end(), f) == selected.selected.end()) rest.push_back(f);
  }
  VisualTrainParams tp;
  tp.features = selected.features;
  const std::pair<const char*, const std::vector<int>*> sets[] = {
      {"selected", &selected.selected}, {"all", &all}, {"remaining", &rest}};
  for (const auto& s : sets) {
    if (s.second->empty()) continue;
    throwIfInterrupted();
    Timer t;
    VisualModel trained;
    const VisualModel* use = &selected;
    if (std::string(s.first) != "selected") {
      const VisualTrainResult tr = trainVisualModelOn(bgr8, pixels, tp, *s.second, trained);
      if (tr.status != Status::kOk) {
        r.status = Status::kFailed;
        r.message = tr.message;
        return r;
      }
      use = &trained;
    }
    std::vector<float> scores(sample.size()), row(use->selected.size());
    size_t correct = 0;
    for (size_t i = 0; i < sample.size(); ++i) {
      for (size_t d = 0; d < use->selected.size(); ++d)
        row[d] = maps[size_t(use->selected[d])].at<float>(sample[i].y, sample[i].x);
      scores[i] = float(use->svm.decision(row.data()));
      correct += (scores[i] > 0) == (labels[i] > 0);
    }
    FeatureSetRoc out;
    out.name = s.first;
    out.features = use->selected;
    out.curve = rocCurve(scores, labels);
    out.accuracy = sample.empty() ? 0.0 : double(correct) / double(sample.size());
    out.support_vectors = use->svm.supportVectors().size();
    out.ms = t.ms();
    r.sets.push_back(std::move(out));
  }
  r.status = Status::kOk;
  return r;
}

}  // namespace terramap
