// glTF 2.0 loading (.gltf with external or data-URI buffers, and .glb) into
// a Scene, following shared SCENES.md: meshes and the node hierarchy of the
// default scene, cameras, KHR_lights_punctual lights, extras.phong on
// materials, lights and scenes, and the metallic-roughness fallback.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/scene.h"

namespace tessera {

struct LoadedScene {
  Scene scene;
  std::vector<std::string> warnings;  // one line each, naming the file
};

struct LoadOptions {
  int scene_index = -1;  // -1: the file's default scene (`scene`, else 0)
};

// Errors name the file and the problem (ErrorKind::Scene); nothing partial
// is returned.
Expected<LoadedScene> loadGltf(const std::filesystem::path& path,
                               const LoadOptions& options = {});

}  // namespace tessera
