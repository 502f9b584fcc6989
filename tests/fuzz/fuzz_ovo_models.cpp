// libFuzzer harness: the one-against-one model files, terrain (terramap::TerrainModel, what
// `terramap rgbd-map --terrain-model` and `terrain-eval` read) and object (terramap::ObjectModel,
// what `terramap observe --object-model` reads), which share the key-value reader and the
// "pair A B LINES" blocks; then one prediction on what loads.
#include <vector>

#include "fuzz_util.hpp"
#include "terramap/io/io.hpp"
#include "terramap/observe/object_classifier.hpp"
#include "terramap/vision/terrain_classifier.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace terramap;
  const std::string path = fuzz::writeInput(data, size, ".model");
  fuzz::run([&] {
    // The reader the first word names (each refuses the other's files by that word).
    const std::string text = io::readTextFile(path);
    if (text.rfind("terramap-terrain-model", 0) == 0) {
      const TerrainModel t = TerrainModel::deserialize(text);
      const std::vector<float> row(size_t(kTerrainFeatureDims), 0.5f);
      (void)t.predict(row.data());
    } else {
      const ObjectModel o = ObjectModel::deserialize(text);
      if (o.features.dims() <= 4096) {
        const std::vector<float> row(size_t(o.features.dims()), 0.5f);
        (void)o.predict(row.data());
      }
    }
  });
  return 0;
}
