// libFuzzer: arbitrary bytes as a .gltf file (JSON text). Every input must
// end in a scene or an Error; loaded scenes are rendered at 24x16.
#include <cstddef>
#include <cstdint>

#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace tessera;
  Expected<LoadedScene> loaded =
      loadGltfFromMemory(data, size, "fuzz.gltf", fuzz::scratchFolder(), fuzz::fuzzLoadOptions());
  if (loaded) fuzz::renderSmall(loaded->scene);
  return 0;
}
