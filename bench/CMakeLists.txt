# The G-buffer pass alone on three loads (tiny, typical, overdraw).
add_executable(tessera_bench_gbuffer bench_gbuffer.cpp)
target_link_libraries(tessera_bench_gbuffer PRIVATE tessera::tessera tessera_lighting benchmark::benchmark TBB::tbb
                      tessera_warnings)

# The many-light benchmark and the FMA peak it reports efficiency against;
# the peak kernels get their instruction-set flags on their own files only.
add_executable(tessera_bench_lighting bench_lighting.cpp fma_peak.cpp)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_sources(tessera_bench_lighting PRIVATE fma_peak_avx2.cpp fma_peak_avx512.cpp)
  set_source_files_properties(fma_peak_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  set_source_files_properties(fma_peak_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-mfma")
endif()

target_link_libraries(tessera_bench_lighting PRIVATE tessera::tessera tessera_lighting benchmark::benchmark TBB::tbb
                      tessera_warnings)
