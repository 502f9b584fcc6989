#!/usr/bin/env python3
"""terramap's LIDAR ground pipeline from Python: read a scan, label it, write the labels.

    python3 ground_scan.py SCAN [OUT.label] [--model vehicle|airborne|FILE]

Prints the counts and the pipeline's own time. With the installed package
(cmake --install, or the python3-terramap .deb) no PYTHONPATH is needed; from a build tree, put
<build>/python on PYTHONPATH.
"""
import argparse

import terramap


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scan", help="KITTI .bin, PCD, PLY or LAS")
    ap.add_argument("out", nargs="?", help="write the labels here (KITTI .label: 1 ground, 0 non-ground, 2 not classified)")
    ap.add_argument("--model", default="vehicle", help="vehicle, airborne or a model file")
    args = ap.parse_args()
    points, fields = terramap.read_scan(args.scan)
    result = terramap.ground(points, model=args.model)
    c = result.counts
    print(f"ground: {c['points']} points ({' '.join(fields)}, {points.dtype}), {c['ground']} ground, "
          f"{c['non_ground']} non-ground, {c['unclassified']} not classified; {result.timings['total']:.1f} ms")
    if args.out:
        terramap.write_labels(args.out, result.labels)


if __name__ == "__main__":
    main()
