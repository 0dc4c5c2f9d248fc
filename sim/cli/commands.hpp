#pragma once
// Registers the sim/ subcommands of the micromacro program.
#include <CLI/CLI.hpp>

namespace mm::sim {
void add_commands(CLI::App& app);
}
