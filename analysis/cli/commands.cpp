#include "analysis/cli/commands.hpp"

#include "analysis/cli/curves_command.hpp"
#include "analysis/cli/jam_command.hpp"
#include "analysis/cli/plot_command.hpp"

namespace mm::analysis {

void add_commands(CLI::App& app) {
  // One line per subcommand of analysis/ (jam, curves, plot), each defined in its own file.
  add_jam_command(app);
  add_curves_command(app);
  add_plot_command(app);
}

}  // namespace mm::analysis
