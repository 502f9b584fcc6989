#!/usr/bin/env python3
"""RGB-D frames to a trajectory and a semantic voxel map (Yi et al. 2014 sec. 4-5) from Python: the
ICL-NUIM / Redwood layout (color/, depth/ in mm, camera.json) read with terramap's readers, each
frame stepped through RgbdMapper, the trajectory written as TUM rows and the map as a PLY.

    python3 rgbd_map.py [SEQUENCE] [OUT_DIR] [--terrain-model M]

Default sequence: the shipped data/icl_rgbd5 (5 ICL-NUIM living-room frames). Writes
OUT_DIR/trajectory.txt (stamp tx ty tz qx qy qz qw) and OUT_DIR/map.ply (x y z red green blue
label: 0 background, 1 sidewalk, 2 road, 3 obstacle, 4 ground, 255 unknown).
"""
import argparse
import json
import os

import numpy as np

import terramap


def default_sequence():
    here = os.path.dirname(os.path.abspath(__file__))
    for d in (os.path.join(terramap.data_dir(), "icl_rgbd5"), os.path.join(here, "..", "..", "data", "icl_rgbd5")):
        if os.path.isdir(d):
            return d
    raise SystemExit("rgbd_map.py: give a sequence folder (no icl_rgbd5 found)")


def write_ply(path, m):
    n = len(m["points"])
    with open(path, "wb") as f:
        f.write(("ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float x\nproperty float y\n"
                 "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
                 "property uchar label\nend_header\n" % n).encode())
        rows = np.zeros(n, dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("r", "u1"), ("g", "u1"), ("b", "u1"),
                                  ("label", "u1")])
        rows["x"], rows["y"], rows["z"] = m["points"][:, 0], m["points"][:, 1], m["points"][:, 2]
        rows["r"], rows["g"], rows["b"] = m["colors"][:, 0], m["colors"][:, 1], m["colors"][:, 2]
        rows["label"] = m["labels"]
        f.write(rows.tobytes())


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sequence", nargs="?", help="folder with color/, depth/ (mm) and camera.json")
    ap.add_argument("out", nargs="?", default="rgbd_map", help="output folder")
    ap.add_argument("--terrain-model", help="a terrain-train model (road / sidewalk / background)")
    args = ap.parse_args()
    seq = args.sequence or default_sequence()
    with open(os.path.join(seq, "camera.json")) as f:
        cam = json.load(f)
    k = cam["intrinsic_matrix"]  # column-major 3x3, as Open3D writes it
    mapper = terramap.RgbdMapper((k[0], k[4], k[6], k[7], cam["width"], cam["height"]), terrain_model=args.terrain_model)
    names = sorted(os.listdir(os.path.join(seq, "color")))
    for i, n in enumerate(names):
        color = terramap.read_image(os.path.join(seq, "color", n))
        depth = terramap.read_depth(os.path.join(seq, "depth", os.path.splitext(n)[0] + ".png"))
        r = mapper.step(color, depth, timestamp=float(i), depth_scale=1000.0)
        t = r["pose"][:3, 3]
        print(f"frame {i}: {r['tracking']:12s} position {t[0]:+.3f} {t[1]:+.3f} {t[2]:+.3f} m; {r['timings']['odometry']:.0f} ms")
    os.makedirs(args.out, exist_ok=True)
    np.savetxt(os.path.join(args.out, "trajectory.txt"), mapper.trajectory, fmt="%.9g",
               header="timestamp tx ty tz qx qy qz qw (camera to world)")
    m = mapper.map_arrays()
    write_ply(os.path.join(args.out, "map.ply"), m)
    classes = {int(c): int((m["labels"] == c).sum()) for c in np.unique(m["labels"])}
    print(f"map: {len(m['points'])} voxels, classes {classes} -> {os.path.join(args.out, 'map.ply')}; "
          f"trajectory -> {os.path.join(args.out, 'trajectory.txt')}")


if __name__ == "__main__":
    main()
