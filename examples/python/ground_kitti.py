#!/usr/bin/env python3
"""A KITTI scan, its ground labels, and a picture of them (matplotlib): the LIDAR ground pipeline
(Zhou et al. 2012 sec. 5) from Python.

    python3 ground_kitti.py [SCAN.bin] [OUT.png] [--model vehicle|FILE]

Default scan: the shipped KITTI odometry 00 frame 0 (data/scans/kitti00_000000.bin, found from
terramap.data_dir()'s folder or the source tree). The picture is a bird's-eye view, 40 m around
the sensor: ground green, non-ground red, not classified grey.
"""
import argparse
import os

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import terramap  # noqa: E402


def default_scan():
    here = os.path.dirname(os.path.abspath(__file__))
    for d in (os.path.join(terramap.data_dir(), "scans"), os.path.join(here, "..", "..", "data", "scans")):
        f = os.path.join(d, "kitti00_000000.bin")
        if os.path.exists(f):
            return f
    raise SystemExit("ground_kitti.py: give a scan (no kitti00_000000.bin found)")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scan", nargs="?", help="KITTI .bin (or PCD, PLY, LAS)")
    ap.add_argument("out", nargs="?", default="ground_kitti.png", help="the picture (PNG)")
    ap.add_argument("--model", default="vehicle", help="vehicle, airborne or a model file")
    args = ap.parse_args()
    scan = args.scan or default_scan()
    points, _ = terramap.read_scan(scan)
    r = terramap.ground(points, model=args.model)
    c = r.counts
    print(f"ground: {os.path.basename(scan)}: {c['points']} points, {c['ground']} ground, {c['non_ground']} non-ground, "
          f"{c['unclassified']} not classified; {r.timings['total']:.1f} ms")
    near = (np.abs(points[:, 0]) < 40) & (np.abs(points[:, 1]) < 40)
    fig, ax = plt.subplots(figsize=(8, 8), dpi=100)
    for label, colour, name in ((2, "#999999", "not classified"), (1, "#2ca02c", "ground"), (0, "#d62728", "non-ground")):
        m = near & (r.labels == label)
        ax.scatter(points[m, 0], points[m, 1], s=0.3, c=colour, label=f"{name} ({int(m.sum())})", linewidths=0)
    ax.set_aspect("equal")
    ax.set_xlim(-40, 40)
    ax.set_ylim(-40, 40)
    ax.set_xlabel("x (m, forward)")
    ax.set_ylabel("y (m, left)")
    ax.set_title(f"terramap ground, {args.model} model: {os.path.basename(scan)}")
    ax.legend(loc="upper right", markerscale=12)
    fig.tight_layout()
    fig.savefig(args.out)
    print(f"picture -> {args.out}")


if __name__ == "__main__":
    main()
