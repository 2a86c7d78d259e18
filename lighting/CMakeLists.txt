tessera_layer(lighting DEPENDS gbuffer)
target_sources(tessera_lighting PRIVATE
  cull.cpp
  cull_kernels.cpp
  cull_kernels_scalar.cpp
  flat_pass.cpp
  gouraud.cpp
  light_soa.cpp
  light_terms.cpp
  lighting_pass.cpp
  shade_point.cpp
  shade_tile.cpp
  shade_tile_scalar.cpp
  shading_settings.cpp
  tile_bounds.cpp
  toon_outline.cpp
  vectors.cpp
)

# SIMD lighting kernels: one source each (shade_tile_kernel.inc, and
# tile_bounds_, light_rects_ and light_bins_kernel.inc) compiled per
# instruction set, flags on those files only, chosen at run time by CPU
# detection. TESSERA_SIMD=OFF builds only the portable scalar kernels.
#
# The culling kernels' float results must not depend on the ISA (light rects
# are compared bit for bit): no contraction of a * b + c into an FMA there.
set_source_files_properties(cull_kernels_scalar.cpp PROPERTIES
                            COMPILE_OPTIONS "-ffp-contract=off")
if(TESSERA_SIMD AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_sources(tessera_lighting PRIVATE shade_tile_avx2.cpp shade_tile_avx512.cpp
                                 cull_kernels_avx2.cpp cull_kernels_avx512.cpp)
  set_source_files_properties(shade_tile_avx2.cpp
                              PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  set_source_files_properties(cull_kernels_avx2.cpp
                              PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma;-ffp-contract=off")
  set_source_files_properties(shade_tile_avx512.cpp
                              PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx2;-mfma;-Wno-maybe-uninitialized")
  # -Wno-uninitialized: GCC 12 warns inside its own AVX-512 headers (the
  # self-initialised _mm512_undefined_* of the masked built-ins, GCC PR 105593).
  set_source_files_properties(cull_kernels_avx512.cpp
                              PROPERTIES COMPILE_OPTIONS
                              "-mavx512f;-mavx2;-mfma;-ffp-contract=off;-Wno-maybe-uninitialized;-Wno-uninitialized")
  set_source_files_properties(cull_kernels.cpp shade_tile.cpp
                              PROPERTIES COMPILE_DEFINITIONS "TESSERA_HAVE_AVX2=1;TESSERA_HAVE_AVX512=1")
endif()
