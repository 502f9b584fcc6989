"""The Python module against the CLI on the shipped scans: the same labels, the same checks of
keyword arguments as of flags, the arrays users hand in. Run by ctest (python/CMakeLists.txt) with
PYTHONPATH at the build tree's module and TERRAMAP_EXE at the terramap executable."""
import json
import math
import os
import subprocess
import tempfile
import unittest

import numpy as np

import terramap

SOURCE = os.environ.get("TERRAMAP_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
SCANS = os.path.join(SOURCE, "data", "scans")
EXE = os.environ.get("TERRAMAP_EXE", "")


def cli_labels(scan, *flags):
    """The labels `terramap ground` writes for a scan."""
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "out.label")
        subprocess.run([EXE, "ground", scan, "--output", out, *flags], check=True, capture_output=True)
        return np.fromfile(out, dtype=np.uint32)


class Threads(unittest.TestCase):
    def test_estimate_releases_the_gil(self):
        """Two threads, each with its own estimator, run at once: a thread starts a call while the
        other is inside one (with the GIL held, no Python code of the second could run then)."""
        import threading
        import time

        points, _ = terramap.read_scan(os.path.join(SCANS, "kitti00_000000.bin"))
        spans = {0: [], 1: []}

        def work(k):
            est = terramap.GroundEstimator("vehicle")
            for _ in range(6):
                t0 = time.perf_counter()
                r = est.estimate(points)
                spans[k].append((t0, time.perf_counter()))
                self.assertEqual(r.status, "ok")

        threads = [threading.Thread(target=work, args=(k,)) for k in (0, 1)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        overlaps = sum(1 for a0, a1 in spans[0] for b0, b1 in spans[1] if max(a0, b0) < min(a1, b1))
        self.assertGreater(overlaps, 0, spans)
        # And the labels are those of one thread alone.
        np.testing.assert_array_equal(terramap.ground(points).labels, terramap.GroundEstimator().estimate(points).labels)


class SameAsTheCli(unittest.TestCase):
    def setUp(self):
        if not EXE:
            self.skipTest("TERRAMAP_EXE is not set (the CLI to compare with)")

    def test_vehicle_scan(self):
        scan = os.path.join(SCANS, "kitti00_000000.bin")
        points, fields = terramap.read_scan(scan)
        self.assertEqual(fields, ["x", "y", "z", "intensity"])
        self.assertEqual(points.dtype, np.float32)
        self.assertEqual(points.shape, (124668, 4))
        r = terramap.ground(points)
        self.assertEqual(r.status, "ok")
        self.assertEqual(r.labels.dtype, np.uint8)
        np.testing.assert_array_equal(r.labels, cli_labels(scan))
        self.assertEqual(r.counts["ground"], int((r.labels == 1).sum()))
        self.assertGreater(r.timings["total"], 0)

    def test_a_setting_as_the_flag(self):
        scan = os.path.join(SCANS, "rellis3d_000104.bin")
        points, _ = terramap.read_scan(scan)
        r = terramap.ground(points, ground_above=0.15, seed_radius=1.5)
        np.testing.assert_array_equal(r.labels, cli_labels(scan, "--ground-above", "0.15", "--seed-radius", "1.5"))
        self.assertNotEqual(int(r.counts["ground"]), int(terramap.ground(points).counts["ground"]))

    def test_airborne_utm_tile_in_float64(self):
        scan = os.path.join(SCANS, "samp11-utm.pcd")
        points, fields = terramap.read_scan(scan)
        self.assertEqual(points.dtype, np.float64)  # UTM: too large for float32
        self.assertGreater(points[:, 0].min(), 1e5)
        r = terramap.ground(points, model="airborne")
        np.testing.assert_array_equal(r.labels, cli_labels(scan, "--model", "airborne"))


class Arrays(unittest.TestCase):
    def setUp(self):
        self.points, _ = terramap.read_scan(os.path.join(SCANS, "kitti00_000000.bin"))

    def test_three_columns_float64_and_strided(self):
        e = terramap.GroundEstimator("vehicle")
        four = e.estimate(self.points).labels
        xyz = np.ascontiguousarray(self.points[:, :3])
        # Intensity is not a feature: x y z alone give the same labels, in float64 too.
        np.testing.assert_array_equal(e.estimate(xyz).labels, four)
        np.testing.assert_array_equal(e.estimate(xyz.astype(np.float64)).labels, four)
        np.testing.assert_array_equal(e.estimate(self.points[:, :3]).labels, four)  # a strided view
        np.testing.assert_array_equal(e.estimate(np.asfortranarray(self.points)).labels, four)

    def test_results_are_copies(self):
        e = terramap.GroundEstimator()
        first = e.estimate(self.points)
        kept = first.labels.copy()
        e.estimate(self.points[:1000])  # the estimator reuses its buffers
        np.testing.assert_array_equal(first.labels, kept)
        self.assertEqual(first.height.shape, (len(self.points),))

    def test_wrong_arrays(self):
        with self.assertRaisesRegex(ValueError, r"\(N, 3\) or \(N, 4\)"):
            terramap.ground(self.points[:, :2])
        with self.assertRaisesRegex(ValueError, r"\(N, 3\) or \(N, 4\)"):
            terramap.ground(self.points.ravel())
        with self.assertRaisesRegex(TypeError, "float32 or float64"):
            terramap.ground(self.points.astype(np.int32))

    def test_nans(self):
        # NaN rows (an organised cloud's no-returns) are invalid points, labelled 2; the rest as before.
        clean = terramap.ground(self.points).labels
        holed = self.points.copy()
        holed[::100, :3] = np.nan
        for arr in (holed, holed.astype(np.float64)):
            r = terramap.ground(arr)
            self.assertEqual(r.status, "ok")
            self.assertEqual(r.counts["invalid"], len(holed[::100]))
            self.assertTrue((r.labels[::100] == 2).all())
        self.assertGreater(float(np.mean(terramap.ground(holed).labels[1::100] == clean[1::100])), 0.98)
        nothing = terramap.ground(np.full((50, 3), np.nan, np.float32))
        self.assertEqual(nothing.status, "failed")
        self.assertTrue(nothing.message)

    def test_empty_scan(self):
        r = terramap.ground(np.zeros((0, 3), np.float32))
        self.assertEqual(r.labels.shape, (0,))


class KeywordArguments(unittest.TestCase):
    def test_checked_as_the_flags(self):
        pts = np.zeros((10, 3), np.float32)
        with self.assertRaisesRegex(TypeError, "unexpected keyword argument 'ground_abve'.*ground_above"):
            terramap.ground(pts, ground_abve=0.2)
        with self.assertRaisesRegex(ValueError, r"ground_above must be in \[0, 10\] m, got 11"):
            terramap.ground(pts, ground_above=11)
        with self.assertRaisesRegex(TypeError, "ground_above must be a number, got str"):
            terramap.ground(pts, ground_above="0.2")
        with self.assertRaisesRegex(TypeError, "seed_radius must be a number, got bool"):
            terramap.ground(pts, seed_radius=True)
        with self.assertRaisesRegex(ValueError, "features is fixed by the model"):
            terramap.ground(pts, features=["f1"])
        with self.assertRaisesRegex(ValueError, "up must be one of"):
            terramap.ground(pts, up="w")

    def test_settings_and_docstrings(self):
        e = terramap.GroundEstimator("airborne", densify_cell=0)
        self.assertEqual(e.settings["densify_cell"], 0.0)
        self.assertEqual(e.settings["ray_model"], "vertical")  # the airborne model's
        self.assertIn("ground_above:", terramap.ground.__doc__)
        self.assertIn("(m, [0, 10])", terramap.GroundEstimator.__doc__)

    def test_models(self):
        with self.assertRaises(terramap.FileError) as c:
            terramap.GroundEstimator("no_such_model")
        self.assertIn("no_such_model", str(c.exception))
        self.assertIsInstance(c.exception, OSError)
        with tempfile.TemporaryDirectory() as d:
            bad = os.path.join(d, "bad.model")
            with open(bad, "w") as f:
                f.write("terramap-ground-model 1\nname x\n")
            with self.assertRaises(terramap.FileError) as c:
                terramap.GroundEstimator(bad)
            self.assertIn("bad.model", str(c.exception))


def tum_rows(n, seed):
    """A smooth camera path as TUM rows: stamp tx ty tz qx qy qz qw."""
    t = np.arange(n) / 30.0
    yaw = 0.3 * np.sin(t)
    rows = np.zeros((n, 8))
    rows[:, 0] = 1000.0 + t
    rows[:, 1], rows[:, 2], rows[:, 3] = np.cos(t), 0.1 * t, np.sin(t)
    rows[:, 5], rows[:, 7] = np.sin(yaw / 2), np.cos(yaw / 2)  # about y
    return rows


class TrajEval(unittest.TestCase):
    def test_rigid_copy_has_no_error(self):
        ref = tum_rows(60, 1)
        moved = ref.copy()
        moved[:, 1:4] = moved[:, 1:4] @ np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]]).T + [5, -2, 1]
        q = np.array([0, 0, np.sin(np.pi / 4), np.cos(np.pi / 4)])  # the same 90 degrees about z
        for i in range(len(moved)):
            a, b = q, moved[i, 4:8]  # q * r (x y z w)
            moved[i, 4:8] = [a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
                             a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
                             a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
                             a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2]]
        r = terramap.traj_eval(moved, ref)
        self.assertEqual(r["pairs"], 60)
        self.assertLess(r["ate"]["rmse_m"], 1e-9)
        self.assertLess(r["rpe"]["rot_rmse_deg"], 1e-6)
        T = r["alignment_T_ref_est"]  # takes the estimate onto the reference
        np.testing.assert_allclose(moved[:, 1:4] @ T[:3, :3].T + T[:3, 3], ref[:, 1:4], atol=1e-9)

    def test_same_figures_as_the_cli(self):
        if not EXE:
            self.skipTest("TERRAMAP_EXE is not set")
        ref = tum_rows(90, 2)
        est = ref.copy()
        est[:, 1:4] += np.random.default_rng(3).normal(0, 0.01, (90, 3))
        est[:, 0] += 0.004  # stamps a little off: matched within max_dt
        with tempfile.TemporaryDirectory() as d:
            paths = []
            for name, rows in (("est", est), ("ref", ref)):
                paths.append(os.path.join(d, name + ".txt"))
                np.savetxt(paths[-1], rows, fmt="%.17g")
            out = os.path.join(d, "e.json")
            subprocess.run([EXE, "traj-eval", "--est", paths[0], "--ref", paths[1], "--delta", "5", "--json", out],
                           check=True, capture_output=True)
            with open(out) as f:
                cli = json.load(f)
        r = terramap.traj_eval(est, ref, delta=5)
        self.assertEqual(r["pairs"], cli["pairs"])

        def same(a, b):  # the CLI's JSON has 9 significant digits
            self.assertTrue(math.isclose(a, b, rel_tol=2e-9, abs_tol=1e-12), f"{a} != {b}")

        for k in ("rmse_m", "mean_m", "median_m", "max_m"):
            same(r["ate"][k], cli["ate"][k])
        for k in ("trans_rmse_m", "rot_rmse_deg"):
            same(r["rpe"][k], cli["rpe"][k])
        same(r["path_length_m"], cli["path_length_m"])
        # The stamps 4 ms off need the default max_dt (0.02 s); 1 ms is too tight.
        with self.assertRaisesRegex(ValueError, "only 0 of 90 poses"):
            terramap.traj_eval(est, ref, max_dt=0.001)
        with self.assertRaisesRegex(ValueError, r"max_dt must be >= 0"):
            terramap.traj_eval(est, ref, max_dt=-1)

    def test_matrices_and_bad_shapes(self):
        ref = np.tile(np.eye(4), (10, 1, 1))
        ref[:, 0, 3] = np.arange(10)
        r = terramap.traj_eval(ref, ref)
        self.assertEqual(r["pairs"], 10)
        self.assertAlmostEqual(r["path_length_m"], 9.0)
        with self.assertRaisesRegex(ValueError, r"\(N, 8\) TUM rows or \(N, 4, 4\)"):
            terramap.traj_eval(np.zeros((5, 7)), ref)


class Files(unittest.TestCase):
    def test_write_labels_round_trip(self):
        points, _ = terramap.read_scan(os.path.join(SCANS, "kitti00_000000.bin"))
        r = terramap.ground(points)
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "x.label")
            terramap.write_labels(path, r.labels)
            np.testing.assert_array_equal(np.fromfile(path, dtype=np.uint32), r.labels)
            with self.assertRaisesRegex(ValueError, "not a uint32"):
                terramap.write_labels(path, np.array([-1, 2]))
            with self.assertRaisesRegex(TypeError, "integer array"):
                terramap.write_labels(path, np.array([0.5]))

    def test_paths_may_be_pathlib(self):
        import pathlib
        scan = pathlib.Path(SCANS) / "kitti00_000000.bin"
        points, _ = terramap.read_scan(scan)
        model = pathlib.Path(terramap.data_dir()) / "models" / "vehicle.model"
        r = terramap.ground(points, model=model)
        np.testing.assert_array_equal(r.labels, terramap.ground(points).labels)
        with tempfile.TemporaryDirectory() as d:
            terramap.write_labels(pathlib.Path(d) / "x.label", r.labels)
            self.assertEqual(os.path.getsize(os.path.join(d, "x.label")), 4 * len(points))
        with self.assertRaisesRegex(TypeError, "read_scan\\(\\): path must be a str or an os.PathLike, got int"):
            terramap.read_scan(3)

    def test_bad_scan_names_the_file(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "short.bin")
            with open(path, "wb") as f:
                f.write(b"\0" * 10)  # not a whole number of 16-byte points
            with self.assertRaises(terramap.FileError) as c:
                terramap.read_scan(path)
            self.assertIn("short.bin", str(c.exception))



FIXTURES = os.environ.get("TERRAMAP_BAG_FIXTURES", "")
SEED_BAG = os.path.join(SOURCE, "tests", "fuzz", "seeds", "rosbag1", "two.bag")
KITTI = os.path.join(SOURCE, "..", "shared", "data", "kitti_odometry_00", "velodyne")


class Bags(unittest.TestCase):
    def test_summary_and_messages_of_the_seed_bag(self):
        b = terramap.Bag(SEED_BAG)
        self.assertEqual(b.format, "ROS 1 bag 2.0")
        self.assertEqual(b.message_count, 8)
        self.assertEqual(b.topics, {"/camera/image": ("sensor_msgs/Image", 4), "/velodyne_points": ("sensor_msgs/PointCloud2", 4)})
        got = [(t, i) for t, i, _, _ in b.messages(["/camera/image"])]
        self.assertEqual(got, [("/camera/image", k) for k in range(4)])
        stamps = [s for _, _, s, _ in b.messages()]
        self.assertEqual(stamps, sorted(stamps))
        # The seed's payloads are not real PointCloud2 messages: named by topic and rank.
        with self.assertRaisesRegex(terramap.FileError, "two.bag: topic /velodyne_points message 0: PointCloud2: "):
            next(iter(b.scans("/velodyne_points")))
        with self.assertRaisesRegex(terramap.FileError, "is sensor_msgs/Image, not sensor_msgs/PointCloud2"):
            b.scans("/camera/image")
        with self.assertRaisesRegex(terramap.FileError, "not a bag"):
            terramap.Bag(os.path.join(SCANS, "kitti00_000000.bin"))

    def test_scans_equal_the_bin_files_in_every_format(self):
        names = ["kitti_none.bag", "kitti_bz2.bag", "kitti_lz4.bag", "kitti_none.mcap", "kitti_zstd.mcap", "kitti_lz4.mcap",
                 "kitti_db3", "kitti_mcap"]
        if not FIXTURES or not all(os.path.exists(os.path.join(FIXTURES, n)) for n in names):
            self.skipTest("no bag fixtures (scripts/bag-fixtures, scripts/bag-fixtures-ros2) in TERRAMAP_BAG_FIXTURES")
        if not os.path.isdir(KITTI):
            self.skipTest("no shared KITTI scans")
        bins = sorted(f for f in os.listdir(KITTI) if f.endswith(".bin"))
        for n in names:
            b = terramap.Bag(os.path.join(FIXTURES, n))
            got = list(b.scans("/velodyne_points"))
            self.assertEqual(len(got), len(bins), n)
            for (index, stamp, points, fields), f in zip(got, bins):
                ref, ref_fields = terramap.read_scan(os.path.join(KITTI, f))
                self.assertEqual(fields, ref_fields)
                np.testing.assert_array_equal(points, ref, err_msg=f"{n} message {index} vs {f}")
                self.assertEqual(stamp, 1700000000 * 10**9 + index * 10**8)
            # Labels from a bag's points equal the CLI's labels of the .bin file.
            self.assertTrue(np.array_equal(terramap.ground(got[0][2]).labels, terramap.ground(terramap.read_scan(os.path.join(KITTI, bins[0]))[0]).labels))


if __name__ == "__main__":
    unittest.main()
