terramap_calibration: 1
image: {width: 640, height: 480}
intrinsics: {fx: 500, fy: 500.5, cx: 320, cy: 240}
T_cam_lidar:
  quaternion: {w: 0.5, x: -0.5, y: 0.5, z: -0.5}
  translation: [0.1, -0.2, 0.3]
projection: [500, 0, 320, 0, 0, 500, 240, 0, 0, 0, 1, 0]
