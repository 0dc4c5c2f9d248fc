#pragma once
// Registers the analysis/ subcommands of the micromacro program.
#include <CLI/CLI.hpp>

namespace mm::analysis {
void add_commands(CLI::App& app);
}
