// GLSL programs built from the files in shaders/ (one file per pass stage).
// Sources carry no #version line: the loader adds it, expands
// `#include "common/..."` lines, and inserts the caller's #defines, so the
// same common/ files can also be adapted to GLSL ES for the web page.
#pragma once

#include "engine/gl_objects.h"

#include <glm/glm.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace lc {

// The shaders/ folder: $LIGHTCAST_SHADER_DIR, else the source tree's.
std::filesystem::path shader_dir();

// Reads `relative` (under shader_dir()) with its includes expanded; throws
// std::runtime_error naming the file on a missing file or include cycle.
std::string load_shader_source(const std::string& relative);

struct ShaderStage {
    GLenum type;           // GL_VERTEX_SHADER, GL_FRAGMENT_SHADER, GL_COMPUTE_SHADER...
    std::string file;      // relative to shader_dir()
};

class Program {
public:
    Program() = default;
    // Compiles and links; throws std::runtime_error with the file name and
    // the GL info log on failure.
    Program(const std::vector<ShaderStage>& stages, const std::vector<std::string>& defines = {});

    GLuint id() const { return program_.id(); }
    void use() const { glUseProgram(program_.id()); }
    GLint location(const char* name) const { return glGetUniformLocation(program_.id(), name); }

    void set(const char* name, int v) const { glProgramUniform1i(id(), location(name), v); }
    void set(const char* name, float v) const { glProgramUniform1f(id(), location(name), v); }
    void set(const char* name, const glm::vec2& v) const { glProgramUniform2fv(id(), location(name), 1, &v[0]); }
    void set(const char* name, const glm::vec3& v) const { glProgramUniform3fv(id(), location(name), 1, &v[0]); }
    void set(const char* name, const glm::vec4& v) const { glProgramUniform4fv(id(), location(name), 1, &v[0]); }
    void set(const char* name, const glm::mat4& m) const { glProgramUniformMatrix4fv(id(), location(name), 1, GL_FALSE, &m[0][0]); }

private:
    ProgramObject program_;
};

}  // namespace lc
