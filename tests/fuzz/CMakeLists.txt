# libFuzzer targets (clang only): configure with -DTESSERA_FUZZ=ON and
# -DTESSERA_SANITIZE=address,undefined; .ci/fuzz runs them.
#
# tinygltf's parser is compiled into the loader targets here, instrumented,
# from the header's own implementation, so libFuzzer sees its coverage and
# ASan its memory accesses; the definitions in the executable take
# precedence over libtinygltf.so's.
add_library(tessera_fuzz_tinygltf OBJECT tinygltf_impl.cpp)
target_link_libraries(tessera_fuzz_tinygltf PRIVATE TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json
                      tessera_sanitize)

foreach(target fuzz_load_gltf fuzz_load_glb fuzz_render fuzz_fast_vs_generic)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE tessera::tessera tessera_warnings)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_sources(fuzz_load_gltf PRIVATE $<TARGET_OBJECTS:tessera_fuzz_tinygltf>)
target_sources(fuzz_load_glb PRIVATE $<TARGET_OBJECTS:tessera_fuzz_tinygltf>)
# The differential target calls the loader's private entry point with its
# way of reading nodes chosen (scene/gltf_load_path.h) and compares Scenes
# as the fast-path tests do (tests/scene_equality.h).
target_sources(fuzz_fast_vs_generic PRIVATE $<TARGET_OBJECTS:tessera_fuzz_tinygltf>)
target_link_libraries(fuzz_fast_vs_generic PRIVATE tessera_scene)
target_include_directories(fuzz_fast_vs_generic PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/..")
