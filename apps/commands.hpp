#pragma once
// Every command: its run function, and its flag declarations (the key table `terramap run`
// pipeline stages share with the command line).
#include <string>
#include <vector>

#include "cli.hpp"

namespace terramap::app {
int cmdGround(int argc, char** argv);
int cmdGroundTrain(int argc, char** argv);
int cmdGroundEval(int argc, char** argv);
int cmdTrajEval(int argc, char** argv);
int cmdSelfSup(int argc, char** argv);
int cmdVisualClassify(int argc, char** argv);
int cmdVisualEval(int argc, char** argv);
int cmdSimulate(int argc, char** argv);
int cmdRgbdMap(int argc, char** argv);
int cmdTerrainTrain(int argc, char** argv);
int cmdTerrainEval(int argc, char** argv);
int cmdObjectTrain(int argc, char** argv);
int cmdObjectEval(int argc, char** argv);
int cmdObserve(int argc, char** argv);
int cmdOnline(int argc, char** argv);
int cmdView(int argc, char** argv);
int cmdRun(int argc, char** argv);
int cmdReport(int argc, char** argv);

cli::Args groundArgs();
cli::Args groundEvalArgs();
cli::Args trajEvalArgs();
cli::Args groundTrainArgs();
cli::Args selfSupArgs();
/// The files selfsup writes in its --output-dir (also checked by `terramap run` against the
/// other items' files).
const std::vector<std::string>& selfSupOutputNames();
cli::Args simulateArgs();
cli::Args rgbdMapArgs();
cli::Args terrainTrainArgs();
cli::Args terrainEvalArgs();
cli::Args objectTrainArgs();
cli::Args objectEvalArgs();
cli::Args observeArgs();
cli::Args onlineArgs();
cli::Args visualClassifyArgs();
cli::Args visualEvalArgs();
cli::Args runArgs();
}  // namespace terramap::app
