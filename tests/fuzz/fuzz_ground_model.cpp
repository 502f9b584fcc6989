// libFuzzer harness: ground model files (terramap::GroundModel::deserialize of the file's text,
// as `terramap ground --model FILE` reads them), then a GroundEstimator on the result (which
// validates the model: a model that deserializes must not crash the consumer).
#include "fuzz_util.hpp"
#include "terramap/io/io.hpp"
#include "terramap/pipeline/ground.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace terramap;
  const std::string path = fuzz::writeInput(data, size, ".model");
  fuzz::run([&] {
    GroundModel model = GroundModel::deserialize(io::readTextFile(path));
    GroundEstimator estimator(std::move(model));
  });
  return 0;
}
