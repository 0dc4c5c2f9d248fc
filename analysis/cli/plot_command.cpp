#include "analysis/cli/plot_command.hpp"

#include <filesystem>
#include <fmt/format.h>
#include <memory>

#include "analysis/plot/plot_script.hpp"
#include "coarse/io/output_path.hpp"

namespace mm::analysis {

namespace {
struct PlotOptions {
  std::string observables, out;
};
}  // namespace

void add_plot_command(CLI::App& app) {
  auto o = std::make_shared<PlotOptions>();
  CLI::App* sub = app.add_subcommand(
      "plot", "Figures of one run: P*(nu) (Fig. 3), C4*(nu) (Fig. 4), fractions by contact count (Fig. 2)");
  sub->add_option("observables", o->observables, "observables.csv of a run")
      ->required()->check(CLI::ExistingFile);
  sub->add_option("--out", o->out, "Prefix of the PNG files (default: beside the CSV)");
  sub->callback([o] {
    std::string prefix = o->out;
    if (prefix.empty()) {
      const auto parent = std::filesystem::path(o->observables).parent_path();
      prefix = parent.empty() ? std::string("./") : parent.string() + "/";
    }
    constexpr const char* kFigures[] = {"pressure.png", "coordination.png", "fractions.png"};
    for (const char* name : kFigures)
      coarse::io::check_output_path({"--out", prefix + name}, {{"observables", o->observables}});
    run_plot_script({"run-curves", o->observables, prefix});
    for (const char* name : kFigures) fmt::print("wrote {}{}\n", prefix, name);
  });
}

}  // namespace mm::analysis
