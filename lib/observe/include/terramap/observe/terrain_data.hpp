#pragma once
// Terrain data from observed paths (Yi, Song & Cho 2014 §3.4): random 12x12 patches centred on
// the sidewalk and road path pixels; background candidates by global random sampling, clustered
// by mean shift over their eq. (8) features; a cluster is background when the gap of its mode to
// the mean of both path classes (eq. 5) exceeds that class's distance Dist (eq. 6: lambda standard
// deviations; eq. 7); background patches are drawn from the selected clusters.
//
// The reading of eq. 5-7 (garbled in the paper's text), all in one feature space: the eq. (8)
// features z-scored by the background candidates' own mean and standard deviation (the space
// mean shift clusters in; the deviation floored at min_feature_sd). For each used path class T
// (S sidewalk, R road) with sampled patch features of mean mu_T and standard deviation sigma_T
// (per feature j, population sd, in that space) and each mean-shift mode k:
//   Gap_{T,k} = w sqrt(sum_j (mode_{k,j} - mu_{T,j})^2),  w = 2          (eq. 5)
//   Dist_T    = sqrt(sum_j (lambda sigma_{T,j})^2),   lambda = 2        (eq. 6)
// The paper sets both lambda ("a multiple of the standard deviation", 2) and w ("a weight which
// influences a distance ... set at 2"); w is read here as weighing the gap (without it, w = 1, too
// little passes eq. 7 on simulated streets: seed 1, 120 background patches and 55 % error, against
// 400 and 16 % with w = 2). mu_T and sigma_T may also be estimated robustly (median, 1.4826 MAD;
// robust_spread).
//   BG_k      = 1 iff Gap_{S,k} > Dist_S and Gap_{R,k} > Dist_R         (eq. 7)
// With one usable path class only, eq. (7) tests that class alone.
// Patches: a path pixel (x, y) gives the patch of top-left (x - patch/2, y - patch/2) clipped to
// lie inside the image; distinct positions, drawn at random. Candidates: distinct random
// positions over the whole image (none covering a path pixel of either map when exclude_paths).
// Background: `background` candidates drawn at random from the selected clusters (all of them
// when fewer). When no cluster is selected, the fallback takes the `background` candidates of
// largest min_T |z - mu_T| / Dist_T (those farthest from the path classes) and says so in
// TerrainDataResult::message / fallback. One std::mt19937(seed) draws, in order: sidewalk, road,
// candidates, background; the same inputs and seed give the same patches.
// The scene must be free of movers: people and cars on the paths widen sigma_T and so Dist_T,
// and too little passes eq. (7) (simulated street frames with their movers, seed 1: Dist_S 4.4
// against 3.8 for the empty street, ~110 background patches instead of 400, 25 % terrain error
// instead of 3 %).
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "terramap/core/settings.hpp"
#include "terramap/core/types.hpp"
#include "terramap/learning/mean_shift.hpp"
#include "terramap/observe/path_map.hpp"
#include "terramap/vision/terrain_classifier.hpp"  // TerrainPatch

namespace terramap {

struct TerrainDataParams {
  int patch = 12;                   ///< patch edge (pixels); paper 12; [4, 64]
  size_t sidewalk = 200, road = 200, background = 400;  ///< patches wanted; paper 200 / 200 / 400
  size_t candidates = 1500;         ///< global random background candidates; [1, 100000] (2500 was no better)
  double lambda = 2.0;              ///< eq. (6): standard deviations of Dist; paper 2; (0, 10]
  /// mu and sigma of eq. (5-6) as the median and 1.4826 x the median absolute deviation of the
  /// path patches' features (a robust estimate of the same Gaussian: path patches that straddle a
  /// kerb or a mislabelled path do not widen Dist); false = mean and standard deviation (paper).
  bool robust_spread = false;
  /// Floor of the standardisation scale (eq. 8 features are 0..1): a feature nearly constant over
  /// the candidates does not turn small differences into many deviations; (0, 1].
  double min_feature_sd = 0.05;
  double gap_weight = 2.0;          ///< w of eq. (5): the gap is weighed by w; paper 2; (0, 10]
  double edge_threshold = 24.0;     ///< eq. (8) edge threshold (as TerrainClassifierParams)
  /// Mean shift over the standardised candidate features (the candidates' own z-scores), bandwidth
  /// 0.2 (the paper gives none). Chosen on simulated streets (seeds 1 2 3 5 8, paths from the truth):
  /// 0.2 gave 1.9-2.2 % mean terrain error against 3.1-3.8 % for 0.3-0.5 and up to 62 % on one
  /// seed for 0.7, because a wide kernel makes the grass one cluster within Dist of the sidewalk
  /// class and no grass reaches the background. 0.2 gives many small clusters (~1/3 of the
  /// candidates), so eq. (7) decides on local modes.
  MeanShiftParams mean_shift{0.2};
  /// A candidate whose patch covers a path pixel is not a background candidate.
  bool exclude_paths = true;
  unsigned seed = 1;
  void validate() const;
};

/// TerrainDataParams' settings (observe_settings.hpp) bound to their fields; validate() reads them.
const Settings<TerrainDataParams>& terrainDataSettings();

struct TerrainDataResult {
  Status status = Status::kNotRun;  ///< kFailed (message) when no path class is usable
  /// Why status is kFailed; with kOk, a note when the fallback chose the background (else empty).
  std::string message;
  std::array<size_t, 3> patches{};  ///< background, sidewalk, road
  std::array<bool, 3> used{};       ///< path classes used (index 1 sidewalk, 2 road; 0 unused)
  size_t candidates = 0, clusters = 0, background_clusters = 0;
  size_t selected_candidates = 0;   ///< candidates in the selected (background) clusters
  /// No cluster passed eq. (7): the background patches are the candidates of largest
  /// min over the used classes T of |z - mu_T| / Dist_T (their own normalised gap), message says so.
  bool fallback = false;
  std::array<double, 3> dist{};     ///< eq. (6) Dist of sidewalk (index 1) and road (2), standardised units
  /// Per cluster (mean shift order, size descending): size, gap to sidewalk, gap to road (eq. 5,
  /// standardised units; -1 for a class not used).
  std::vector<std::array<double, 3>> gaps;
  std::vector<uint8_t> background;  ///< per cluster: 1 when eq. (7) selected it
  size_t mean_shift_iterations = 0, mean_shift_scans = 0;  ///< MeanShiftResult's iterations, scans
  double mean_shift_ms = 0, ms = 0;
};

/// Terrain training patches (top-left corners, classes 0/1/2) from the paths over `scene_bgr8`
/// (the scene without movers: MOG2's background image). A path class that is not usable
/// (PathMaps::sidewalkUsable / roadUsable) gives no patches and the gap test uses the other class
/// only. Throws terramap::Error on an empty image, maps of another size or invalid params.
std::vector<TerrainPatch> sampleTerrainData(const cv::Mat& scene_bgr8, const PathMaps& maps, const PathParams& path_params,
                                            const TerrainDataParams& params, TerrainDataResult* result = nullptr);

}  // namespace terramap
