#include "coarse/cli/commands.hpp"

#include "coarse/cli/cg_command.hpp"
#include "coarse/cli/convert_command.hpp"
#include "coarse/cli/voronoi_command.hpp"

namespace mm::coarse {

void add_commands(CLI::App& app) {
  // One line per subcommand of coarse/ (convert, cg, voronoi), each defined in its own file.
  add_convert_command(app);
  add_cg_command(app);
  add_voronoi_command(app);
}

}  // namespace mm::coarse
