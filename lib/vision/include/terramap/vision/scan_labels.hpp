#pragma once
// The scan's own labels as an image (beyond Zhou et al. 2012): every labelled return spread over
// the pixels the scanner sampled around it, for painting them over a classifier's mask (online
// learning's lidar_labels). Single-threaded, no I/O.
#include <vector>

#include <opencv2/core.hpp>

#include "terramap/vision/training_set.hpp"

namespace terramap {

/// The label image of the scan's labelled pixels `px` (eq. 16 labels and camera depths), for an
/// image of `size` (every pixel inside it): 0 unlabelled (a classifier's mask stays there),
/// 1 ground, 2 non-ground. The labels spread as the scanner samples the scene:
/// 1. each labelled pixel is widened by `r` px along its row (the azimuth step); a non-ground
///    point wins a pixel over a ground one;
/// 2. in each column, between two non-ground pixels at most `obstacle_gap` px apart, all becomes
///    non-ground unless a ground pixel between them is no farther than the farther of the two by
///    more than 0.5 m + 10 %: ground the camera sees there would have been sampled by the rings
///    between them, so the gap is the obstacle's dark paint or glass, and a ground return farther
///    than the obstacle on both sides was seen through its glass (a car's window, between the
///    door and the roof);
/// 3. in each column, the gap between two labelled pixels at most `gap` px apart is filled by the
///    nearer one's label (the rings' spacing: the same label across the gap, or the upper half the
///    upper label and the lower half the lower one);
/// 4. in each row, as in 2, and only between two non-ground pixels whose depths agree within
///    0.5 m + 10 % of the nearer (one surface: a car's side between its pillars, whose windows
///    return nothing or the ground beyond on every ring that crosses them).
cv::Mat lidarLabelImage(const std::vector<TrainingPixel>& px, int r, int gap, int obstacle_gap, cv::Size size);

/// The training-set parameters of the scan's labels, from a training set's `training`: every
/// in-view point's eq. (16) label with T1 = min(training T1, t1) and T2 = min(training T2, T1 / 2)
/// (the points between, e.g. the bases of tall grass and bushes, stay unlabelled: calling them
/// ground cost 0.04 mIoU on the dense simulated forests), no purity test
/// (it keeps training pixels away from the boundaries between ground and obstacles, exactly where
/// these labels are wanted), the occlusion test over the purity radius (the scanner sees the
/// ground just past an obstacle's edge that the camera, lower and to the side, sees as the
/// obstacle: on KITTI raw frame 0, ground labels on the cars' sides), a ground point occluded by
/// nearer obstacle points only (the plain test over that radius drops the whole road beyond 15 m,
/// whose nearer part projects just below it: on KITTI raw frame 20 the road between the cars ahead
/// had no label).
TrainingSetParams scanLabelParams(const TrainingSetParams& training, double t1);

}  // namespace terramap
