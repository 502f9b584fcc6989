// Every command of terramap, declared once (no include guard: expanded several times). A new
// command is one line here and its own file(s): its flag table ARGS() and its body RUN (a camera
// command: the flag table in camera_args.cpp, outside the OpenCV module, and the body BODY in
// its cmd_*.cpp of the module). Expanded from this list:
//   - commands.hpp and camera_module.hpp: the declarations of RUN, ARGS and BODY;
//   - registry.cpp: the registry main() dispatches from, `terramap --help` lists and
//     `terramap run` takes its stages from;
//   - camera_args.cpp: each camera command's RUN in the executable, which checks the flags and
//     forwards to the module; camera_module.cpp: the module's dispatch to BODY.
//
// TERRAMAP_COMMAND(NAME, RUN, ARGS, STAGE, SUMMARY, OUTPUTS...)              in the executable
// TERRAMAP_CAMERA_COMMAND(NAME, RUN, BODY, ARGS, STAGE, SUMMARY, OUTPUTS...) in the camera module
//   STAGE    true: usable as a `terramap run` stage (it makes outputs from inputs);
//   OUTPUTS  the flags that name what it writes, {flag, tree, suffixes} (app::CommandOutput):
//            the files are the flag's value followed by each suffix; `tree`: a folder wholly the
//            command's. `terramap run` checks them against every item's inputs and outputs.
//            TERRAMAP_NO_OUTPUTS: none.

#ifndef TERRAMAP_NO_OUTPUTS
#define TERRAMAP_NO_OUTPUTS
#endif

TERRAMAP_COMMAND("ground", cmdGround, groundArgs, true, "label every point of a LIDAR scan ground / non-ground",
                 {"output", false, {"", ".params.yaml"}}, {"tin", false, {""}})
TERRAMAP_COMMAND("ground-train", cmdGroundTrain, groundTrainArgs, true, "train a ground model from labelled scans",
                 {"output", false, {"", ".params.yaml"}})
TERRAMAP_COMMAND("ground-eval", cmdGroundEval, groundEvalArgs, true,
                 "score ground labels against truth (precision, recall, Type I/II, Table I)", TERRAMAP_NO_OUTPUTS)
TERRAMAP_CAMERA_COMMAND("selfsup", cmdSelfSup, cameraSelfSup, selfSupArgs, true,
                        "LIDAR labels train a camera classifier; classify every pixel",
                        {"output-dir", false, selfSupOutputSuffixes()})
TERRAMAP_CAMERA_COMMAND("visual-classify", cmdVisualClassify, cameraVisualClassify, visualClassifyArgs, true,
                        "apply a visual model to an image (ground mask)", {"output", false, {"", ".params.yaml"}})
TERRAMAP_CAMERA_COMMAND("visual-eval", cmdVisualEval, cameraVisualEval, visualEvalArgs, true,
                        "score a ground mask against pixel labels; ROC curves",
                        {"roc", false, {".csv", ".png", ".params.yaml"}})
TERRAMAP_COMMAND("bag-info", cmdBagInfo, bagInfoArgs, false, "what a ROS 1 or ROS 2 bag holds: duration, chunks, topics with types, counts and the commands that read them",
                 TERRAMAP_NO_OUTPUTS)
TERRAMAP_COMMAND("run", cmdRun, runArgs, false,
                 "run a pipeline file: stages over a set of items (batch, --jobs, --shard, resume)", TERRAMAP_NO_OUTPUTS)
TERRAMAP_CAMERA_COMMAND("simulate", cmdSimulate, cameraSimulate, simulateArgs, true,
                        "write a synthetic recording with exact truth (forest, street, rgbd)", {"output-dir", true, {""}})
TERRAMAP_CAMERA_COMMAND("rgbd-map", cmdRgbdMap, cameraRgbdMap, rgbdMapArgs, true,
                        "RGB-D frames to a trajectory and a 3D semantic voxel map (ICP, V-disparity ground)",
                        {"output-dir", true, {""}})
TERRAMAP_CAMERA_COMMAND("terrain-train", cmdTerrainTrain, cameraTerrainTrain, terrainTrainArgs, true,
                        "train the terrain classifier (background / sidewalk / road) from a truth image",
                        {"output", false, {"", ".params.yaml"}})
TERRAMAP_CAMERA_COMMAND("terrain-eval", cmdTerrainEval, cameraTerrainEval, terrainEvalArgs, true,
                        "classify an image's terrain with a model; error rate and confusion against truth",
                        {"output-dir", true, {""}})
TERRAMAP_CAMERA_COMMAND("object-train", cmdObjectTrain, cameraObjectTrain, objectTrainArgs, true,
                        "train the human / vehicle classifier of terrain-by-watching from image crops",
                        {"output", false, {"", ".params.yaml"}})
TERRAMAP_CAMERA_COMMAND("object-eval", cmdObjectEval, cameraObjectEval, objectEvalArgs, true,
                        "score a human / vehicle classifier on folders of crops: accuracy a folder, confusion",
                        {"json", false, {""}})
TERRAMAP_CAMERA_COMMAND("observe", cmdObserve, cameraObserve, observeArgs, true,
                        "learn sidewalk / road / background from people and vehicles seen by a still camera",
                        {"output-dir", true, {""}})
TERRAMAP_CAMERA_COMMAND("online", cmdOnline, cameraOnline, onlineArgs, true,
                        "online learning along a traverse: self-evaluated, retrained visual ground classifier",
                        {"output-dir", true, {""}})
TERRAMAP_COMMAND("traj-eval", cmdTrajEval, trajEvalArgs, true,
                 "ATE (Horn/Umeyama) and RPE of a camera trajectory against a reference (TUM, Redwood .log)",
                 {"json", false, {""}})
TERRAMAP_COMMAND("view", cmdView, viewArgs, false,
                 "show clouds, TIN meshes, trajectories in a PCL viewer (or --screenshot a PNG)", TERRAMAP_NO_OUTPUTS)
TERRAMAP_COMMAND("report", cmdReport, reportArgs, true,
                 "one self-contained HTML page (plots, tables, pictures) from a run folder's outputs",
                 {"output", false, {""}})
