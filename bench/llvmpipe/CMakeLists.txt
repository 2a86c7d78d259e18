# tessera_llvmpipe: the same deferred frame rendered by Mesa's llvmpipe
# through OpenGL 4.5 core on EGL's surfaceless platform (bench/results/llvmpipe.md).
# Built only where EGL and libOpenGL are found (Debian: libegl-dev,
# libgl-dev; the driver: libegl-mesa0, libgl1-mesa-dri).
find_package(OpenGL COMPONENTS EGL OpenGL)
if(NOT OpenGL_EGL_FOUND OR NOT OpenGL_OpenGL_FOUND)
  message(STATUS "tessera_llvmpipe: EGL or OpenGL not found, the llvmpipe yardstick is not built")
  return()
endif()

add_executable(tessera_llvmpipe main.cpp gl_context.cpp gl_program.cpp gpu_lights.cpp
               gpu_scene.cpp gbuffer_targets.cpp deferred_passes.cpp)
# glcorearb.h declares the entry points only with GL_GLEXT_PROTOTYPES;
# libOpenGL (glvnd) exports every one of them.
target_compile_definitions(tessera_llvmpipe PRIVATE GL_GLEXT_PROTOTYPES)
target_link_libraries(tessera_llvmpipe PRIVATE tessera::tessera OpenGL::EGL OpenGL::OpenGL
                      tessera_warnings)

# How far two beauty EXRs are apart (Tessera's against llvmpipe's).
add_executable(tessera_exr_diff exr_diff.cpp)
target_link_libraries(tessera_exr_diff PRIVATE tessera::tessera tessera_warnings)
