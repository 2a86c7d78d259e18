# The scene: model helpers, glTF loading, textures, the frame's camera.
tessera_layer(scene DEPENDS core)
target_sources(tessera_scene PRIVATE
  frame_camera.cpp
  gltf_accessors.cpp
  gltf_animation.cpp
  gltf_fast_parse.cpp
  gltf_lights_cameras.cpp
  gltf_loader.cpp
  gltf_materials.cpp
  gltf_nodes.cpp
  gltf_records.cpp
  gltf_skins.cpp
  gltf_validate.cpp
  image_decode.cpp
  json_reader.cpp
  load_memory.cpp
  mesh_normals.cpp
  path_policy.cpp
  pose.cpp
  texture.cpp
  texture_tangents.cpp
)
target_link_libraries(tessera_scene PRIVATE TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
