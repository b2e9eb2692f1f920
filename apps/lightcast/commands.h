// The subcommands of the lightcast CLI. Each parses its own flags, so each
// has its own --help.
#pragma once

#include "apps/common/cli_args.h"
#include "apps/common/session.h"

namespace lc {

int run_render(int argc, char** argv);   // argv[0] is the subcommand name
int run_atlas(int argc, char** argv);
int run_bake(int argc, char** argv);
int run_session_command(int argc, char** argv);
int run_bench(int argc, char** argv);
int run_serve(int argc, char** argv);
int run_compare(int argc, char** argv);

// Flags shared by `session` and `bench vrlm`.
void add_session_options(ArgParser& args);
SessionOptions session_options_from_args(const ArgParser& args);

}  // namespace lc
