#!/usr/bin/env python3
"""Online learning along a simulated forest traverse (Zhou et al. 2012 sec. 7) from Python: the
traverse is simulated into a folder, the learner steps through its frames (a scan when it wants
one), and each frame's mask is scored against the simulator's truth; the per-frame accuracy and
ground IoU are plotted (matplotlib).

    python3 online_traverse.py [OUT_DIR] [--frames N] [--seed S] [--lidar-every K]

Writes OUT_DIR/forest/ (the simulated traverse, as `terramap simulate forest`), OUT_DIR/online.png
and OUT_DIR/online.csv (frame, accuracy, ground_iou, trigger, training_size). Truth: gt_2 ids 1 soil
and 2 grass are ground; id 0 (no return) is left out, as `terramap online` leaves it out of the accuracy.
"""
import argparse
import csv
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import terramap  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", nargs="?", default="online_traverse", help="output folder")
    ap.add_argument("--frames", type=int, default=20)
    ap.add_argument("--seed", type=int, default=11)
    ap.add_argument("--lidar-every", type=int, default=10, help="a LIDAR refresh every K frames (0 = never)")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    seq = os.path.join(args.out, "forest")
    terramap.simulate_forest(args.frames, seq, seed=args.seed, force=True)
    learner = terramap.OnlineLearner(lidar_every=args.lidar_every)
    calib = os.path.join(seq, "calib.yaml")
    rows = []
    for k in range(args.frames):
        name = "%06d" % k
        image = terramap.read_image(os.path.join(seq, "image_2", name + ".png"))
        points = None
        if learner.wants_scan:
            points, _ = terramap.read_scan(os.path.join(seq, "velodyne", name + ".bin"))
        rec = learner.step(image, points, calib=calib if k == 0 else None)
        truth = terramap.read_image(os.path.join(seq, "gt_2", name + ".png"))[:, :, 0]
        scored = truth != 0
        ground = (truth == 1) | (truth == 2)
        called = rec["mask"] == 255
        accuracy = float((called == ground)[scored].mean())
        iou = float((called & ground).sum() / max(1, (called | ground)[scored].sum()))
        rows.append((k, accuracy, iou, rec["trigger"], rec["training_size"]))
        print(f"frame {k:3d}: accuracy {accuracy:.4f}  ground IoU {iou:.4f}  {rec['trigger'] or '-':5s} "
              f"training set {rec['training_size']}; {rec['timings']['total']:.0f} ms")
    with open(os.path.join(args.out, "online.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["frame", "accuracy", "ground_iou", "trigger", "training_size"])
        w.writerows(rows)
    frames = [r[0] for r in rows]
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=100)
    ax.plot(frames, [r[1] for r in rows], label="pixel accuracy")
    ax.plot(frames, [r[2] for r in rows], label="ground IoU")
    for r in rows:
        if r[3]:
            ax.axvline(r[0], color="#bbbbbb", lw=0.8, zorder=0)
    ax.set_ylim(0, 1)
    ax.set_xlabel("frame")
    ax.set_title(f"terramap online learning, simulated forest seed {args.seed} (grey: a retraining triggered)")
    ax.legend(loc="lower left")
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "online.png"))
    print(f"mean accuracy {np.mean([r[1] for r in rows]):.4f}, mean ground IoU {np.mean([r[2] for r in rows]):.4f}; "
          f"plot -> {os.path.join(args.out, 'online.png')}")


if __name__ == "__main__":
    main()
