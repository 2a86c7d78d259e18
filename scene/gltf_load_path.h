// The loader with its way of reading nodes and lights chosen: loadGltf and
// loadGltfFromMemory use NodeParsing::Auto; the tests compare Fast with
// Generic on the same files, which must give the same Scene, the same
// warnings and the same errors.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <tessera/gltf.h>

#include "scene/load_memory.h"

namespace tessera::gltf {

enum class NodeParsing {
  Auto,     // Fast when the arrays it reads outweigh what it copies (gltf_loader.cpp)
  Fast,     // the nodes and lights read from the text (scene/gltf_fast_parse.h) when it can
  Generic,  // everything parsed by tinygltf
};

// loadGltfFromMemory, reading nodes and lights as `parsing` says.
// `release_after_parse`, when given, holds `data` and is emptied as soon as
// tinygltf is done with it, before the Scene is built.
Expected<LoadedScene> loadGltfFromMemoryUsing(NodeParsing parsing, const unsigned char* data,
                                              size_t size, const std::string& name,
                                              const std::filesystem::path& folder,
                                              const LoadOptions& options,
                                              FileBytes* release_after_parse);

}  // namespace tessera::gltf
