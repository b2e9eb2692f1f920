#include "apps/common/page_runner.h"

#include "engine/log.h"

#include <spawn.h>
#include <stdexcept>
#include <sys/wait.h>

extern char** environ;

namespace lc {

int run_while_serving(RenderServer& server, const std::vector<std::string>& argv,
                      const std::function<void()>& after_frame) {
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    pid_t pid = 0;
    if (posix_spawnp(&pid, args[0], nullptr, nullptr, args.data(), environ) != 0)
        throw std::runtime_error(cat("cannot run ", argv[0], " (Node.js, chromium and tests/web/node_modules come with ./scripts/deps)"));
    std::uint64_t seen = server.frames_encoded();
    for (;;) {
        int status = 0;
        if (waitpid(pid, &status, WNOHANG) == pid)
            return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
        server.step(5);
        if (server.frames_encoded() != seen) {
            seen = server.frames_encoded();
            if (after_frame) after_frame();
        }
    }
}

std::string page_url(const RenderServer& server, const std::string& query, const std::string& path) {
    return cat("http://127.0.0.1:", server.port(), "/", path, query.empty() ? "" : "?", query);
}

}  // namespace lc
