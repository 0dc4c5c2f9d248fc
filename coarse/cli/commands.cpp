#include "coarse/cli/commands.hpp"

namespace mm::coarse {

void add_commands(CLI::App& /*app*/) {
  // One line per subcommand of coarse/ (convert, cg, voronoi), each defined in its own file.
}

}  // namespace mm::coarse
