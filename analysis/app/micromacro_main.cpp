// micromacro: the one user-facing program. Each part (sim, coarse, analysis) registers its own
// subcommands; this file only parses and reports errors.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <hdf5.h>

#include "analysis/cli/commands.hpp"
#include "coarse/cli/commands.hpp"
#include "sim/cli/commands.hpp"

int main(int argc, char** argv) {
  // Every HDF5 failure becomes an exception that names the file, with HDF5's innermost message
  // (coarse/io/hdf5_handles.hpp); HDF5's own print of each failing call's stack, on by default,
  // wrote ~9000 lines to stderr when a disk filled up.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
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
    // Without exit handlers: every output was closed (or failed to close) as the error unwound,
    // and HDF5's handler then retries a file whose close failed (a full disk) and segfaults.
    std::fflush(nullptr);
    std::_Exit(1);
  }
  return 0;
}
