# Installs the built tree into a scratch prefix, then configures, builds and
# runs tests/package against it: find_package(tessera) must work.
set(prefix "${BIN}/package-test/prefix")
set(consumer "${BIN}/package-test/consumer")
file(REMOVE_RECURSE "${BIN}/package-test")
foreach(step
    "${CMAKE_COMMAND};--install;${BIN};--prefix;${prefix}"
    "${CMAKE_COMMAND};-S;${SRC}/tests/package;-B;${consumer};-DCMAKE_PREFIX_PATH=${prefix};-DCMAKE_BUILD_TYPE=Release"
    "${CMAKE_COMMAND};--build;${consumer}"
    "${consumer}/consumer")
  execute_process(COMMAND ${step} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "step failed (${rc}): ${step}\n${out}")
  endif()
endforeach()
