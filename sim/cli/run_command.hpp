#pragma once
#include <CLI/CLI.hpp>

namespace mm::sim {
// `micromacro run SCENE.toml --out DIR`: runs a scene's protocol.
void add_run_command(CLI::App& app);
}
