include(GoogleTest)

add_executable(tessera_tests
  test_animation.cpp
  test_animation_gltf.cpp
  test_assemble.cpp
  test_bad_input.cpp
  test_cli.cpp
  test_clip.cpp
  test_denormals.cpp
  test_display_transform.cpp
  test_exr_cli.cpp
  test_exr_output.cpp
  test_frames.cpp
  test_default_scene.cpp
  test_gbuffer_fresh.cpp
  test_gbuffer_materials.cpp
  test_gltf_fast_path.cpp
  test_gltf_loader.cpp
  test_json_reader.cpp
  test_image_output.cpp
  test_large_buffers.cpp
  test_light_count_output.cpp
  test_light_culling.cpp
  test_light_terms.cpp
  test_png_encoder.cpp
  test_pending_files.cpp
  test_lighting_bands.cpp
  test_memory_budget_cli.cpp
  test_raster_conformance.cpp
  test_raster_coverage.cpp
  test_raster_kernels.cpp
  test_render_closed_form.cpp
  test_renderer.cpp
  test_resolve_gouraud.cpp
  test_sample_models.cpp
  test_shade_tile.cpp
  test_shading_variants.cpp
  test_signals.cpp
  test_textures.cpp
  test_texture_sampling_simd.cpp
  test_tile_bounds.cpp
  test_tile_gather.cpp
  test_toon_kernel.cpp
  test_tonemap.cpp
  test_reference_determinism.cpp
  test_reference_frames.cpp
  reference/camera_rays.cpp
  reference/compare.cpp
  reference/intersect.cpp
  reference/lighting.cpp
  reference/materials.cpp
  reference/reference_renderer.cpp
  reference/scenes.cpp
  reference/screen_bins.cpp
  reference/textures.cpp
  reference/variants.cpp
  reference/world_triangles.cpp
)
target_link_libraries(tessera_tests PRIVATE tessera::tessera tessera_core tessera_scene tessera_gbuffer tessera_lighting tessera_render tessera_output
                      GTest::gtest GTest::gtest_main
                      OpenEXR::OpenEXR PNG::PNG nlohmann_json::nlohmann_json tessera_warnings)
target_compile_definitions(tessera_tests PRIVATE
  TESSERA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TESSERA_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
  $<$<TARGET_EXISTS:tessera_cli>:TESSERA_CLI_PATH="$<TARGET_FILE:tessera_cli>">
  TESSERA_VERSION_FOR_TESTS="${PROJECT_VERSION}")
# The frame-sequence options as parsed (issue 14), where the CLI is built.
if(TARGET tessera_cli_options)
  target_sources(tessera_tests PRIVATE test_frames_spec.cpp)
  target_link_libraries(tessera_tests PRIVATE tessera_cli_options)
endif()
# The CLI tests run the tool itself.
if(TARGET tessera_cli)
  add_dependencies(tessera_tests tessera_cli)
endif()
# The SIMD texture sampler's own entry point exists where the resolve kernel is built.
if(TESSERA_SIMD AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set_property(SOURCE test_texture_sampling_simd.cpp APPEND PROPERTY
               COMPILE_DEFINITIONS "TESSERA_TEST_HAVE_RESOLVE_AVX512=1")
  # The display transform kernel's colours, before quantization.
  set_property(SOURCE test_display_transform.cpp APPEND PROPERTY
               COMPILE_DEFINITIONS "TESSERA_TEST_HAVE_DISPLAY_AVX512=1")
endif()
gtest_discover_tests(tessera_tests DISCOVERY_TIMEOUT 60)

if(TESSERA_INSTALL)
  add_test(NAME Package.FindPackageTesseraBuildsAndRendersAConsumer
           COMMAND ${CMAKE_COMMAND} -DBIN=${PROJECT_BINARY_DIR} -DSRC=${PROJECT_SOURCE_DIR}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/package/check.cmake)
  set_tests_properties(Package.FindPackageTesseraBuildsAndRendersAConsumer PROPERTIES TIMEOUT 300)
endif()

# The layering, proved by trying an upward include (tests/layering/check.cmake).
add_test(NAME Layers.UpwardIncludesDoNotCompile
         COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER} -DSRC=${PROJECT_SOURCE_DIR}
                 -DBIN=${PROJECT_BINARY_DIR}/layering-test
                 "-DCORE_INCLUDES=$<JOIN:$<TARGET_PROPERTY:tessera_core,INTERFACE_INCLUDE_DIRECTORIES>,|>"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/layering/check.cmake)
