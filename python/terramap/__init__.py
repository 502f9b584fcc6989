"""terramap: self-supervised terrain learning from LIDAR, cameras and RGB-D sensors.

The C++ library's pipelines with numpy arrays in and out. Keyword arguments are named as the
command-line flags (with '_' for '-') and checked against the same settings tables:

    import terramap
    points, fields = terramap.read_scan("scan.bin")          # (N, 4) float32: x y z intensity
    result = terramap.ground(points, model="vehicle", ground_above=0.25)
    result.labels                                            # (N,) uint8: 1 ground, 0 non-ground, 2 not classified

    estimator = terramap.GroundEstimator("vehicle")          # set up once, for a 10 Hz loop
    for scan in scans:
        labels = estimator.estimate(scan).labels

    image = terramap.read_image("frame.png")                 # (H, W, 3) uint8 RGB
    r = terramap.selfsup(points, image, "calib.yaml")        # the camera classifier of one frame
    r.mask                                                   # (H, W) uint8: 255 ground
    online = terramap.OnlineLearner(lidar_every=10)          # sec. 7, frame after frame
    record = online.step(image, points, calib="calib.yaml")

The camera pipelines (read_image, read_depth, read_calibration, Camera, selfsup, SelfSupResult, VisualModel,
OnlineLearner, RgbdOdometry, RgbdMapper, ObjectClassifier, Observer, simulate_forest / _street /
_rgbd) live in a second module that loads
OpenCV; it is imported on first use, so `import terramap` for the LIDAR pipeline stays lean.

Errors: terramap.Error (a ValueError) for bad input, terramap.FileError (an OSError) naming the
file; TypeError / ValueError for a wrong keyword argument.
"""
from ._terramap import (  # noqa: F401
    Bag,
    BagReader,
    Error,
    FileError,
    GroundEstimator,
    GroundResult,
    __version__,
    data_dir,
    ground,
    read_scan,
    traj_eval,
    write_labels,
)

_CAMERA = ("BagFrames", "Camera", "ObjectClassifier", "Observer", "OnlineLearner", "RgbdMapper", "RgbdOdometry", "SelfSupResult", "VisualModel",
           "read_bag_frames", "read_calibration", "read_depth", "read_image", "selfsup", "simulate_forest", "simulate_rgbd",
           "simulate_street")

__all__ = ["Bag", "Error", "FileError", "GroundEstimator", "GroundResult", "data_dir", "ground", "read_scan", "traj_eval",
           "write_labels", *_CAMERA]


def __getattr__(name):
    """The camera pipelines, from _terramap_camera on first use (PEP 562)."""
    if name in _CAMERA:
        from . import _terramap_camera

        value = getattr(_terramap_camera, name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'terramap' has no attribute '{name}'")


def __dir__():
    return sorted(list(globals()) + list(_CAMERA))
