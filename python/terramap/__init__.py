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

Errors: terramap.Error (a ValueError) for bad input, terramap.FileError (an OSError) naming the
file; TypeError / ValueError for a wrong keyword argument.
"""
from ._terramap import (  # noqa: F401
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

__all__ = ["Error", "FileError", "GroundEstimator", "GroundResult", "data_dir", "ground", "read_scan", "traj_eval", "write_labels"]
