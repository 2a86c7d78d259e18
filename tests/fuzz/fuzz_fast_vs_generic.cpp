// libFuzzer, differential: arbitrary bytes as a .gltf file loaded twice,
// with the nodes and lights read by the fast reader (scene/gltf_fast_parse.h)
// and by tinygltf alone. Both ways must give the same answer: the same
// Scene field by field and bit by bit with the same warnings, or the same
// error. A difference prints both answers and aborts.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuzz_common.h"
#include "scene/gltf_load_path.h"
#include "scene_equality.h"

namespace {

[[noreturn]] void differ(const std::string& what) {
  std::fprintf(stderr, "fast and generic loads differ: %s\n", what.c_str());
  std::abort();
}

std::string describe(const tessera::Expected<tessera::LoadedScene>& r) {
  return r ? std::string("a scene") : "error \"" + r.error().message + "\"";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace tessera;
  const LoadOptions options = fuzz::fuzzLoadOptions();
  const Expected<LoadedScene> fast = gltf::loadGltfFromMemoryUsing(
      gltf::NodeParsing::Fast, data, size, "fuzz.gltf", fuzz::scratchFolder(), options, nullptr);
  const Expected<LoadedScene> generic = gltf::loadGltfFromMemoryUsing(
      gltf::NodeParsing::Generic, data, size, "fuzz.gltf", fuzz::scratchFolder(), options,
      nullptr);
  const auto answers = [&] { return "fast gives " + describe(fast) + ", generic " + describe(generic); };
  if (fast.ok() != generic.ok()) differ(answers());
  if (!generic) {
    if (fast.error().message != generic.error().message ||
        fast.error().kind != generic.error().kind)
      differ(answers());
    return 0;
  }
  if (fast->warnings != generic->warnings) differ("the warnings");
  if (const std::string d = testing::sceneDifference(fast->scene, generic->scene); !d.empty())
    differ("the scenes, first at " + d);
  return 0;
}
