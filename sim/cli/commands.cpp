#include "sim/cli/commands.hpp"

#include "sim/cli/contact_curve_command.hpp"
#include "sim/cli/run_command.hpp"

namespace mm::sim {

void add_commands(CLI::App& app) {
  add_contact_curve_command(app);
  add_run_command(app);
}

}  // namespace mm::sim
