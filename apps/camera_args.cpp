// The camera commands in the executable: their flag tables (also used by `terramap run` to check
// pipeline stages) and the forwarding to the camera module, loaded on first use (see
// camera_module.hpp). Nothing here needs OpenCV.
#include <cstdio>
#include <string>

#include "batch.hpp"
#include "camera_module.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "module.hpp"
#include "terramap/core/error.hpp"
#include "terramap/mapping/rgbd_odometry_params.hpp"
#include "terramap/observe/object_settings.hpp"
#include "terramap/observe/observe_settings.hpp"
#include "terramap/pipeline/rgbd_mapper_settings.hpp"
#include "terramap/pipeline/online_settings.hpp"
#include "terramap/pipeline/selfsup_settings.hpp"
#include "terramap/sim/sim_settings.hpp"
#include "terramap/vision/visual_train_settings.hpp"
#include "terramap/vision/terrain_settings.hpp"

namespace terramap::app {

const std::vector<std::string>& selfSupOutputNames() {
  static const std::vector<std::string> names = {"mask.png",     "mask_raw.png", "training.png", "training.csv",
                                                 "visual.model", "summary.json", "params.yaml"};
  return names;
}

namespace {

/// A bag as the frames (--bag and its topics): `image` the colour topic's flag, `partner` the
/// paired topic's ("" none), with --camera-info-topic when `info`.
void addBagOptions(cli::Args& a, const char* image, const char* partner, const char* partner_what, bool info) {
  a.option("bag", "BAG", "read the frames from a bag instead (ROS 1 .bag, ROS 2 bag folder or .mcap; see terramap bag-info)");
  a.option(image, "T", "with --bag: the sensor_msgs/Image or CompressedImage topic of the colour frames");
  if (*partner) a.option(partner, "T", std::string("with --bag: ") + partner_what);
  if (info) a.option("camera-info-topic", "T", "with --bag: a sensor_msgs/CameraInfo topic; its first message gives the intrinsics");
  if (*partner)
    a.option("max-dt", "S", std::string("with --bag: pair each image with the nearest ") + (std::string(partner) == "scan-topic" ? "scan" : "depth image") +
                                " whose header stamp is within S seconds, each used once", "0.05");
}

}  // namespace

cli::Args selfSupArgs() {
  cli::Args a("selfsup", "--scan S --image I --calib C --output-dir D [options]",
              "Self-supervised visual ground classification (Zhou et al. 2012 sec. 6): ground estimation\n"
              "on the scan, eq. (16) labels from the TIN projected into the image (training pixels),\n"
              "AdaBoost + fuzzy SVM selecting visual features (Algorithm 1), an RBF SVM with C and gamma\n"
              "by cross-validation, then every pixel classified. Writes into D: mask.png (8-bit, 255\n"
              "ground, 0 non-ground), training.png (training pixels over the image: green ground, red\n"
              "non-ground), training.csv, visual.model, summary.json and params.yaml (effective values).\n"
              "Nothing is written on failure.\n"
              "Calibration: terramap .yaml (its image size must match the image) or KITTI object .txt.");
  a.option("scan", "S", "LIDAR scan (.bin, .pcd, .ply)");
  a.option("image", "I", "camera image taken with the scan");
  a.option("calib", "C", "calibration (.yaml terramap, .txt KITTI object)");
  a.option("output-dir", "D", "output folder (created when absent)");
  a.option("model", "NAME|FILE", "ground model for the LIDAR step", "vehicle");
  addSettingOptions(a, selfSupSettingInfo());  // select, texture, max-train, horizon-margin, t1, t2, ...
  a.flag("exact", "classify every pixel exactly (slow) instead of through the interpolation table");
  a.flag("no-refine", "--refine-mask off: write the classifier's plain mask (no largest-region / hole-filling refinement)");
  return a;
}

cli::Args visualClassifyArgs() {
  cli::Args a("visual-classify", "--model M --image I --output MASK.png [options]",
              "Classifies every pixel of an image with a visual model written by 'terramap selfsup'\n"
              "(its visual.model). MASK.png: 8-bit, image size, 255 ground, 0 non-ground.\n"
              "By default the decision function is read from an interpolation table built from the\n"
              "model, with pixels near the decision boundary evaluated exactly; --exact evaluates\n"
              "every pixel exactly. The mask is then refined as selfsup does (decision box of about\n"
              "width/32 pixels, largest connected ground region, holes filled; Zhou et al. sec. 7.1.1),\n"
              "so the model on its own image reproduces selfsup's mask.png; --no-refine gives the plain\n"
              "per-pixel mask (selfsup's mask_raw.png).");
  a.option("model", "M", "visual model (visual.model)");
  a.option("image", "I", "image to classify (any size), or a folder of .png / .jpg images (batch: MASK must hold {stem})");
  a.option("output", "MASK.png", "output mask; in batch mode a name with {stem}, e.g. masks/{stem}.png");
  a.flag("exact", "evaluate the SVM exactly at every pixel (slow)");
  a.flag("no-refine", "write the plain per-pixel mask");
  addBatchOptions(a);
  return a;
}

cli::Args visualEvalArgs() {
  cli::Args a("visual-eval", "--mask M --truth T [options] [--image I --training CSV --model M --roc PREFIX]",
              "Scores a ground mask (255 ground) against pixel truth: a label image with --ground-classes\n"
              "(e.g. RELLIS 1,3,10,23,31,33 with --ignore-classes 0,7), or a mask (> 127 ground).\n"
              "Prints pixel accuracy, precision, recall, F1 and IoU of the ground class, the non-ground IoU,\n"
              "their mean (mIoU), and the best-row oracle's (the one row, chosen with the truth, below which\n"
              "everything is called ground: the baseline a classifier must beat).\n"
              "With --image, --training (training.csv of selfsup), --model (its visual.model) and --roc,\n"
              "also trains the paper's Fig. 14 comparison classifiers on the same training pixels (the\n"
              "selected features, all 15, the remaining ones), evaluates each exactly on a regular\n"
              "sample of the truth pixels, and writes PREFIX.csv (classifier,threshold,fpr,tpr) and\n"
              "PREFIX.png.");
  a.option("mask", "M", "predicted mask (8-bit, 255 ground)");
  a.option("truth", "T", "truth image (8-bit)");
  a.option("ground-classes", "IDS", "truth values that are ground (default: truth is a mask, > 127 ground)");
  a.option("ignore-classes", "IDS", "truth values left out", "");
  a.option("image", "I", "the image (for the ROC classifiers)");
  a.option("training", "CSV", "training pixels (training.csv of selfsup)");
  a.option("model", "M", "the selfsup visual.model (its selected features)");
  a.option("roc", "PREFIX", "write PREFIX.csv and PREFIX.png");
  addSettingOptions(a, featureSetRocSettingInfo());  // roc-pixels
  return a;
}

cli::Args simulateArgs() {
  cli::Args a("simulate", "forest|street|rgbd --frames N --seed S --output-dir D [options]",
              "Writes a synthetic recording with exact ground truth in the layout of the real sets.\n"
              "forest: a robot traverse through procedural forest (slopes up to 15 degrees, trees, bushes,\n"
              "logs, soil and grass, changing light), one frame a second at 1 m/s: D/velodyne/NNNNNN.bin,\n"
              "D/labels/NNNNNN.label and D/gt_2/NNNNNN.png (ids 0 unknown/no return, 1 soil, 2 grass,\n"
              "3 trunk, 4 canopy, 5 bush, 6 log, 7 sky, 8 rock, 9 tall grass; drivable = 1, 2; obstacles = all\n"
              "but 0, 1, 2, 7), D/image_2/NNNNNN.png, D/calib.yaml (terramap calibration), D/poses.txt\n"
              "(KITTI: T_world_lidar, 12 numbers a line), D/params.yaml. --undergrowth dense adds tall grass\n"
              "(0.3-1 m, grass-coloured), bushes, logs and rocks (soil-coloured) over at least a quarter of\n"
              "the image below the horizon, a 2.5 m wide strip along the path kept clear.\n"
              "The same seed gives the same bytes. An existing non-empty D needs --force (it is replaced).\n"
              "rgbd: a Kinect-like RGB-D camera (640x480, fx = fy = 525) driven along a street (road, raised\n"
              "sidewalks, walls, parked cars, bins, poles) at 1 m/s, 30 Hz, in the TUM RGB-D layout: D/rgb/,\n"
              "D/depth/ (16-bit PNG, metres x 5000, 0 = hole), D/rgb.txt, D/depth.txt, D/groundtruth.txt\n"
              "(timestamp tx ty tz qx qy qz qw), D/terrain/ (0 background, 1 sidewalk, 2 road), D/params.yaml.\n"
              "street: a still camera (768x576, 10 fps) over a road with sidewalks, grass, trees and a wall;\n"
              "pedestrians walk along the sidewalks and some cross, vehicles drive their lanes; shadows,\n"
              "occlusion, image noise: D/frames/NNNNNN.png, D/terrain_gt.png (0 background, 1 sidewalk,\n"
              "2 road), D/objects.txt (per frame: id, class, box, visible pixels), D/params.yaml.");
  a.positional("SCENE", "forest, street or rgbd");
  a.option("frames", "N", "frames to write (>= 1)");
  a.option("output-dir", "D", "output folder");
  addSettingOptions(a, sim::simulateSettingInfo());  // seed; forest: lidar, undergrowth
  a.flag("force", "replace an existing non-empty output folder");
  return a;
}

cli::Args rgbdMapArgs() {
  cli::Args a("rgbd-map", "--sequence D | --bag BAG --color-topic T --depth-topic T --output-dir O [options]",
              "RGB-D mapping (Yi, Song & Cho 2014 sec. 4, Algorithm 3): every frame registered to the map by\n"
              "Harris corners with ORB descriptors, RANSAC three-point alignment and a feature +\n"
              "point-to-plane ICP (motion model when the features fail); the ground plane of each frame\n"
              "from its V-disparity map (sec. 4.1); the frames fused into a voxel map with colour and\n"
              "class votes. With --terrain-model (terramap terrain-train) the ground takes terrain classes\n"
              "(road, sidewalk, background ground; MaxWins over each ground region), else ground vs obstacle.\n"
              "D: the TUM RGB-D layout (rgb.txt, depth.txt, depth 1/5000 m) or the Redwood / ICL-NUIM layout\n"
              "(color/ or image/ and depth/ in mm), detected. Writes into O: trajectory.txt (TUM: stamp or\n"
              "frame index, tx ty tz qx qy qz qw, camera to world, the first pose the identity), map.ply\n"
              "(x y z, red green blue: the class colours, blue road, green sidewalk, red obstacle;\n"
              "label), map.png (a picture of the map and the path), frames.csv, summary.json, params.yaml.\n"
              "When D holds a truth trajectory (groundtruth.txt, a .log), the ATE against it is printed.\n"
              "Nothing is written on failure.");
  a.option("sequence", "D", "RGB-D sequence folder");
  addBagOptions(a, "color-topic", "depth-topic", "the depth topic (Image 16UC1 in --depth-scale units, default mm, or 32FC1 m; "
                "CompressedImage png / compressedDepth)", true);
  a.option("output-dir", "O", "output folder (created when absent)");
  a.option("intrinsics", "fx,fy,cx,cy|FILE", "camera intrinsics (default: the folder's camera.json, else 525,525,319.5,239.5)");
  a.option("depth-scale", "U", "depth units per metre (default: the layout's, TUM 5000, Redwood 1000)");
  a.option("terrain-model", "M", "terrain model of 'terramap terrain-train' (classes road / sidewalk / background)");
  a.option("max-frames", "N", "use the first N frames only (0 = all)", "0");
  addSettingOptions(a, rgbdMapperSettingInfo());  // voxel, map-max-depth, pixel-stride, map-every, label-every
  a.option("map-format", "ply|pcd", "map file format (map.ply or map.pcd: PCL PointXYZRGBL)", "ply");
  a.flag("true-color", "colour the map by the images instead of the classes");
  // The odometry's settings (RgbdOdometryParams::settings(), defaults from the struct).
  addSettingOptions(a, RgbdOdometryParams::settings(), RgbdOdometryParams{}, "odometry: ");
  return a;
}

cli::Args terrainTrainArgs() {
  cli::Args a("terrain-train", "--image I --truth T --output M [options]",
              "Supervised terrain classifier (the baseline of Yi, Song & Cho 2014 Table 1): random 12x12 patches\n"
              "wholly inside one class of the truth (CV_8UC1 ids 0 background, 1 sidewalk, 2 road; other values\n"
              "belong to no class), eq. (8) features (RGB and Lab means, 5-bin edge histogram), a one-against-one\n"
              "RBF SVM with class weights by count, C and gamma by cross-validation (printed). With patches of only\n"
              "two classes the model is a 2-class one (and says so). Writes M (terramap-terrain-model) and\n"
              "M.params.yaml; nothing on failure. The model is what 'terramap rgbd-map --terrain-model' takes.");
  a.option("image", "I", "image (8-bit colour)");
  a.option("truth", "T", "terrain truth of the image (8-bit class ids, same size)");
  a.option("output", "M", "model file to write");
  a.option("per-class", "N|B,S,R", "patches per class: N for each, or background,sidewalk,road (paper 400,200,200)", "400,200,200");
  addSettingOptions(a, terrainClassifierSettingInfo());  // patch, stride, fill, edge-threshold, folds, grids, seed
  return a;
}

cli::Args terrainEvalArgs() {
  cli::Args a("terrain-eval", "--model M --image I --truth T [--output-dir D]",
              "Classifies every pixel of an image with a terrain model (terramap terrain-train) and scores it\n"
              "against the truth (8-bit ids 0 background, 1 sidewalk, 2 road; other values ignored): prints the\n"
              "error rate and the 3x3 confusion (rows truth). With --output-dir writes D/terrain.png (class ids),\n"
              "D/terrain_color.png (red background, blue sidewalk, green road), D/summary.json, D/params.yaml.");
  a.option("model", "M", "terrain model");
  a.option("image", "I", "image to classify");
  a.option("truth", "T", "terrain truth (same size)");
  a.option("output-dir", "D", "output folder (created when absent)");
  a.option("stride", "PX", "patch grid step (default: the model's)");
  SettingInfo fill = setting::findInfo(terrainClassifierSettingInfo(), "fill");
  fill.default_text.clear();  // the model's
  addSettingOption(a, fill, "; default: the model's");
  return a;
}

cli::Args objectTrainArgs() {
  cli::Args a("object-train", "--person DIR --vehicle DIR [--other DIR] --output M [options]",
              "Human / vehicle classifier of Yi, Song & Cho 2014 (sec. 3.2): the edge histogram of eq. (3) (vertical,\n"
              "horizontal, 45, 135 degrees, non-edge; global and per sub-image) of every crop (optionally plus its\n"
              "aspect ratio, --shape), an RBF SVM (one-against-one with --other), C and gamma by grouped k-fold\n"
              "cross-validation: the crops of each folder are sorted by name (digit runs by value) and cut into runs\n"
              "of --group-size files, and a run stays in one fold (crops cut from video are near-duplicates). Prints\n"
              "the cross-validation accuracy, its confusion, the chosen C and gamma, and for a class whose crops\n"
              "come from several folders the accuracy on each folder held out. Writes M (terramap-object-model)\n"
              "and M.params.yaml; nothing on failure. The model is what 'terramap observe --object-model' takes.\n"
              "A folder or crop reached from two classes (the same folder twice, one inside another, a link) is refused;\n"
              "'terramap object-eval' scores a model on crops it was not trained on.");
  a.option("person", "DIR", "folder of person crops (PNG / JPEG, searched recursively; each side >= 8 pixels, at most\n"
           "16 Mpx; links to folders followed once, a loop refused)");
  a.option("vehicle", "DIR", "folder of vehicle crops");
  a.option("other", "DIR", "folder of crops of neither class (optional third class)");
  a.option("output", "M", "model file to write");
  a.option("group-size", "N", "files per cross-validation group (a run of name-sorted files of one folder), >= 1", "20");
  addSettingOptions(a, objectFeatureSettingInfo());  // grid, edge-threshold, shape, width, height, fit
  addSettingOptions(a, objectTrainSettingInfo());    // folds, c-grid, gamma-grid, cv-tolerance, seed
  a.flag("no-holdout", "skip the held-out-folder evaluation");
  return a;
}

cli::Args objectEvalArgs() {
  cli::Args a("object-eval", "--model M --person DIR --vehicle DIR [--other DIR] [--json FILE]",
              "Scores an object classifier (terramap object-train; default the shipped <data>/models/object.model)\n"
              "on folders of crops it was not trained on: every crop is classified as 'terramap observe' classifies a\n"
              "blob, and the accuracy of each source folder and class and the confusion (rows truth, columns\n"
              "predicted) are printed; --json FILE writes them too. Crops as object-train reads them: PNG / JPEG below\n"
              "each folder (recursively), each side >= 8 pixels, at most 16 Mpx. Give at least one class folder.");
  a.option("model", "M", "object classifier; default <data>/models/object.model", "");
  a.option("person", "DIR", "folder of person crops");
  a.option("vehicle", "DIR", "folder of vehicle crops");
  a.option("other", "DIR", "folder of crops of neither class");
  a.option("json", "FILE", "also write the scores as JSON");
  return a;
}

cli::Args observeArgs() {
  cli::Args a("observe", "--video V | --frames DIR | --bag BAG --image-topic T --output-dir D [options]",
              "Terrain learned by watching (Yi, Song & Cho 2014 sec. 3): a still camera's video; moving objects by\n"
              "MOG2 background subtraction (shadows removed), tracked (Algorithm 1) and classified as human or\n"
              "vehicle (--object-model); the paths of humans make the sidewalk map, those of vehicles the road map\n"
              "(Algorithm 2); 12x12 patches from the paths plus mean-shift-selected background (eq. 5-7) train the\n"
              "3-class terrain SVM, which classifies the whole scene. Writes D/terrain.png (ids 0 background,\n"
              "1 sidewalk, 2 road), D/terrain_color.png, D/paths.png, D/background.png, D/terrain.model,\n"
              "D/tracks.csv, D/summary.json and D/params.yaml; with too few paths it fails and writes no model.");
  a.option("video", "V", "video file (any format OpenCV's FFmpeg backend reads)");
  a.option("frames", "DIR", "folder of frame images (PNG / JPEG, in natural name order: 2.png before 10.png) instead of --video");
  addBagOptions(a, "image-topic", "", "", false);
  a.option("output-dir", "D", "output folder (created when absent)");
  a.option("object-model", "M", "object classifier (terramap object-train); default <data>/models/object.model", "");
  a.option("max-frames", "N", "use at most N frames (0 = all)", "0");
  addSettingOptions(a, observeSettingInfo());  // detection, tracking, paths, terrain data (ObserveParams)
  return a;
}

cli::Args onlineArgs() {
  cli::Args a("online", "--sequence D | --bag BAG --image-topic T --scan-topic T --calib C --output-dir O [options]",
              "Online learning along a traverse (Zhou et al. 2012 sec. 7, 8.3): the first frame's LIDAR scan\n"
              "trains the visual classifier (as selfsup), then every frame is classified, judged by the\n"
              "morphological self-evaluation (EAFP, EAFN, EAF of eq. 17-19 against the first frame's values +\n"
              "--margin) and, when one exceeds its threshold, retrained on a bounded training database (sec. 7.2).\n"
              "D: image_2/NNNNNN.png (or .jpg; the frames, natural name order), velodyne/NNNNNN.bin (frame 0, and\n"
              "every K frames with --lidar-every K), optional gt_2/NNNNNN.png (ids 1 soil, 2 grass drivable, 0 left\n"
              "out), and a calibration: calib.yaml (terramap), calib.txt (KITTI odometry or object style) or\n"
              "calib/NNNNNN.txt (KITTI object, a file a frame). 'terramap simulate forest' writes this layout.\n"
              "Writes into O: masks/NNNNNN.png (255 ground), frames.csv, events.csv (retrainings), accuracy.png\n"
              "(accuracy against frame, online and fixed; EAF when there is no gt_2), iou.png (mIoU against frame,\n"
              "with the horizon line and the best-row oracle; with truth only), summary.json, params.yaml.\n"
              "Nothing is written on failure.");
  a.option("sequence", "D", "sequence folder");
  addBagOptions(a, "image-topic", "scan-topic", "the sensor_msgs/PointCloud2 topic of the LIDAR", true);
  a.option("calib", "C", "with --bag: the LIDAR-to-camera calibration (terramap YAML, or KITTI calib.txt); or, instead,\n"
           "--camera-info-topic (the camera's intrinsics) with the pose from --tf-topic");
  a.option("tf-topic", "T", "with --bag and --camera-info-topic: the tf2_msgs/TFMessage topic holding the LIDAR-to-camera pose\n"
           "(the frames of the scan's and the camera info's header)", "/tf_static");
  a.option("output-dir", "O", "output folder (created when absent)");
  a.flag("fixed", "train once at the first frame and never retrain (the paper's fixed classifier)");
  a.option("max-frames", "N", "use the first N frames only (0 = all)", "0");
  addSettingOptions(a, onlineSettingInfo(), {"lidar_every", "margin", "capacity", "boundary_px", "candidates"});
  a.option("model", "NAME|FILE", "ground model for the LIDAR step", "vehicle");
  // The first frame's self-supervised chain (and every reselecting refresh): selfsup's flags.
  addSettingOptions(a, selfSupSettingInfo(), onlineSelfSupKeys(),
                    "; at the first frame and every reselecting refresh");
  a.option("config", "NAME", "terramap (the defaults below) or paper (Zhou et al. sec. 7 as published: the LIDAR at\n"
           "frame 0 only, --candidates both, --refresh keep, --lidar-labels off, --guard off, --texture off);\n"
           "flags given explicitly override it", "terramap");
  addSettingOptions(a, onlineSettingInfo(), {"refresh", "refresh_drop", "refresh_min_gap", "refresh_samples",
                                              "lidar_labels", "lidar_label_radius", "lidar_label_t1", "guard"});
  a.option("truth", "DIR", "score against hand-drawn masks instead of gt_2: DIR/ground_truth_NAME.png or DIR/NAME.png\n"
           "(8-bit, > 127 ground; NAME the frame's name); frames without a mask are not scored");
  return a;
}

namespace {

using CameraMainFn = int (*)(const char*, int, char**);
using CameraVersionFn = const char* (*)();

/// The camera module's terramap_camera_main (module.hpp: $TERRAMAP_CAMERA_MODULE, <exe dir>/../lib/
/// or <exe dir>/../lib/terramap/), loaded once.
CameraMainFn cameraMain() {
  static CameraMainFn fn = nullptr;
  if (fn) return fn;
  static const ModuleSpec kCamera = {"libterramap_camera.so", "TERRAMAP_CAMERA_MODULE", "camera module",
                                     "terramap_camera_main", "terramap_camera", "OpenCV is needed"};
  std::string path;
  void* h = loadModule(kCamera, &path);
  auto version = reinterpret_cast<CameraVersionFn>(moduleSymbol(h, "terramap_camera_version"));
  if (!version) throw FileError(path, "not a terramap camera module (terramap_camera_version missing)");
  if (std::string(version()) != TERRAMAP_VERSION)
    throw FileError(path, std::string("camera module of terramap ") + version() + ", this is " + TERRAMAP_VERSION +
                              "; rebuild terramap_camera");
  fn = reinterpret_cast<CameraMainFn>(moduleSymbol(h, "terramap_camera_main"));
  return fn;
}

/// Flags are checked here first (--help and usage errors without loading OpenCV), then the
/// command runs in the module.
int forward(const char* name, cli::Args (*args)(), int argc, char** argv) {
  cli::Args a = args();
  if (!a.parse(argc, argv)) return 0;
  return cameraMain()(name, argc, argv);
}

}  // namespace

// Each camera command's run function in the executable: its flags, then the module's body.
#define TERRAMAP_COMMAND(NAME, RUN, ARGS, STAGE, SUMMARY, ...)
#define TERRAMAP_CAMERA_COMMAND(NAME, RUN, BODY, ARGS, STAGE, SUMMARY, ...) \
  int RUN(int argc, char** argv) { return forward(NAME, ARGS, argc, argv); }
#include "command_list.hpp"
#undef TERRAMAP_COMMAND
#undef TERRAMAP_CAMERA_COMMAND

}  // namespace terramap::app
