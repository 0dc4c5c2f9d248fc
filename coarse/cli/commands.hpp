#pragma once
// Registers the coarse/ subcommands of the micromacro program.
#include <CLI/CLI.hpp>

namespace mm::coarse {
void add_commands(CLI::App& app);
}
