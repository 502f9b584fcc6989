#pragma once
// Procedural street scene for terrain learning by watching (Yi, Song, Cho 2014): a still camera
// high over a street (issue: scene simulator, part 2).
//
// The world: a road along x (|y| < 3.5 m, a zebra crossing at x = 0), sidewalks
// (3.5 <= |y| < 5.5 m), grass beyond with trees, and a wall at y = 14 m. Pedestrians walk along
// the sidewalks at 1.0-1.6 m/s and some cross the road on the crossing. A pedestrian is a figure
// of spheres, ellipsoids and capsules, 1.6-1.9 m tall, about 0.45 m across the shoulders, facing
// its walking direction (also on the crossing, the turns smoothed): a head (skin, hair), neck,
// shoulders and torso (shirt), pelvis and legs (trousers) with shoes; the legs swing with the
// gait phase (1.8-2 steps/s, the knee bending in the swing phase, the body bobbing so the lower
// foot is on the ground), the arms (sleeves long or short, hands) swing against the legs.
// Vehicles (boxes 3.8-4.8 x 1.7-1.9 x 1.4-1.6 m, the upper part dark: windows) drive along
// their lane at 5-12 m/s. A low sun casts shadows of everything;
// occlusions follow from ray casting; the image gets Gaussian noise. The camera: 768x576 (PETS 2009 size), fx = fy = 620, at (-14, -16, 9) m
// looking at (2, 0, 0).
// Truth: terrain per pixel (0 background, 1 sidewalk, 2 road, of the empty street), and per frame
// every object in view: class (0 person, 1 vehicle), the image box of its 3D bounding box (of the
// figure in its pose of that frame), its visible pixel count (occlusion) and a per-pixel id map.
// The same seed gives the same bytes.
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "terramap/core/settings.hpp"

namespace terramap::sim {

struct StreetParams {
  unsigned seed = 1;
  double fps = 10.0;            ///< frames per second, (0, 60]
  double people_rate = 0.4;     ///< pedestrians entering per second, [0, 5]
  double vehicle_rate = 0.12;   ///< vehicles entering per second, [0, 2]
  double crossing_share = 0.3;  ///< share of pedestrians crossing the road, [0, 1]
  double noise = 0.02;          ///< image noise sigma (of 1), [0, 0.2]
  void validate() const;
};

/// Every setting of the scene bound to its field: the ones `simulate` takes as described by
/// simulateSettingInfo() (sim_settings.hpp), and the rest; validate() checks their ranges.
const Settings<StreetParams>& streetSettings();

struct StreetObject {
  int id = 0;
  int cls = 0;               ///< 0 person, 1 vehicle
  cv::Rect box;              ///< image box of the 3D bounding box, clipped to the image
  int visible_pixels = 0;    ///< pixels where the object is the nearest surface
};

struct StreetFrame {
  cv::Mat image;                     ///< CV_8UC3 BGR
  std::vector<StreetObject> objects; ///< objects with at least one visible pixel, by id
  cv::Mat ids;                       ///< CV_32SC1: id of the object seen at each pixel, 0 none
};

class StreetSimulator {
 public:
  StreetSimulator(const StreetParams& params, int frames);
  ~StreetSimulator();
  /// CV_8UC1: 0 background, 1 sidewalk, 2 road (the street without moving objects).
  cv::Mat terrainTruth() const;
  StreetFrame frame(int k) const;
  int width() const;
  int height() const;

 private:
  struct World;
  std::unique_ptr<World> w_;
};

}  // namespace terramap::sim
