#pragma once
namespace terramap::app {
int cmdGround(int argc, char** argv);
int cmdGroundTrain(int argc, char** argv);
int cmdGroundEval(int argc, char** argv);
int cmdSelfSup(int argc, char** argv);
int cmdVisualClassify(int argc, char** argv);
int cmdVisualEval(int argc, char** argv);
int cmdSimulate(int argc, char** argv);
}  // namespace terramap::app
