// GLSL programs: compile and link, with the driver's log in the error.
#pragma once

#include <GL/glcorearb.h>

#include <tessera/error.h>

namespace tessera::llvmpipe {

// A linked program of a vertex and a fragment shader; the error names the
// stage and carries the compiler's log.
Expected<GLuint> linkProgram(const char* vertex_source, const char* fragment_source,
                             const char* name);

// The first GL error since the last call, as an error naming `where`.
Status glStatus(const char* where);

}  // namespace tessera::llvmpipe
