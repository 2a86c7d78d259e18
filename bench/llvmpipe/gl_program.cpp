#include "gl_program.h"

#include <cstdio>
#include <string>

namespace tessera::llvmpipe {
namespace {

std::string shaderLog(GLuint shader) {
  GLint n = 0;
  glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &n);
  std::string log(size_t(n > 0 ? n : 0), '\0');
  if (n > 0) glGetShaderInfoLog(shader, n, nullptr, log.data());
  return log;
}

Expected<GLuint> compile(GLenum stage, const char* source, const std::string& what) {
  const GLuint shader = glCreateShader(stage);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    const std::string log = shaderLog(shader);
    glDeleteShader(shader);
    return makeError(ErrorKind::Resource, what + ": compile failed: " + log);
  }
  return shader;
}

}  // namespace

Expected<GLuint> linkProgram(const char* vertex_source, const char* fragment_source,
                             const char* name) {
  Expected<GLuint> vs = compile(GL_VERTEX_SHADER, vertex_source, std::string(name) + " vertex shader");
  if (!vs) return vs.error();
  Expected<GLuint> fs = compile(GL_FRAGMENT_SHADER, fragment_source, std::string(name) + " fragment shader");
  if (!fs) {
    glDeleteShader(*vs);
    return fs.error();
  }
  const GLuint program = glCreateProgram();
  glAttachShader(program, *vs);
  glAttachShader(program, *fs);
  glLinkProgram(program);
  glDeleteShader(*vs);
  glDeleteShader(*fs);
  GLint ok = GL_FALSE;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint n = 0;
    glGetProgramiv(program, GL_INFO_LOG_LENGTH, &n);
    std::string log(size_t(n > 0 ? n : 0), '\0');
    if (n > 0) glGetProgramInfoLog(program, n, nullptr, log.data());
    glDeleteProgram(program);
    return makeError(ErrorKind::Resource, std::string(name) + " program: link failed: " + log);
  }
  return program;
}

Status glStatus(const char* where) {
  const GLenum e = glGetError();
  if (e == GL_NO_ERROR) return {};
  while (glGetError() != GL_NO_ERROR) {
  }
  char code[16];
  std::snprintf(code, sizeof code, "0x%04x", unsigned(e));
  return makeError(ErrorKind::Resource, std::string("OpenGL: ") + where + ": error " + code);
}

}  // namespace tessera::llvmpipe
