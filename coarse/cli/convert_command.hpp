#pragma once
#include <CLI/CLI.hpp>

namespace mm::coarse {
// `micromacro convert INPUT --out trajectory.h5`: LAMMPS/LIGGGHTS/MercuryDPM dumps -> H5MD.
void add_convert_command(CLI::App& app);
}
