# Proves by trying that the build refuses an upward include (ctest runs it):
#  1. a file compiled with the core layer's include path cannot include a
#     gbuffer header ("No such file"), while it can include a core one;
#  2. the configure-time check refuses a lower-layer file that includes a
#     higher layer's public header, and a public header that includes a
#     private one; and passes the real tree.
# Arguments: -DCXX=compiler -DSRC=source tree -DBIN=scratch folder
#            -DCORE_INCLUDES=core's include path, '|'-separated
string(REPLACE "|" ";" includes "${CORE_INCLUDES}")
set(flags -std=c++20 -fsyntax-only)
foreach(dir IN LISTS includes)
  list(APPEND flags "-I${dir}")
endforeach()
file(REMOVE_RECURSE "${BIN}")
file(MAKE_DIRECTORY "${BIN}")

function(try_compile_source name text out_rc out_log)
  file(WRITE "${BIN}/${name}.cpp" "${text}")
  execute_process(COMMAND "${CXX}" ${flags} "${BIN}/${name}.cpp"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE log ERROR_VARIABLE log)
  set(${out_rc} ${rc} PARENT_SCOPE)
  set(${out_log} "${log}" PARENT_SCOPE)
endfunction()

try_compile_source(downward "#include \"core/simd.h\"\n#include <tessera/error.h>\n" rc log)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "core's include path cannot compile a core include:\n${log}")
endif()
try_compile_source(upward "#include \"gbuffer/gbuffer_pass.h\"\n" rc log)
if(rc EQUAL 0)
  message(FATAL_ERROR "a file on core's include path compiled an include of gbuffer/")
endif()
# GCC: "gbuffer/gbuffer_pass.h: No such file"; clang: "'gbuffer/gbuffer_pass.h' file not found".
if(NOT log MATCHES "gbuffer/gbuffer_pass.h(: No such file|' file not found)")
  message(FATAL_ERROR "the upward include failed for another reason:\n${log}")
endif()

# 2. The public-header rule, on the real tree and on two broken copies.
include("${SRC}/cmake/TesseraLayers.cmake")
function(check_tree root expect_ok expect_text)
  execute_process(COMMAND "${CMAKE_COMMAND}" -DROOT=${root} -DSRC=${SRC}
                          -P "${SRC}/tests/layering/check_tree.cmake"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE log ERROR_VARIABLE log)
  if(expect_ok AND NOT rc EQUAL 0)
    message(FATAL_ERROR "the layering check refused ${root}:\n${log}")
  endif()
  if(NOT expect_ok)
    if(rc EQUAL 0)
      message(FATAL_ERROR "the layering check passed ${root}, which breaks the rule")
    endif()
    if(NOT log MATCHES "${expect_text}")
      message(FATAL_ERROR "the layering check failed ${root} for another reason:\n${log}")
    endif()
  endif()
endfunction()

check_tree("${SRC}" TRUE "")
foreach(case upward private)
  set(tree "${BIN}/${case}")
  file(COPY "${SRC}/include" DESTINATION "${tree}")
  foreach(layer IN LISTS TESSERA_LAYERS)
    file(MAKE_DIRECTORY "${tree}/${layer}")
  endforeach()
  if(case STREQUAL "upward")
    file(WRITE "${tree}/gbuffer/bad.h" "#pragma once\n#include <tessera/renderer.h>\n")
    check_tree("${tree}" FALSE "gbuffer/bad.h \\(layer gbuffer\\) includes <tessera/renderer.h>")
  else()
    file(APPEND "${tree}/include/tessera/math.h" "#include \"core/simd.h\"\n")
    check_tree("${tree}" FALSE "a public header includes a private one")
  endif()
endforeach()
message(STATUS "layering holds: the upward includes were refused")
