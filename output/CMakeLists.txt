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

# The 8-bit display transform's AVX-512 kernel (display_transform_avx512.cpp)
# writes the scalar path's bytes only if neither side contracts a multiply
# and an add: -ffp-contract=off on both (tonemap.cpp holds the scalar
# operators). TESSERA_SIMD=OFF builds the scalar path alone.
set_source_files_properties(tonemap.cpp display_transform.cpp PROPERTIES
                            COMPILE_OPTIONS "-ffp-contract=off")
if(TESSERA_SIMD AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_sources(tessera_output PRIVATE display_transform_avx512.cpp)
  set_source_files_properties(display_transform_avx512.cpp PROPERTIES
                              COMPILE_OPTIONS "-mavx512f;-mavx2;-ffp-contract=off;-Wno-maybe-uninitialized")
  set_property(SOURCE display_transform.cpp APPEND PROPERTY
               COMPILE_DEFINITIONS "TESSERA_HAVE_AVX512=1")
endif()
