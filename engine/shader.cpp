#include "engine/shader.h"

#include "engine/log.h"

#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace lc {
namespace {

std::string read_file(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(cat("shader ", path.string(), ": cannot read (set LIGHTCAST_SHADER_DIR?)"));
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

std::string expand(const std::string& relative, std::vector<std::string>& stack) {
    for (const std::string& open : stack)
        if (open == relative) throw std::runtime_error(cat("shader ", relative, ": include cycle"));
    stack.push_back(relative);
    std::istringstream in(read_file(shader_dir() / relative));
    std::string out, line;
    int number = 0;
    while (std::getline(in, line)) {
        ++number;
        const auto first = line.find_first_not_of(" \t");
        if (first != std::string::npos && line.compare(first, 8, "#include") == 0) {
            const auto q1 = line.find('"'), q2 = line.rfind('"');
            if (q1 == std::string::npos || q2 <= q1)
                throw std::runtime_error(cat("shader ", relative, ":", number, ": malformed #include"));
            out += expand(line.substr(q1 + 1, q2 - q1 - 1), stack);
        } else {
            out += line;
            out += '\n';
        }
    }
    stack.pop_back();
    return out;
}

GLuint compile(const ShaderStage& stage, const std::vector<std::string>& defines) {
    std::string source = "#version 450 core\n";
    for (const std::string& d : defines) source += "#define " + d + "\n";
    source += "#line 1\n" + load_shader_source(stage.file);
    const GLuint shader = glCreateShader(stage.type);
    const char* text = source.c_str();
    glShaderSource(shader, 1, &text, nullptr);
    glCompileShader(shader);
    GLint ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        GLint len = 0;
        glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &len);
        std::string log(std::max(len, 1), '\0');
        glGetShaderInfoLog(shader, len, nullptr, log.data());
        glDeleteShader(shader);
        throw std::runtime_error(cat("shader ", stage.file, " does not compile:\n", log));
    }
    return shader;
}

}  // namespace

std::filesystem::path shader_dir() {
    if (const char* env = std::getenv("LIGHTCAST_SHADER_DIR"); env && *env) return env;
    return LIGHTCAST_SHADER_DIR;
}

std::string load_shader_source(const std::string& relative) {
    std::vector<std::string> stack;
    return expand(relative, stack);
}

Program::Program(const std::vector<ShaderStage>& stages, const std::vector<std::string>& defines)
    : program_(ProgramObject::create()) {
    std::vector<GLuint> shaders;
    std::string names;
    try {
        for (const ShaderStage& s : stages) {
            shaders.push_back(compile(s, defines));
            names += (names.empty() ? "" : " + ") + s.file;
        }
    } catch (...) {
        for (GLuint s : shaders) glDeleteShader(s);
        throw;
    }
    for (GLuint s : shaders) glAttachShader(program_.id(), s);
    glLinkProgram(program_.id());
    for (GLuint s : shaders) { glDetachShader(program_.id(), s); glDeleteShader(s); }
    GLint ok = 0;
    glGetProgramiv(program_.id(), GL_LINK_STATUS, &ok);
    if (!ok) {
        GLint len = 0;
        glGetProgramiv(program_.id(), GL_INFO_LOG_LENGTH, &len);
        std::string log(std::max(len, 1), '\0');
        glGetProgramInfoLog(program_.id(), len, nullptr, log.data());
        throw std::runtime_error(cat("program ", names, " does not link:\n", log));
    }
}

}  // namespace lc
