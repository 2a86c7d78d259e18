// glTF 2.0 loading (.gltf with external or data-URI buffers, and .glb) into
// a Scene, following docs/scene-conventions.md: meshes and the node hierarchy of the
// default scene, cameras, KHR_lights_punctual lights, extras.phong on
// materials, lights and scenes, and the metallic-roughness fallback.
//
// Scenes are untrusted input. Every index and byte range is checked before
// it is used; external files are read only from the scene's folder (and the
// folders LoadOptions::allowed_paths adds) through core/path_policy.h; the
// bytes read, the JSON size and image sizes are held to limits.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <tessera/error.h>
#include <tessera/scene.h>

namespace tessera {

struct LoadedScene {
  Scene scene;
  std::vector<std::string> warnings;  // one line each, naming the file
};

struct LoadOptions {
  int scene_index = -1;  // -1: the file's default scene (`scene`, else 0)
  // Folders besides the scene's own that buffer and image URIs may name.
  std::vector<std::filesystem::path> allowed_paths;
  // Bytes one load may hold: files read, decoded buffers, and the parsed JSON
  // (counted as kJsonBytesFactor times its text). 0: defaultMemoryBudget().
  uint64_t memory_budget = 0;
  // One file (the scene or a buffer or image it names) at most.
  uint64_t max_file_bytes = uint64_t{2} << 30;
  // An image (PNG or JPEG header) of more pixels is refused before decoding.
  uint64_t max_image_pixels = uint64_t{1} << 27;  // 128 Mpixel, 512 MiB as RGBA8
};

// The parsed JSON document takes up to this many times its text in memory
// (nlohmann::json: 16 bytes per value plus containers, for a few bytes of text).
inline constexpr uint64_t kJsonBytesFactor = 24;

// Errors name the file and the problem (ErrorKind::Scene); nothing partial
// is returned.
Expected<LoadedScene> loadGltf(const std::filesystem::path& path,
                               const LoadOptions& options = {});

// The same for bytes already in memory (a .gltf's JSON text or a .glb):
// `name` is the file named in messages (its extension .glb makes a short
// input "truncated"), `folder` the one URIs are relative to.
Expected<LoadedScene> loadGltfFromMemory(const unsigned char* data, size_t size,
                                         const std::string& name,
                                         const std::filesystem::path& folder,
                                         const LoadOptions& options = {});

// The scene's camera chosen by glTF camera index ("1") or by name (the
// camera's, else its node's): the first camera node, in node order, that
// matches. ErrorKind::Usage listing the cameras when none does.
Expected<Camera> selectCamera(const Scene& scene, const std::string& index_or_name);

}  // namespace tessera
