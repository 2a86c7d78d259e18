target_sources(tessera PRIVATE
  bin.cpp
  clip.cpp
  frame_geometry.cpp
  gbuffer.cpp
  gbuffer_pass.cpp
  raster_tile.cpp
  resolve.cpp
  setup.cpp
)
