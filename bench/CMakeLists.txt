# Benchmarks through the public API only (they include <tessera/...> and
# link tessera::tessera): what a user of the library or the CLI gets.
add_executable(tessera_bench_frame bench_frame.cpp)
target_link_libraries(tessera_bench_frame PRIVATE tessera::tessera benchmark::benchmark
                      tessera_warnings)
add_executable(tessera_bench_lighting bench_lighting.cpp)
target_link_libraries(tessera_bench_lighting PRIVATE tessera::tessera benchmark::benchmark
                      tessera_warnings)

# Kernel diagnostics (internal: the lighting kernel against the FMA peak),
# the one benchmark that reaches into the layers; its peak kernels get their
# instruction-set flags on their own files only.
add_executable(tessera_bench_kernels bench_kernels.cpp fma_peak.cpp)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_sources(tessera_bench_kernels PRIVATE fma_peak_avx2.cpp fma_peak_avx512.cpp)
  set_source_files_properties(fma_peak_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  set_source_files_properties(fma_peak_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-mfma")
endif()
target_link_libraries(tessera_bench_kernels PRIVATE tessera::tessera tessera_lighting
                      benchmark::benchmark TBB::tbb tessera_warnings)

# The llvmpipe yardstick (built when EGL and OpenGL are found).
add_subdirectory(llvmpipe)

# The textured G-buffer against the same materials' factors (DamagedHelmet
# from the shared sample models beside the repository).
add_executable(tessera_bench_textures bench_textures.cpp)
target_link_libraries(tessera_bench_textures PRIVATE tessera::tessera benchmark::benchmark
                      tessera_warnings)
target_compile_definitions(tessera_bench_textures PRIVATE
                           TESSERA_BENCH_ASSETS="${PROJECT_SOURCE_DIR}/../shared/assets")

# Writing a rendered frame: EXR compressions, half, layouts; PNG filters and
# zlib levels (bench/results/output.md).
add_executable(tessera_bench_output bench_output.cpp)
target_link_libraries(tessera_bench_output PRIVATE tessera::tessera benchmark::benchmark
                      tessera_warnings)
target_compile_definitions(tessera_bench_output PRIVATE
  TESSERA_DEFAULT_SCENE="${PROJECT_SOURCE_DIR}/assets/default/room.gltf")

# The load benchmark's inputs: the many-light field written as glTF
# (bench/results/load.md), and the load benchmark itself.
add_executable(tessera_many_lights_gltf many_lights_gltf.cpp)
target_link_libraries(tessera_many_lights_gltf PRIVATE tessera::tessera tessera_warnings)
add_executable(tessera_bench_load bench_load.cpp)
target_link_libraries(tessera_bench_load PRIVATE tessera::tessera benchmark::benchmark
                      tessera_warnings)
