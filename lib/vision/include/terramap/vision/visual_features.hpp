#pragma once
// Dense visual features of an image (Zhou et al. 2012 §6.2): the paper's 15 candidate features
// [R, G, B, H, S, V] and nine Haar responses on the grey image (vertical, horizontal, diagonal at
// three window sizes, 3x3, 7x7, 11x11 by default), then three texture features beyond the paper
// (the grey image's local standard deviation at the three window sizes), one CV_32F map per
// feature, image size.
//
// Scaling (every map is float, one value per pixel, no pixel left undefined):
//   R, G, B  value / 255, in [0, 1].
//   H, S, V  the hexcone HSV of OpenCV's float cv::COLOR_BGR2HSV (computed here from the 8-bit
//            pixel, no temporaries): V = max(R,G,B) / 255; S = (max - min) / max (0 for black);
//            H = hue in degrees / 360, in [0, 1) (0 for grey pixels; red 0, green 1/3, blue 2/3).
//            Not the 8-bit COLOR_BGR2HSV_FULL, whose hue is quantised to 256 steps.
//   grey     (0.299 R + 0.587 G + 0.114 B) / 255 (OpenCV's COLOR_BGR2GRAY weights), in [0, 1],
//            not rounded to 8 bits.
//   Haar     for an odd window size n, half = n / 2, centred at pixel (x = column, y = row); the
//            centre row and centre column belong to neither half:
//              vertical   = mean(grey, rows [y-half, y+half], cols [x-half, x-1])    (left)
//                         - mean(grey, rows [y-half, y+half], cols [x+1, x+half])    (right)
//              horizontal = mean(grey, rows [y-half, y-1], cols [x-half, x+half])    (top)
//                         - mean(grey, rows [y+1, y+half], cols [x-half, x+half])    (bottom)
//              diagonal   = mean(top-left + bottom-right quadrants)
//                         - mean(top-right + bottom-left quadrants),
//                           quadrants = rows [y-half, y-1] or [y+1, y+half] x
//                                       cols [x-half, x-1] or [x+1, x+half]
//            in [-1, 1]. A left-dark / right-bright step gives a negative vertical response, a
//            top-dark / bottom-bright step a negative horizontal one.
//            Outside the image the grey value is that of the nearest border pixel (replicated).
//   std      (texture, beyond the paper) for the window size n: the standard deviation of the
//            grey over the n x n window centred at the pixel, sqrt(max(0, E[g^2] - E[g]^2)), in
//            [0, 0.5]; border replicated. Always of the unsmoothed image (the box pre-filter,
//            VisualFeatureParams::smoothing, would erase the texture it measures): asphalt's
//            grain against a car's smooth paint and glass, which the colours and the
//            antisymmetric Haar responses do not separate.
//
// Cost: one cv::integral (CV_64F sums) of the grey image padded by the largest enabled
// half-window; every Haar response is a fixed number of integral-image lookups (6 for vertical or
// horizontal, 16 for diagonal), independent of the window size; the texture features add the
// squared sums (8 lookups each). Single-threaded.
#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "terramap/core/settings.hpp"

namespace terramap {

/// Number of candidate visual features: the paper's 15, then the 3 texture features.
constexpr int kNumVisualFeatures = 18;
/// Number of the paper's candidate features (Zhou et al. 2012 §6.2): the first 15 indices.
constexpr int kNumPaperVisualFeatures = 15;

/// Indices of the features in visualFeatureNames() order.
enum VisualFeature : int {
  kFeatR = 0, kFeatG, kFeatB, kFeatH, kFeatS, kFeatV,
  kFeatHaarV0, kFeatHaarH0, kFeatHaarD0,   ///< haar_sizes[0] (3x3)
  kFeatHaarV1, kFeatHaarH1, kFeatHaarD1,   ///< haar_sizes[1] (7x7)
  kFeatHaarV2, kFeatHaarH2, kFeatHaarD2,   ///< haar_sizes[2] (11x11)
  kFeatStd0, kFeatStd1, kFeatStd2,         ///< texture: local standard deviation, haar_sizes[0..2]
};

/// {"R","G","B","H","S","V","haar_v3","haar_h3","haar_d3","haar_v7","haar_h7","haar_d7",
///  "haar_v11","haar_h11","haar_d11","std3","std7","std11"}. The numbers are those of the default sizes: the names are
/// fixed even when VisualFeatureParams::haar_sizes differ (the index is what counts).
const std::array<std::string, kNumVisualFeatures>& visualFeatureNames();

/// Index of a feature by its name in visualFeatureNames(); throws terramap::Error when unknown.
int visualFeatureIndex(const std::string& name);

struct VisualFeatureParams {
  /// Haar window sizes (pixels), scale 0, 1, 2. Each odd, >= 3, <= 63.
  std::array<int, 3> haar_sizes{{3, 7, 11}};
  /// Box pre-filter of the image before every feature (pixels, odd, [1, 255]; 1 = none, the
  /// paper's per-pixel features). At high resolution a pixel is a tiny patch of texture: a
  /// box of a few pixels turns the colour features into local means (beyond the paper).
  int smoothing = 1;

  /// Each setting described once (key, unit, range, help); validate() checks their ranges.
  static const Settings<VisualFeatureParams>& settings();
  /// Throws terramap::Error (one line) unless every size is odd and in [3, 63] and smoothing
  /// is odd and in [1, 255].
  void validate() const;
};

/// Parameters for an image `width` pixels wide, scaled from the paper's sizes at a 640-pixel
/// reference: Haar windows 3, 7, 11 times width / 640 and a box pre-filter of width / 64
/// (each rounded to the nearest odd number, at least 3 resp. 1). 640 gives {3, 7, 11} and 11;
/// 1920 (RELLIS) {9, 21, 33} and 31; 1242 (KITTI) {5, 13, 21} and 19.
VisualFeatureParams scaledVisualFeatureParams(int width);

/// Which features to compute, indexed as visualFeatureNames().
using VisualFeatureMask = std::array<bool, kNumVisualFeatures>;

/// A mask with every feature enabled.
VisualFeatureMask allVisualFeatures();

/// A mask with only the given indices enabled; throws terramap::Error on an index out of [0, 18).
VisualFeatureMask visualFeatureMask(const std::vector<int>& indices);

/// Computes all 18 maps of a CV_8UC3 BGR image (as cv::imread loads it; any stride). `out` is
/// resized to 18; out[i] is a CV_32F map of the image's size. As with cv::Mat::create, a map
/// already of that size and type keeps its buffer and is overwritten (calling again with the
/// same `out` allocates nothing for the outputs, frame after frame): clone() a map to keep it,
/// since a Mat header sharing its buffer sees the new values. Throws terramap::Error on an empty
/// image, a type other than CV_8UC3, or invalid params (out is then untouched).
void computeVisualFeatures(const cv::Mat& bgr8, const VisualFeatureParams& params,
                           std::vector<cv::Mat>& out);

/// As above, computing only the enabled features: out has 18 entries and out[i] is released
/// (empty) for a disabled feature. The grey integral image is built only when a Haar feature is
/// enabled, and only up to the largest enabled window. Values equal those of the full version.
void computeVisualFeatures(const cv::Mat& bgr8, const VisualFeatureParams& params,
                           const VisualFeatureMask& enabled, std::vector<cv::Mat>& out);

}  // namespace terramap
