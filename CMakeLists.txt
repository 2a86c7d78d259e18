cmake_minimum_required(VERSION 3.22)
project(tessera VERSION 0.1.0 LANGUAGES CXX)

# Options default on only when Tessera is the top-level project (fmt's habit),
# so a parent project that adds it as a subdirectory gets just the library.
string(COMPARE EQUAL "${CMAKE_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}" TESSERA_TOP_LEVEL)
option(TESSERA_BUILD_APP "Build the tessera command-line tool" ${TESSERA_TOP_LEVEL})
option(TESSERA_BUILD_TESTS "Build the unit tests" ${TESSERA_TOP_LEVEL})
option(TESSERA_BUILD_BENCH "Build the Google Benchmark programs" ${TESSERA_TOP_LEVEL})
option(TESSERA_BUILD_PYTHON "Build the tessera Python module (skipped when pybind11 or NumPy is missing)" ${TESSERA_TOP_LEVEL})
option(TESSERA_INSTALL "Generate the install target" ${TESSERA_TOP_LEVEL})
# Robustness builds (.ci/run uses them in their own build folders):
#   TESSERA_SANITIZE  -fsanitize= list for every Tessera target and what
#                     links it in the tree, e.g. address,undefined or thread
#   TESSERA_FUZZ      the libFuzzer targets in tests/fuzz (clang only); adds
#                     coverage instrumentation to the library
set(TESSERA_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined or thread")
option(TESSERA_FUZZ "Build the libFuzzer targets (clang)" OFF)
option(TESSERA_SIMD "Build the AVX2 and AVX-512 kernels (chosen at run time; the scalar kernel is always built)" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(glm CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
find_package(TinyGLTF CONFIG REQUIRED)
find_package(PNG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(Threads REQUIRED)

# Warnings travel as an INTERFACE target, never as directory-wide flags.
add_library(tessera_warnings INTERFACE)
target_compile_options(tessera_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wno-missing-field-initializers>)

# Before the first use of CMAKE_INSTALL_INCLUDEDIR (the include paths below).
include(GNUInstallDirs)

# The public API: include/tessera/, the only headers installed. Every layer
# sees it; users see nothing else.
add_library(tessera_api INTERFACE)
target_include_directories(tessera_api INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(tessera_api INTERFACE cxx_std_20)
target_link_libraries(tessera_api INTERFACE glm::glm)
set_target_properties(tessera_api PROPERTIES EXPORT_NAME api)

# Sanitizer and fuzzer flags travel as an INTERFACE target, PUBLIC in the
# build tree only, so tests, the CLI and the fuzzers are built alike.
add_library(tessera_sanitize INTERFACE)
if(TESSERA_SANITIZE)
  target_compile_options(tessera_sanitize INTERFACE -fsanitize=${TESSERA_SANITIZE}
                         -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(tessera_sanitize INTERFACE -fsanitize=${TESSERA_SANITIZE})
endif()
if(TESSERA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TESSERA_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  target_compile_options(tessera_sanitize INTERFACE -fsanitize=fuzzer-no-link)
endif()

# The layers, bottom to top; each is a static library (cmake/TesseraLayers.cmake)
# that sees only its own folder, the folders of the layers below it and the
# public headers, so an upward #include does not compile.
include(cmake/TesseraLayers.cmake)
add_subdirectory(core)
add_subdirectory(scene)
add_subdirectory(gbuffer)
add_subdirectory(lighting)
add_subdirectory(render)
add_subdirectory(output)
tessera_check_public_includes()

# tessera::tessera: the whole library, what a user links.
add_library(tessera INTERFACE)
add_library(tessera::tessera ALIAS tessera)
target_link_libraries(tessera INTERFACE tessera_output tessera_render)

if(TESSERA_BUILD_APP)
  add_subdirectory(app)
endif()

if(TESSERA_BUILD_TESTS)
  enable_testing()
  find_package(GTest CONFIG REQUIRED)
  add_subdirectory(tests)
endif()

if(TESSERA_BUILD_BENCH)
  find_package(benchmark CONFIG REQUIRED)
  add_subdirectory(bench)
endif()

if(TESSERA_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(TESSERA_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(TESSERA_INSTALL)
  include(CMakePackageConfigHelpers)
  install(DIRECTORY include/tessera DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  set(layer_targets)
  foreach(layer IN LISTS TESSERA_LAYERS)
    list(APPEND layer_targets tessera_${layer})
  endforeach()
  install(TARGETS tessera tessera_api ${layer_targets}
          EXPORT tesseraTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT tesseraTargets NAMESPACE tessera::
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tessera)
  configure_package_config_file(cmake/tesseraConfig.cmake.in
    ${PROJECT_BINARY_DIR}/tesseraConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tessera)
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/tesseraConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/tesseraConfig.cmake
                ${PROJECT_BINARY_DIR}/tesseraConfigVersion.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tessera)
endif()
