# The tessera Python module (pybind11 + NumPy), built against Debian's
# /usr/bin/python3: on these machines a pyenv python3 may come first on PATH,
# but Debian's NumPy, pybind11 and pytest belong to /usr/bin/python3.
# Another interpreter: -DPython3_EXECUTABLE=/path/to/python3 (it needs NumPy,
# pybind11 and, for the tests, pytest).
#
#   build:    cmake --build build --target tessera_python
#   use:      PYTHONPATH=build/python /usr/bin/python3 -c "import tessera"
#   install:  cmake --install build  (into TESSERA_PYTHON_INSTALL_DIR below)
#   tests:    ctest --test-dir build -R Python
#
# Skipped, with a message, when pybind11 or NumPy is missing, and in
# sanitizer and fuzzing builds (an instrumented module cannot be loaded into
# an uninstrumented interpreter).
if(TESSERA_SANITIZE OR TESSERA_FUZZ)
  message(STATUS "Python module: skipped in sanitizer and fuzzing builds")
  return()
endif()

if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the tessera module is built for")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy)
if(NOT Python3_FOUND OR NOT Python3_NumPy_FOUND)
  message(STATUS "Python module: skipped (no Python 3 with development headers and NumPy; "
                 "apt-get install python3-dev python3-numpy)")
  return()
endif()
# With Python3 found first, pybind11 builds for that same interpreter (its
# FindPython mode): the module's suffix and headers are /usr/bin/python3's.
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "Python module: skipped (no pybind11; apt-get install pybind11-dev)")
  return()
endif()
message(STATUS "Python module: for ${Python3_EXECUTABLE} (Python ${Python3_VERSION}, "
               "NumPy ${Python3_NumPy_VERSION}, pybind11 ${pybind11_VERSION})")

# NO_EXTRAS: no LTO (a serial link of minutes on two cores) and no strip.
pybind11_add_module(tessera_python MODULE NO_EXTRAS
  tessera_module.cpp
  scene_bindings.cpp
  render_bindings.cpp)
# The module is "tessera" (import tessera), in build/python/ so that
# PYTHONPATH=build/python imports it from the build tree.
set_target_properties(tessera_python PROPERTIES
  OUTPUT_NAME tessera
  LIBRARY_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}"
  CXX_VISIBILITY_PRESET hidden)
# The public API only, as any user of the library: tessera::tessera.
target_link_libraries(tessera_python PRIVATE tessera::tessera TBB::tbb tessera_warnings)

# Installed into the interpreter's site-packages under the install prefix:
# with the default prefix /usr/local that is /usr/local/lib/python3.X/dist-packages,
# which Debian's /usr/bin/python3 searches.
execute_process(
  COMMAND "${Python3_EXECUTABLE}" -c "import sysconfig; print(sysconfig.get_path('platlib'))"
  OUTPUT_VARIABLE platlib OUTPUT_STRIP_TRAILING_WHITESPACE)
file(RELATIVE_PATH platlib_rel "${CMAKE_INSTALL_PREFIX}" "${platlib}")
if(platlib_rel MATCHES "^\\.\\.")  # the interpreter's site-packages is outside the prefix
  set(platlib_rel "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages")
endif()
set(TESSERA_PYTHON_INSTALL_DIR "${platlib_rel}" CACHE STRING
    "Where cmake --install puts the tessera module (relative: under the install prefix)")
if(TESSERA_INSTALL)
  install(TARGETS tessera_python LIBRARY DESTINATION "${TESSERA_PYTHON_INSTALL_DIR}")
endif()

# Test helper (never installed): reads an EXR's channels into NumPy arrays
# with OpenEXR itself, so the tests compare the CLI's file to the arrays.
pybind11_add_module(tessera_test_exr MODULE NO_EXTRAS tests/exr_reader.cpp)
set_target_properties(tessera_test_exr PROPERTIES
  OUTPUT_NAME _tessera_test_exr
  LIBRARY_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
target_link_libraries(tessera_test_exr PRIVATE OpenEXR::OpenEXR)

if(TESSERA_BUILD_TESTS)
  execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import pytest"
                  RESULT_VARIABLE no_pytest OUTPUT_QUIET ERROR_QUIET)
  if(no_pytest)
    message(STATUS "Python tests: skipped (no pytest for ${Python3_EXECUTABLE}; apt-get install python3-pytest)")
  else()
    set(test_env
      "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}"
      "TESSERA_CLI=$<$<TARGET_EXISTS:tessera_cli>:$<TARGET_FILE:tessera_cli>>"
      "TESSERA_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
      "PYTHONDONTWRITEBYTECODE=1")
    # One ctest test per test file; run_pytest.py fails a file that collects no
    # test (pytest's exit 5) instead of passing it.
    file(GLOB test_files CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py")
    foreach(test_file IN LISTS test_files)
      get_filename_component(stem "${test_file}" NAME_WE)
      add_test(NAME Python.${stem}
               COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/tests/run_pytest.py"
                       "${test_file}"
               WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
      set_tests_properties(Python.${stem} PROPERTIES ENVIRONMENT "${test_env}" TIMEOUT 300)
    endforeach()
  endif()
endif()
