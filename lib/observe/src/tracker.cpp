// Yi, Song & Cho 2014 §3.3, Algorithm 1 (data collection and association) and eq. (4): a
// detection joins the known object it matches by size and position (nearest first, one blob per
// object), or starts a new object; every T observations an object is due for path extraction.
#include "terramap/observe/tracker.hpp"
#include "terramap/observe/observe_settings.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>

#include "terramap/core/error.hpp"
#include "terramap/core/timer.hpp"

namespace terramap {

namespace {

cv::Point2f centre(const cv::Rect& r) { return cv::Point2f(r.x + 0.5f * r.width, r.y + 0.5f * r.height); }

/// Algorithm 2 line 5: the path point is the bottom centre of the box (image pixels, y down).
cv::Point2f bottomCentre(const cv::Rect& r) { return cv::Point2f(r.x + 0.5f * r.width, float(r.y + r.height)); }

double ratio(int a, int b) {
  const double x = std::max(1, a), y = std::max(1, b);
  return x > y ? x / y : y / x;
}

}  // namespace

const Settings<TrackerParams>& trackerSettings() {
  using P = TrackerParams;
  static const Settings<P> t = [] {
    const auto& d = trackerSettingInfo();
    Settings<P> v = {
        setting::bound<P>(d, "max_centre_distance", [](auto& p) -> auto& { return p.max_centre_distance; }),
        setting::bound<P>(d, "max_size_ratio", [](auto& p) -> auto& { return p.max_size_ratio; }),
        setting::bound<P>(d, "max_missed", [](auto& p) -> auto& { return p.max_missed; }),
        setting::bound<P>(d, "extract_every", [](auto& p) -> auto& { return p.extract_every; }),
    };
    require(v.size() == d.size(), "trackerSettings: a described setting has no field");
    return v;
  }();
  return t;
}

void TrackerParams::validate() const {
  checkSettings(trackerSettings(), *this);  // each setting's range, from its description
}

cv::Point2f TrackedObject::predictedCentre(int frame) const {
  return centre(box) + velocity * float(frame - last_frame);
}

Tracker::Tracker(const TrackerParams& params) : params_(params) { params_.validate(); }

const TrackedObject* Tracker::find(int id) const {
  if (id < 1 || size_t(id) > objects_.size()) return nullptr;
  return &objects_[size_t(id - 1)];  // ids are 1, 2, ... in order
}

TrackerResult Tracker::update(int frame, const std::vector<Blob>& blobs, const std::vector<double>& votes) {
  require(frame >= 0, "tracker: frame " + std::to_string(frame) + ": frame indices start at 0");
  require(frame > last_frame_, "tracker: frame " + std::to_string(frame) + " does not follow frame " +
                                   std::to_string(last_frame_) + " (frames must increase)");
  require(votes.empty() || votes.size() == blobs.size(),
          "tracker: frame " + std::to_string(frame) + ": " + std::to_string(votes.size()) + " votes for " +
              std::to_string(blobs.size()) + " blobs");
  last_frame_ = frame;
  Timer timer;
  TrackerResult r;
  r.blob_object.assign(blobs.size(), 0);

  // Candidate pairs (object, blob) that agree in position and size, nearest first.
  std::vector<std::tuple<double, size_t, size_t>> pairs;
  for (size_t i = 0; i < objects_.size(); ++i) {
    const TrackedObject& o = objects_[i];
    if (o.finished) continue;
    const cv::Point2f pc = o.predictedCentre(frame);
    const double gate = params_.max_centre_distance * std::hypot(double(o.box.width), double(o.box.height));
    for (size_t j = 0; j < blobs.size(); ++j) {
      const cv::Rect& b = blobs[j].box;
      if (ratio(b.width, o.box.width) > params_.max_size_ratio ||
          ratio(b.height, o.box.height) > params_.max_size_ratio)
        continue;
      const cv::Point2f d = centre(b) - pc;
      const double dist = std::hypot(double(d.x), double(d.y));
      if (dist <= gate) pairs.emplace_back(dist, i, j);
    }
  }
  std::sort(pairs.begin(), pairs.end());

  std::vector<char> object_taken(objects_.size(), 0), blob_taken(blobs.size(), 0);
  auto observe = [&](TrackedObject& o, size_t j) {
    const Blob& b = blobs[j];
    // Algorithm 1 (2a): the location joins the history, the volume is replaced, n grows by one
    // and the classifier's label of this detection is added to l.
    o.path.push_back(bottomCentre(b.box));
    o.frames.push_back(frame);
    o.box = b.box;
    ++o.observations;
    if (!votes.empty()) o.vote += votes[j];
    o.missed = 0;
    o.last_frame = frame;
    // Algorithm 1 (3): path extraction every T observations.
    if (o.observations % params_.extract_every == 0) r.due.push_back(o.id);
    r.blob_object[j] = o.id;
  };
  for (const auto& [dist, i, j] : pairs) {
    if (object_taken[i] || blob_taken[j]) continue;
    object_taken[i] = blob_taken[j] = 1;
    TrackedObject& o = objects_[i];
    const cv::Point2f step = (centre(blobs[j].box) - centre(o.box)) / float(frame - o.last_frame);
    // Constant-velocity model, smoothed over the observations.
    o.velocity = o.observations >= 2 ? 0.5f * (o.velocity + step) : step;
    observe(o, j);
    ++r.matched;
  }

  // Objects not seen this frame age; after max_missed frames they are finished.
  for (size_t i = 0; i < objects_.size(); ++i) {
    TrackedObject& o = objects_[i];
    if (o.finished || object_taken[i]) continue;
    o.missed = frame - o.last_frame;
    if (o.missed > params_.max_missed) {
      o.finished = true;
      ++r.finished;
    }
  }

  // Detections that matched nothing start new objects.
  for (size_t j = 0; j < blobs.size(); ++j) {
    if (blob_taken[j]) continue;
    TrackedObject o;
    o.id = int(objects_.size()) + 1;
    o.first_frame = frame;
    objects_.push_back(std::move(o));
    observe(objects_.back(), j);
    ++r.created;
  }
  for (const TrackedObject& o : objects_) r.active += !o.finished;
  r.ms = timer.ms();
  r.status = Status::kOk;
  return r;
}

}  // namespace terramap
