#pragma once
#include <CLI/CLI.hpp>

namespace mm::coarse {
// `micromacro voronoi INPUT --out cells.csv`: per-particle power (radical Voronoi) cells.
void add_voronoi_command(CLI::App& app);
}
