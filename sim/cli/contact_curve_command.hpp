#pragma once
#include <CLI/CLI.hpp>

namespace mm::sim {
// `micromacro contact-curve`: hysteretic force along an overlap history, CSV + PNG (Fig. 1).
void add_contact_curve_command(CLI::App& app);
}
