target_sources(tessera PRIVATE
  atomic_file.cpp
  exr_output.cpp
  frame_camera.cpp
  frame_output.cpp
  gltf_loader.cpp
  image_decode.cpp
  mesh_normals.cpp
  path_policy.cpp
  plane.cpp
  png_output.cpp
  progress.cpp
  render.cpp
  resource_budget.cpp
  stats_json.cpp
  texture.cpp
  texture_tangents.cpp
)
