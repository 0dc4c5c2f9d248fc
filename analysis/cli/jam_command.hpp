#pragma once
#include <CLI/CLI.hpp>

namespace mm::analysis {
// `micromacro jam`: jamming density phi_J from a CSV of named columns, every estimator -> JSON.
void add_jam_command(CLI::App& app);
}
