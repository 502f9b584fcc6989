terramap_calibration: 1
image: {width: 640, height: 0}
intrinsics: {fx: 500, fy: 501, cx: 320, cy: 240}
distortion: {k1: 0.1, p2: -0.01}
T_cam_lidar:
  rotation: [0, -1, 0, 0, 0, -1, 1, 0, 0]
  translation: [0.1, 0.2, 0.3]
