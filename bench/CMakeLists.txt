add_executable(tessera_bench bench_frame.cpp)
target_link_libraries(tessera_bench PRIVATE tessera::tessera benchmark::benchmark TBB::tbb
                      tessera_warnings)
target_compile_definitions(tessera_bench PRIVATE TESSERA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The G-buffer pass alone on three loads (tiny, typical, overdraw).
add_executable(tessera_bench_gbuffer bench_gbuffer.cpp)
target_link_libraries(tessera_bench_gbuffer PRIVATE tessera::tessera benchmark::benchmark TBB::tbb
                      tessera_warnings)
