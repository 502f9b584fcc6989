#!/usr/bin/env python3
"""The Python module's overhead on the ground pipeline (issue 24): GroundEstimator.estimate on a
scan, timed by timeit (one call a measurement, after 5 warm calls), against the C++ kernel's
median from bench_ground in the same run (given as --kernel-ms).

    python3 bench/python_ground.py SCAN --kernel-ms MS [--repeats 20]

Prints the medians of estimate() and of the pipeline's own total (GroundResult.timings) and the
overhead of the call over the kernel. Needs the module on PYTHONPATH (<build>/python).
"""
import argparse
import statistics
import timeit

import terramap


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scan")
    ap.add_argument("--kernel-ms", type=float, required=True, help="bench_ground's BM_GroundPipeline median (ms)")
    ap.add_argument("--repeats", type=int, default=20)
    args = ap.parse_args()
    points, _ = terramap.read_scan(args.scan)
    est = terramap.GroundEstimator("vehicle")
    for _ in range(5):
        est.estimate(points)
    calls, totals = [], []
    for _ in range(args.repeats):
        holder = []
        calls.append(1e3 * timeit.timeit(lambda: holder.append(est.estimate(points)), number=1))
        totals.append(holder[0].timings["total"])
    call, total = statistics.median(calls), statistics.median(totals)
    print(f"python: GroundEstimator.estimate, {len(points)} points, median of {args.repeats}: {call:.2f} ms "
          f"(the pipeline's own total {total:.2f} ms); bench_ground kernel median {args.kernel_ms:.2f} ms; "
          f"overhead {call - args.kernel_ms:+.2f} ms ({100 * (call / args.kernel_ms - 1):+.1f} %)")


if __name__ == "__main__":
    main()
