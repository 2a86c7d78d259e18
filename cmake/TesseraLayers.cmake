# Layers that the build enforces.
#
# Private headers are included by their folder ("gbuffer/bin.h"), and no
# target has the source root on its include path. Instead each layer gets an
# include root of its own in the build tree, layers/<name>/, holding one
# link, <name> -> the layer's source folder. A layer target puts its root on
# its PUBLIC include path, so it reaches itself and the layers it links
# (which are below it), and nothing else: `#include "lighting/cull.h"` in
# gbuffer/ fails with "No such file". tests/layering proves it by trying.
#
# The public headers in include/tessera/ are on every layer's path; which
# layer each belongs to is listed in TESSERA_PUBLIC_HEADER_LAYER, and
# tessera_check_public_includes() refuses, at configure time, a layer file
# that includes the public header of a layer above it.

# Bottom to top.
set(TESSERA_LAYERS core scene gbuffer lighting render output)

# tessera_layer(NAME [DEPENDS lower...]) in NAME's own CMakeLists.txt.
function(tessera_layer name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "DEPENDS")
  set(root "${PROJECT_BINARY_DIR}/layers/${name}")
  file(MAKE_DIRECTORY "${root}")
  if(NOT EXISTS "${root}/${name}")
    file(CREATE_LINK "${PROJECT_SOURCE_DIR}/${name}" "${root}/${name}" SYMBOLIC)
  endif()
  add_library(tessera_${name} STATIC)
  set_target_properties(tessera_${name} PROPERTIES CXX_EXTENSIONS OFF
                        POSITION_INDEPENDENT_CODE ON EXPORT_NAME ${name})
  target_include_directories(tessera_${name} PUBLIC $<BUILD_INTERFACE:${root}>)
  set(deps)
  foreach(dep IN LISTS arg_DEPENDS)
    list(APPEND deps tessera_${dep})
  endforeach()
  target_link_libraries(tessera_${name}
    PUBLIC tessera_api ${deps} $<BUILD_INTERFACE:tessera_sanitize>
    PRIVATE $<BUILD_INTERFACE:tessera_warnings>)
endfunction()

# Which layer each public header belongs to (tessera.h, the umbrella, is the
# top's).
set(TESSERA_PUBLIC_HEADER_LAYER
  error=core math=core plane=core image=core
  camera=scene light=scene material=scene texture=scene scene=scene frame_camera=scene
  gltf=scene animation=scene
  gbuffer=gbuffer
  shading=lighting
  renderer=render progress=render stats=render
  output=output image_output=output
  tessera=app)

function(tessera_layer_rank layer out)
  list(FIND TESSERA_LAYERS ${layer} rank)
  if(rank EQUAL -1)
    list(LENGTH TESSERA_LAYERS rank)  # app: above every layer
  endif()
  set(${out} ${rank} PARENT_SCOPE)
endfunction()

# tessera_check_public_includes([ROOT dir]): ROOT defaults to the source
# tree; tests/layering runs it on a tree made to break the rule.
function(tessera_check_public_includes)
  cmake_parse_arguments(PARSE_ARGV 0 arg "" "ROOT" "")
  set(root "${PROJECT_SOURCE_DIR}")
  if(arg_ROOT)
    set(root "${arg_ROOT}")
  endif()
  set(problems)
  set(public_dir "${root}/include/tessera")
  # Each layer's files, and each public header (ranked as its layer).
  set(checks)
  foreach(layer IN LISTS TESSERA_LAYERS)
    file(GLOB files "${root}/${layer}/*.h" "${root}/${layer}/*.cpp" "${root}/${layer}/*.inc")
    foreach(f IN LISTS files)
      list(APPEND checks "${layer}|${f}")
    endforeach()
  endforeach()
  foreach(entry IN LISTS TESSERA_PUBLIC_HEADER_LAYER)
    string(REPLACE "=" ";" pair "${entry}")
    list(GET pair 0 header)
    list(GET pair 1 layer)
    list(APPEND checks "${layer}|${public_dir}/${header}.h")
    set(layer_of_${header} ${layer})
  endforeach()
  foreach(check IN LISTS checks)
    string(REPLACE "|" ";" pair "${check}")
    list(GET pair 0 layer)
    list(GET pair 1 file)
    if(NOT EXISTS "${file}")
      list(APPEND problems "${file}: listed in TESSERA_PUBLIC_HEADER_LAYER but missing")
      continue()
    endif()
    tessera_layer_rank(${layer} rank)
    if(file MATCHES "/include/tessera/")
      # A public header includes public headers only: it is installed alone.
      file(STRINGS "${file}" private_lines REGEX "^[ \t]*#[ \t]*include[ \t]*\"")
      if(private_lines)
        list(APPEND problems "${file}: a public header includes a private one: ${private_lines}")
      endif()
    endif()
    file(STRINGS "${file}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*<tessera/")
    foreach(line IN LISTS lines)
      string(REGEX REPLACE ".*<tessera/([a-z_]+)\\.h>.*" "\\1" header "${line}")
      if(NOT DEFINED layer_of_${header})
        list(APPEND problems "${file}: includes <tessera/${header}.h>, which is not a public header")
        continue()
      endif()
      tessera_layer_rank(${layer_of_${header}} included_rank)
      if(included_rank GREATER rank)
        list(APPEND problems
             "${file} (layer ${layer}) includes <tessera/${header}.h> of the higher layer ${layer_of_${header}}")
      endif()
    endforeach()
  endforeach()
  if(problems)
    list(JOIN problems "\n  " text)
    message(FATAL_ERROR "Layering: a lower layer includes a higher one:\n  ${text}")
  endif()
endfunction()
