"""The camera pipelines of the Python module against the CLI on the shipped data: selfsup and its
visual model, online learning, RGB-D odometry, terrain by watching. Run by ctest with PYTHONPATH
at the build tree's module and TERRAMAP_EXE at the terramap executable."""
import csv
import json
import math
import os
import subprocess
import tempfile
import unittest

import numpy as np

import terramap

SOURCE = os.environ.get("TERRAMAP_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
DATA = os.path.join(SOURCE, "data")
EXE = os.environ.get("TERRAMAP_EXE", "")
SCAN = os.path.join(DATA, "scans", "rellis3d_000104.bin")
IMAGE = os.path.join(DATA, "images", "rellis3d_000104.jpg")
CALIB = os.path.join(DATA, "calib", "rellis3d_000104.yaml")


def cli(*args):
    return subprocess.run([EXE, *args], check=True, capture_output=True, text=True).stdout


def grey(path):
    """An 8-bit mask PNG as (H, W) uint8 (read_image gives it as RGB; its channels are equal)."""
    rgb = terramap.read_image(path)
    np.testing.assert_array_equal(rgb[:, :, 0], rgb[:, :, 2])
    return rgb[:, :, 0]


class Lean(unittest.TestCase):
    def test_import_does_not_load_opencv(self):
        code = ("import terramap\n"
                "maps = lambda: open('/proc/self/maps').read()\n"
                "assert 'libopencv' not in maps(), 'OpenCV loaded by import terramap'\n"
                "terramap.read_image  # the camera module, on first use\n"
                "assert 'libopencv' in maps()\n")
        subprocess.run(["/usr/bin/python3", "-c", code], check=True)
        self.assertIn("selfsup", dir(terramap))
        with self.assertRaises(AttributeError):
            terramap.no_such_thing


class SelfSupLikeTheCli(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        if not EXE:
            raise unittest.SkipTest("TERRAMAP_EXE is not set (the CLI to compare with)")
        cls.tmp = tempfile.TemporaryDirectory()
        cls.out = os.path.join(cls.tmp.name, "out")
        cli("selfsup", "--scan", SCAN, "--image", IMAGE, "--calib", CALIB, "--output-dir", cls.out, "--select", "3")
        points, _ = terramap.read_scan(SCAN)
        cls.image = terramap.read_image(IMAGE)
        cls.r = terramap.selfsup(points, cls.image, CALIB, select=3)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_the_same_mask_training_pixels_and_model(self):
        r = self.r
        self.assertEqual(r.status, "ok", r.message)
        self.assertEqual(r.mask.shape, (1200, 1920))
        self.assertEqual(r.mask.dtype, np.uint8)
        np.testing.assert_array_equal(r.mask, grey(os.path.join(self.out, "mask.png")))
        np.testing.assert_array_equal(r.mask_raw, grey(os.path.join(self.out, "mask_raw.png")))
        self.assertEqual(r.decision.dtype, np.float32)
        np.testing.assert_array_equal(r.mask_raw == 255, r.decision > 0)
        with open(os.path.join(self.out, "training.csv")) as f:
            rows = list(csv.DictReader(f))
        t = r.training
        self.assertEqual(len(rows), len(t["u"]))
        self.assertEqual([int(x["u"]) for x in rows], t["u"].tolist())
        self.assertEqual([int(x["label"]) for x in rows], t["label"].tolist())
        self.assertEqual(r.counts["training_pixels"], len(rows))
        with open(os.path.join(self.out, "visual.model")) as f:
            shipped_text = f.read()
        saved = os.path.join(self.tmp.name, "again.model")
        r.model.save(saved)
        with open(saved) as f:
            self.assertEqual(f.read(), shipped_text)
        with open(os.path.join(self.out, "summary.json")) as f:
            summary = json.load(f)
        self.assertEqual(len(r.selected), 3)
        self.assertEqual(r.settings["select"], 3)
        self.assertAlmostEqual(r.C, r.model.C)
        self.assertGreater(r.timings["total"], 0)
        svm = summary["svm"]
        self.assertEqual(r.counts["support_vectors"], svm["support_vectors"])
        self.assertEqual((r.C, r.gamma), (svm["C"], svm["gamma"]))
        self.assertEqual(r.counts["exact_pixels"], summary["mask"]["exact_pixels"])

    def test_visual_model_classifies_as_visual_classify(self):
        model = terramap.VisualModel.load(os.path.join(self.out, "visual.model"))
        self.assertEqual(model.selected, self.r.selected)
        np.testing.assert_array_equal(model.classify(self.image, refine=False), self.r.mask_raw)
        refined = os.path.join(self.tmp.name, "refined.png")
        cli("visual-classify", "--model", os.path.join(self.out, "visual.model"), "--image", IMAGE, "--output", refined)
        np.testing.assert_array_equal(model.classify(self.image), grey(refined))
        # The mask shares the classifier's buffer and keeps it: it outlives the model and the call.
        mask = terramap.VisualModel.load(os.path.join(self.out, "visual.model")).classify(self.image, refine=False)
        import gc
        gc.collect()
        self.assertFalse(mask.flags["OWNDATA"])
        np.testing.assert_array_equal(mask, self.r.mask_raw)


class CameraArguments(unittest.TestCase):
    def test_wrong_images_calibrations_and_settings(self):
        points, _ = terramap.read_scan(SCAN)
        image = terramap.read_image(IMAGE)
        with self.assertRaisesRegex(TypeError, "image must be a uint8 array, got float32"):
            terramap.selfsup(points, image.astype(np.float32), CALIB)
        with self.assertRaisesRegex(ValueError, r"image must be \(H, W, 3\) RGB or \(H, W\) grey, got shape \(1200, 1920, 4\)"):
            terramap.selfsup(points, np.zeros((1200, 1920, 4), np.uint8), CALIB)
        with self.assertRaisesRegex(ValueError, "the image is 640x480, .*rellis3d_000104.yaml says 1920x1200"):
            terramap.selfsup(points, np.zeros((480, 640, 3), np.uint8), CALIB)
        with self.assertRaisesRegex(TypeError, "unexpected keyword argument 'selec'"):
            terramap.selfsup(points, image, CALIB, selec=3)
        with self.assertRaisesRegex(ValueError, r"select must be an integer in \[1, 18\]"):
            terramap.selfsup(points, image, CALIB, select=40)
        with self.assertRaises(terramap.FileError):
            terramap.VisualModel.load(os.path.join(DATA, "no_such.model"))
        # Images of 0 or 1 pixel, wrong kinds and wrong depths raise; none crashes the interpreter.
        small = np.zeros((1, 1, 3), np.uint8)
        for call in (lambda: terramap.selfsup(points, small, CALIB),
                     lambda: terramap.selfsup(points, np.zeros((0, 5, 3), np.uint8), CALIB),
                     lambda: terramap.OnlineLearner().step(small, points, CALIB),
                     lambda: terramap.Observer().feed(small),
                     lambda: terramap.ObjectClassifier.load().classify(np.zeros((4, 4, 3), np.uint8)),
                     lambda: terramap.RgbdOdometry((525, 525, 0.5, 0.5, 1, 1)).step(small, np.zeros((1, 1), np.uint16))):
            with self.assertRaisesRegex(ValueError, "must be at least"):
                call()
        odo = terramap.RgbdOdometry((525, 525, 319.5, 239.5, 640, 480))
        frame = np.zeros((480, 640, 3), np.uint8)
        with self.assertRaisesRegex(TypeError, "depth must be uint16 .* or float32 metres, got int32"):
            odo.step(frame, np.zeros((480, 640), np.int32))
        with self.assertRaisesRegex(ValueError, "depth_scale must be > 0"):
            odo.step(frame, np.zeros((480, 640), np.uint16), depth_scale=0)
        # No depth anywhere (NaN): the first frame is the origin, the next one falls back to the motion model.
        nan_depth = np.full((480, 640), np.nan, np.float32)
        with self.assertRaisesRegex(TypeError, "timestamp must be a number"):  # refused before the step
            odo.step(frame, nan_depth, timestamp="now")
        self.assertEqual(odo.step(frame, nan_depth)["tracking"], "first")
        second = odo.step(frame, nan_depth)
        self.assertEqual((second["status"], second["tracking"]), ("ok", "motion model"))
        self.assertIn("too few", second["message"])
        # A non-contiguous view is read as its values.
        strided = np.ascontiguousarray(np.repeat(image, 2, axis=1))[:, ::2]
        self.assertFalse(strided.flags["C_CONTIGUOUS"])
        r1 = terramap.ObjectClassifier.load().classify(strided[:128, :64])
        r2 = terramap.ObjectClassifier.load().classify(np.ascontiguousarray(strided[:128, :64]))
        self.assertEqual(r1, r2)
        cam = terramap.read_calibration(CALIB)
        self.assertEqual((cam.width, cam.height), (1920, 1200))
        self.assertEqual(cam.T_cam_lidar.shape, (4, 4))


class SimulateLikeTheCli(unittest.TestCase):
    def setUp(self):
        if not EXE:
            self.skipTest("TERRAMAP_EXE is not set (the CLI to compare with)")

    def test_the_same_bytes(self):
        with tempfile.TemporaryDirectory() as d:
            for scene, fn, kw, flags in (("forest", terramap.simulate_forest, {"seed": 5, "undergrowth": "dense"},
                                          ["--seed", "5", "--undergrowth", "dense"]),
                                         ("street", terramap.simulate_street, {"seed": 2}, ["--seed", "2"]),
                                         ("rgbd", terramap.simulate_rgbd, {"seed": 3}, ["--seed", "3"])):
                a, b = os.path.join(d, scene + "_cli"), os.path.join(d, scene + "_py")
                cli("simulate", scene, "--frames", "3", "--output-dir", a, *flags)
                r = fn(3, b, **kw)
                self.assertEqual(r["frames"], 3)
                files = sorted(os.path.relpath(os.path.join(p, f), a) for p, _, fs in os.walk(a) for f in fs)
                self.assertGreater(len(files), 5)
                self.assertEqual(files, sorted(os.path.relpath(os.path.join(p, f), b) for p, _, fs in os.walk(b) for f in fs))
                for f in files:
                    with open(os.path.join(a, f), "rb") as x, open(os.path.join(b, f), "rb") as y:
                        self.assertEqual(x.read(), y.read(), (scene, f))
            with self.assertRaisesRegex(terramap.FileError, "not empty"):
                terramap.simulate_forest(1, os.path.join(d, "forest_py"))
            terramap.simulate_forest(1, os.path.join(d, "forest_py"), force=True)
            self.assertEqual(len(os.listdir(os.path.join(d, "forest_py", "velodyne"))), 1)
            with self.assertRaisesRegex(ValueError, "frames must be in 1..100000, got 0"):
                terramap.simulate_forest(0, os.path.join(d, "x"))
            with self.assertRaisesRegex(ValueError, "lidar must be spinning or tilting, got .sonar."):
                terramap.simulate_forest(1, os.path.join(d, "x"), lidar="sonar")
            self.assertFalse(os.path.exists(os.path.join(d, "x")))


class OnlineLikeTheCli(unittest.TestCase):
    def setUp(self):
        if not EXE:
            self.skipTest("TERRAMAP_EXE is not set (the CLI to compare with)")

    def test_a_simulated_traverse(self):
        with tempfile.TemporaryDirectory() as d:
            seq = os.path.join(d, "forest")
            cli("simulate", "forest", "--frames", "5", "--seed", "4", "--output-dir", seq)
            out = os.path.join(d, "online")
            cli("online", "--sequence", seq, "--output-dir", out, "--lidar-every", "2")
            with open(os.path.join(out, "frames.csv")) as f:
                rows = list(csv.DictReader(f))
            learner = terramap.OnlineLearner(lidar_every=2)
            self.assertIsNone(learner.model)
            calib = os.path.join(seq, "calib.yaml")
            for k, row in enumerate(rows):
                name = "%06d" % k
                image = terramap.read_image(os.path.join(seq, "image_2", name + ".png"))
                points = None
                if learner.wants_scan:
                    points, _ = terramap.read_scan(os.path.join(seq, "velodyne", name + ".bin"))
                rec = learner.step(image, points, calib=calib if k == 0 else None)
                self.assertEqual(rec["status"], "ok", rec["message"])
                self.assertEqual(rec["frame"], k)
                self.assertEqual(rec["trigger"], row["trigger"], k)
                self.assertEqual(rec["training_size"], int(row["training_size"]), k)
                self.assertEqual(rec["support_vectors"], int(row["support_vectors"]), k)
                self.assertAlmostEqual(rec["eafp"], float(row["eafp"]), places=5)
                np.testing.assert_array_equal(rec["mask"], grey(os.path.join(out, "masks", name + ".png")))
            self.assertEqual(learner.frames, len(rows))
            self.assertIsNotNone(learner.model)
        with self.assertRaisesRegex(ValueError, "the first frame needs calib"):
            terramap.OnlineLearner().step(image)
        with self.assertRaisesRegex(TypeError, "unexpected keyword argument"):
            terramap.OnlineLearner(lidar_evry=2)


class RgbdOdometryLikeTheCli(unittest.TestCase):
    def setUp(self):
        if not EXE:
            self.skipTest("TERRAMAP_EXE is not set (the CLI to compare with)")

    def test_icl_frames(self):
        seq = os.path.join(DATA, "icl_rgbd5")
        with tempfile.TemporaryDirectory() as d:
            cli("rgbd-map", "--sequence", seq, "--output-dir", os.path.join(d, "map"))
            with open(os.path.join(d, "map", "trajectory.txt")) as f:
                lines = [l for l in f if l.strip() and not l.startswith("#")]
            rows = [list(map(float, l.split())) for l in lines]
            with open(os.path.join(d, "map", "summary.json")) as f:
                summary = json.load(f)
        with open(os.path.join(seq, "camera.json")) as f:
            cam = json.load(f)
        k = cam["intrinsic_matrix"]
        intrinsics = (k[0], k[4], k[6], k[7], cam["width"], cam["height"])
        odo = terramap.RgbdOdometry(intrinsics)
        mapper = terramap.RgbdMapper(intrinsics)
        names = sorted(os.listdir(os.path.join(seq, "color")))
        self.assertEqual(len(names), len(rows))
        for i, n in enumerate(names):
            stem = os.path.splitext(n)[0]
            color = terramap.read_image(os.path.join(seq, "color", n))
            depth = terramap.read_depth(os.path.join(seq, "depth", stem + ".png"))
            r = odo.step(color, depth, timestamp=float(i), depth_scale=1000.0)
            self.assertEqual(r["tracking"], "first" if i == 0 else "ok")
            T = r["pose"]
            self.assertEqual(T.shape, (4, 4))
            np.testing.assert_allclose(T[:3, 3], rows[i][1:4], atol=1e-6)
            self.assertAlmostEqual(r["stamp"], float(i))
            f = mapper.step(color, depth, timestamp=float(i), depth_scale=1000.0)
            np.testing.assert_array_equal(f["pose"], T)  # the mapper's odometry is the same
            self.assertTrue(f["fused"])
        # The mapper's trajectory and map are rgbd-map's.
        # Byte for byte: the module's rows printed as rgbd-map prints trajectory.txt (%.6f, then %.9g).
        printed = ["%.6f %s\n" % (r[0], " ".join("%.9g" % v for v in r[1:])) for r in mapper.trajectory]
        self.assertEqual(printed, lines)
        m = mapper.map_arrays()
        self.assertEqual(len(m["points"]), summary["map"]["voxels"])
        self.assertEqual(m["points"].shape[1], 3)
        self.assertEqual(m["colors"].dtype, np.uint8)
        self.assertTrue(set(np.unique(m["labels"]).tolist()) <= {3, 4, 255})  # no terrain model: ground / obstacle
        with self.assertRaisesRegex(ValueError, "intrinsics"):
            terramap.RgbdOdometry((525, 525, 319.5, 239.5))
        with self.assertRaisesRegex(TypeError, "timestamp must be a number"):
            odo.step(color, depth, timestamp="now", depth_scale=1000.0)
        with self.assertRaisesRegex(TypeError, "intrinsics fx must be a number, got str"):
            terramap.RgbdOdometry({"fx": "525"})
        with self.assertRaisesRegex(TypeError, "intrinsics must be"):
            terramap.RgbdOdometry("525")
        with self.assertRaisesRegex(ValueError, "width must be a whole number, got 640.5"):
            terramap.RgbdOdometry((525, 525, 319.5, 239.5, 640.5, 480))
        with self.assertRaisesRegex(ValueError, "the intrinsics 640x480"):
            odo.step(np.zeros((10, 10, 3), np.uint8), np.zeros((10, 10), np.uint16))


class ObserveLikeTheCli(unittest.TestCase):
    def setUp(self):
        if not EXE:
            self.skipTest("TERRAMAP_EXE is not set (the CLI to compare with)")

    def test_a_simulated_street(self):
        with tempfile.TemporaryDirectory() as d:
            street = os.path.join(d, "street")
            cli("simulate", "street", "--frames", "120", "--seed", "2", "--output-dir", street)
            out = os.path.join(d, "observe")
            cli("observe", "--frames", os.path.join(street, "frames"), "--output-dir", out)
            with open(os.path.join(out, "summary.json")) as f:
                summary = json.load(f)
            obs = terramap.Observer()
            frames = sorted(os.listdir(os.path.join(street, "frames")))
            for n in frames:
                obs.feed(terramap.read_image(os.path.join(street, "frames", n)))
            r = obs.finish()
            self.assertEqual(r["status"], "ok", r["message"])
            self.assertEqual(r["frames"], len(frames))
            self.assertEqual(r["objects"], summary["objects"]["tracked"])
            self.assertEqual(r["humans"], summary["objects"]["humans"])
            self.assertEqual(r["terrain"].shape, (576, 768))
            np.testing.assert_array_equal(r["terrain"], grey(os.path.join(out, "terrain.png")))
            with open(os.path.join(out, "terrain.model")) as f:
                self.assertEqual(r["terrain_model"], f.read())

    def test_object_classifier(self):
        crops = os.path.join(os.path.dirname(os.path.abspath(SOURCE)), "shared", "data", "object_crops")
        if not os.path.isdir(crops):
            self.skipTest("../shared/data/object_crops is absent")
        model = terramap.ObjectClassifier.load()
        with tempfile.TemporaryDirectory() as d:
            got = {}
            for cls in ("person", "vehicle"):
                files = sorted(os.path.join(r, f) for r, _, fs in os.walk(os.path.join(crops, cls))
                               for f in fs if f.endswith((".png", ".jpg")))[::7][:30]
                os.makedirs(os.path.join(d, cls))
                for i, f in enumerate(files):
                    os.symlink(f, os.path.join(d, cls, "%03d%s" % (i, os.path.splitext(f)[1])))
                got[cls] = [model.classify(terramap.read_image(f)) for f in files]
            cli("object-eval", "--person", os.path.join(d, "person"), "--vehicle", os.path.join(d, "vehicle"),
                "--json", os.path.join(d, "eval.json"))
            with open(os.path.join(d, "eval.json")) as f:
                text = f.read()
        report = json.loads(text)
        # The confusion object-eval prints (rows truth, columns predicted) is the module's, crop for crop.
        confusion = report["confusion"]
        for cls in ("person", "vehicle"):
            for pred in ("person", "vehicle", "other"):
                self.assertEqual(confusion[cls][pred], got[cls].count(pred), (cls, pred, text))
        self.assertEqual(report["crops"], len(got["person"]) + len(got["vehicle"]))
        self.assertGreaterEqual(report["crops"], 50)
        self.assertGreater(got["person"].count("person"), len(got["person"]) // 2)



class BagFrames(unittest.TestCase):
    def test_icl_bag_frames_are_the_folder_frames(self):
        fixtures = os.environ.get("TERRAMAP_BAG_FIXTURES", "")
        bag = os.path.join(fixtures, "icl.bag")
        seq = os.path.join(SOURCE, "..", "shared", "data", "icl_livingroom1", "sequence")
        if not fixtures or not os.path.exists(bag) or not os.path.isdir(seq):
            self.skipTest("no icl.bag fixture (scripts/bag-fixtures) or no shared ICL sequence")
        frames = terramap.read_bag_frames(bag, "/camera/rgb/image_raw", depth_topic="/camera/depth/image_raw",
                                          camera_info_topic="/camera/rgb/camera_info", require_partner=True)
        self.assertEqual(len(frames), 20)
        self.assertEqual(frames.image_size, (640, 480))
        self.assertEqual(frames.intrinsics, (525.0, 525.0, 319.5, 239.5))
        got = list(frames)
        self.assertEqual([f["name"] for f in got], ["%06d" % k for k in range(20)])
        for k in (0, 7, 19):
            f = got[k]
            np.testing.assert_array_equal(f["image"], terramap.read_image(os.path.join(seq, "image", "%05d.jpg" % k)))
            depth = terramap.read_depth(os.path.join(seq, "depth", "%05d.png" % k)).astype(np.float32) / np.float32(1000)
            np.testing.assert_allclose(f["depth"], depth, rtol=0, atol=1e-6)
            self.assertAlmostEqual(f["stamp"], 1.7e9 + k / 30, delta=1e-6)
            self.assertIsNone(f["scan"])
        self.assertEqual(frames.unpaired, 0)
        with self.assertRaisesRegex(terramap.FileError, "icl.bag: no topic '/nope' \\(the depth topic\\) in the bag"):
            terramap.read_bag_frames(bag, "/camera/rgb/image_raw", depth_topic="/nope")


if __name__ == "__main__":
    unittest.main()
