#pragma once
#include <CLI/CLI.hpp>

namespace mm::coarse {
// `micromacro cg`: continuum fields of a trajectory (fields.h5 + fields.xdmf, CSV profiles).
void add_cg_command(CLI::App& app);
}
