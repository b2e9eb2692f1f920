// The subcommands of the lightcast CLI. Each parses its own flags, so each
// has its own --help.
#pragma once

namespace lc {

int run_render(int argc, char** argv);   // argv[0] is the subcommand name
int run_atlas(int argc, char** argv);
int run_bake(int argc, char** argv);

}  // namespace lc
