#!/usr/bin/env python3
"""terramap's self-supervised camera classifier from Python: a scan labels its image's pixels, an
SVM learns them, every pixel is classified (Zhou et al. 2012 sec. 6, as `terramap selfsup`).

    python3 selfsup_frame.py SCAN IMAGE CALIB [MODEL_OUT] [--select N]

Prints the training pixels, the selected features and the share of ground; MODEL_OUT gets the
visual model (selfsup's visual.model), which then classifies the image again as
`terramap visual-classify` would. With the installed package no PYTHONPATH is needed.
"""
import argparse

import terramap


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scan", help="LIDAR scan (KITTI .bin, PCD, PLY)")
    ap.add_argument("image", help="the camera image taken with it (PNG, JPEG)")
    ap.add_argument("calib", help="calibration: terramap .yaml or KITTI object .txt")
    ap.add_argument("model_out", nargs="?", help="write the visual model here")
    ap.add_argument("--select", type=int, default=5, help="features AdaBoost selects (paper 5)")
    args = ap.parse_args()
    points, _ = terramap.read_scan(args.scan)
    image = terramap.read_image(args.image)
    r = terramap.selfsup(points, image, args.calib, select=args.select)
    if r.status != "ok":
        raise SystemExit(f"selfsup: {r.message}")
    c = r.counts
    ground = (r.mask == 255).mean()
    print(f"selfsup: {c['training_pixels']} training pixels ({c['ground_pixels']} ground, {c['non_ground_pixels']} "
          f"non-ground); features {','.join(r.selected)}; RBF C {r.C:g} gamma {r.gamma:g}; mask "
          f"{image.shape[1]}x{image.shape[0]}, {100 * ground:.1f} % ground; {r.timings['total']:.0f} ms")
    if args.model_out:
        r.model.save(args.model_out)
        again = terramap.VisualModel.load(args.model_out).classify(image, refine=False)
        print(f"visual model -> {args.model_out}; its per-pixel mask equals selfsup's: {bool((again == r.mask_raw).all())}")


if __name__ == "__main__":
    main()
