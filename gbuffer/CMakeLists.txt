tessera_layer(gbuffer DEPENDS scene)
target_sources(tessera_gbuffer PRIVATE
  bin.cpp
  clip.cpp
  frame_geometry.cpp
  gbuffer.cpp
  gbuffer_pass.cpp
  raster_tile.cpp
  raster_tile_scalar.cpp
  resolve.cpp
  setup.cpp
  setup_store.cpp
  surface_coefficients.cpp
)

# The tile walk (raster_tile_kernel.inc) compiled per instruction set, flags
# on those files only, chosen at run time by CPU detection; TESSERA_SIMD=OFF
# builds only the portable scalar kernel. -ffp-contract=off keeps the depth
# arithmetic operation for operation equal to the reference walk's.
set_source_files_properties(raster_tile.cpp raster_tile_scalar.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
# The resolve's scalar path and its SIMD kernel (resolve_avx512.cpp) write the
# same bits only if neither contracts a multiply and an add.
set_source_files_properties(resolve.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
if(TESSERA_SIMD AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_sources(tessera_gbuffer PRIVATE raster_tile_avx2.cpp raster_tile_avx512.cpp resolve_avx512.cpp)
  set_source_files_properties(resolve_avx512.cpp PROPERTIES
                              COMPILE_OPTIONS "-mavx512f;-mavx2;-mfma;-ffp-contract=off;-Wno-maybe-uninitialized")
  set_property(SOURCE resolve.cpp APPEND PROPERTY
               COMPILE_DEFINITIONS "TESSERA_HAVE_AVX512=1")
  set_source_files_properties(raster_tile_avx2.cpp PROPERTIES
                              COMPILE_OPTIONS "-mavx2;-mfma;-ffp-contract=off")
  set_source_files_properties(raster_tile_avx512.cpp PROPERTIES
                              COMPILE_OPTIONS "-mavx512f;-mavx2;-mfma;-ffp-contract=off;-Wno-maybe-uninitialized")
  set_property(SOURCE raster_tile.cpp APPEND PROPERTY
               COMPILE_DEFINITIONS "TESSERA_HAVE_AVX2=1;TESSERA_HAVE_AVX512=1")
endif()
