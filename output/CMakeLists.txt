# Output: EXR and PNG writers, all-or-nothing files.
tessera_layer(output DEPENDS render)
target_sources(tessera_output PRIVATE
  atomic_file.cpp
  display_transform.cpp
  exr_header.cpp
  exr_input.cpp
  exr_output.cpp
  pending_files.cpp
  frame_output.cpp
  png_filter.cpp
  png_output.cpp
  srgb_quantize.cpp
  stats_file.cpp
  tonemap.cpp
  zlib_strips.cpp
)
# zlib directly for PNG (parallel strips, output/zlib_strips.h); TBB for the
# frame's threads.
target_link_libraries(tessera_output PRIVATE OpenEXR::OpenEXR ZLIB::ZLIB TBB::tbb)
target_compile_definitions(tessera_output PRIVATE TESSERA_VERSION="${PROJECT_VERSION}")
