#include "analysis/cli/commands.hpp"

namespace mm::analysis {

void add_commands(CLI::App& /*app*/) {
  // One line per subcommand of analysis/ (jam, curves, plot), each defined in its own file.
}

}  // namespace mm::analysis
