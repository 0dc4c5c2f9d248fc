#include "analysis/cli/commands.hpp"

#include "analysis/cli/jam_command.hpp"

namespace mm::analysis {

void add_commands(CLI::App& app) {
  // One line per subcommand of analysis/ (jam, curves, plot), each defined in its own file.
  add_jam_command(app);
}

}  // namespace mm::analysis
