#include "sim/cli/contact_curve_command.hpp"

#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <memory>
#include <sstream>

#include "analysis/plot/plot_script.hpp"
#include "coarse/io/output_path.hpp"
#include "sim/contact/force_curve.hpp"
#include "sim/scene/contact_section.hpp"

namespace mm::sim {

namespace {

struct ContactCurveOptions {
  std::string scene, radii, overlaps, out;
  bool no_plot = false;
};

std::vector<double> read_overlap_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot open overlap file", path));
  std::string line;
  if (!std::getline(in, line) || line.substr(0, 5) != "delta")
    throw std::runtime_error(fmt::format("{}:1: expected the header line `delta`", path));
  std::vector<double> overlaps;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty() || line == "\r") continue;
    std::size_t used = 0;
    double d = 0.0;
    try {
      d = std::stod(line, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    const std::string rest = line.substr(used);
    if (used == 0 || rest.find_first_not_of(" \t\r") != std::string::npos || !std::isfinite(d))
      throw std::runtime_error(fmt::format("{}:{}: `{}` is not an overlap", path, number, line));
    overlaps.push_back(d);
  }
  return overlaps;
}

std::pair<double, double> parse_radii(const std::string& text) {
  std::istringstream in(text);
  double a1 = 0, a2 = 0;
  char comma = 0;
  if (!(in >> a1 >> comma >> a2) || comma != ',' || !(a1 > 0) || !(a2 > 0) || !in.eof())
    throw std::runtime_error(fmt::format("--radii `{}`: expected two positive radii A1,A2", text));
  return {a1, a2};
}

// The PNG that goes beside the CSV.
std::string png_path(const std::string& out) {
  return std::filesystem::path(out).replace_extension(".png").string();
}

void run_contact_curve(const ContactCurveOptions& o) {
  const std::vector<coarse::io::NamedPath> inputs{{"--scene", o.scene}, {"--overlaps", o.overlaps}};
  coarse::io::check_output_path({"--out", o.out}, inputs);
  if (!o.no_plot) coarse::io::check_output_path({"the plot of --out", png_path(o.out)}, inputs);
  const toml::value scene = parse_toml_file(o.scene);
  if (!scene.contains("contact"))
    throw SceneError(fmt::format("scene file {}: no [contact] table", o.scene));
  const ContactParams params = read_contact_section(scene.at("contact"));
  const auto [a1, a2] = parse_radii(o.radii);
  const std::vector<double> overlaps = read_overlap_csv(o.overlaps);
  const std::vector<double> force = hysteretic_force_curve(params, a1, a2, overlaps);

  const std::string tmp = o.out + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error(fmt::format("{}: cannot write", o.out));
    out << "delta,force\n";
    for (std::size_t i = 0; i < force.size(); ++i) out << fmt::format("{:.17g},{:.17g}\n", overlaps[i], force[i]);
    if (!out) throw std::runtime_error(fmt::format("{}: write failed", o.out));
  }
  std::filesystem::rename(tmp, o.out);
  fmt::print("wrote {} ({} points)\n", o.out, force.size());
  if (!o.no_plot) {
    const std::string png = png_path(o.out);
    analysis::run_plot_script(
        {"contact-curve", o.out, png, fmt::format("{:g}", params.k1()),
         fmt::format("{:g}", params.k2hat()), fmt::format("{:g}", params.kc())});
    fmt::print("wrote {}\n", png);
  }
}

}  // namespace

void add_contact_curve_command(CLI::App& app) {
  auto opts = std::make_shared<ContactCurveOptions>();
  CLI::App* sub = app.add_subcommand(
      "contact-curve", "Hysteretic normal force along a prescribed overlap history (paper Fig. 1)");
  sub->add_option("--scene", opts->scene, "Scene file whose [contact] table is used")
      ->required()->check(CLI::ExistingFile);
  sub->add_option("--radii", opts->radii, "Radii of the two spheres, A1,A2")->required();
  sub->add_option("--overlaps", opts->overlaps, "CSV with header `delta`, one overlap per line")
      ->required()->check(CLI::ExistingFile);
  sub->add_option("--out", opts->out, "Output CSV (delta,force); the PNG goes beside it")->required();
  sub->add_flag("--no-plot", opts->no_plot, "Write the CSV only");
  sub->callback([opts] { run_contact_curve(*opts); });
}

}  // namespace mm::sim
