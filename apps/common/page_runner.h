// Runs a headless-browser script (tests/web/*.mjs, Node.js + playwright-core)
// as a child process while this process keeps serving the page: the render
// server and the browser share one machine and one GL context here, so the
// server must be stepped until the child exits.
#pragma once

#include "apps/common/render_server.h"

#include <functional>
#include <string>
#include <vector>

namespace lc {

// Spawns argv (argv[0] looked up in PATH), calls server.step() until it
// exits, and calls `after_frame` whenever a frame went out. Returns the
// child's exit status (128 + signal when it was killed). Throws when it
// cannot be started, naming what to install.
int run_while_serving(RenderServer& server, const std::vector<std::string>& argv,
                      const std::function<void()>& after_frame = {});

// The page URL on this server with the given query (without '?').
// `path` under the server's root, e.g. "examples/three/" (empty: the lightcast page).
std::string page_url(const RenderServer& server, const std::string& query, const std::string& path = "");

}  // namespace lc
