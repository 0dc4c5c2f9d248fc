// micromacro: the one user-facing program. Each part (sim, coarse, analysis) registers its own
// subcommands; this file only parses and reports errors.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "analysis/cli/commands.hpp"
#include "coarse/cli/commands.hpp"
#include "sim/cli/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"micromacro: DEM of dense cohesive powders, coarse-graining and jamming analysis"};
  app.require_subcommand(1);
  mm::sim::add_commands(app);
  mm::coarse::add_commands(app);
  mm::analysis::add_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "micromacro: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
