# Output: EXR and PNG writers, all-or-nothing files.
tessera_layer(output DEPENDS render)
target_sources(tessera_output PRIVATE
  atomic_file.cpp
  exr_input.cpp
  exr_output.cpp
  frame_output.cpp
  png_output.cpp
  stats_file.cpp
  tonemap.cpp
)
target_link_libraries(tessera_output PRIVATE OpenEXR::OpenEXR PNG::PNG)
