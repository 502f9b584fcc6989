// libFuzzer harness: visual model files (terramap::VisualModel::deserialize of the file's text,
// as the vision commands read them), then one SVM decision on the result (a model that
// deserializes must be safe to evaluate).
#include <vector>

#include "fuzz_util.hpp"
#include "terramap/io/io.hpp"
#include "terramap/vision/visual_classifier.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace terramap;
  const std::string path = fuzz::writeInput(data, size, ".model");
  fuzz::run([&] {
    const VisualModel model = VisualModel::deserialize(io::readTextFile(path));
    if (model.svm.trained() && model.svm.dims() > 0 && model.svm.dims() <= 4096) {
      const std::vector<float> row(size_t(model.svm.dims()), 0.5f);
      (void)model.svm.decision(row.data());
    }
  });
  return 0;
}
