#include "coarse/voronoi/voronoi_file.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <stdexcept>
#include <type_traits>

#include "coarse/io/h5md_reader.hpp"
#include "coarse/io/trajectory_reader.hpp"
#include "coarse/voronoi/sphere_text_reader.hpp"

namespace mm::coarse {

VoronoiFileSummary write_power_cells_csv(const Snapshot& s, const PowerCells& c, const std::string& out) {
  const Particles& p = s.particles;
  VoronoiFileSummary sum;
  sum.particles = p.size();
  sum.hidden = c.hidden;
  sum.overlap_correction_inexact = c.overlap_correction_inexact;
  sum.method = c.method;
  double balls = 0.0, in_cells = 0.0, cells = 0.0;
  // The whole CSV is formatted into one buffer with std::to_chars (same text as printf "%.17g",
  // twice as fast as fmt's "{:.17g}" here), then written at once.
  std::string text = "id,radius,cell_volume,local_volume_fraction,local_volume_fraction_overlap_corrected,neighbours\n";
  text.reserve(text.size() + p.size() * (5 * 25 + 21));
  char field[32];
  auto put = [&](auto value, char after) {
    const auto r = [&] {
      if constexpr (std::is_floating_point_v<decltype(value)>)
        return std::to_chars(field, field + sizeof field, value, std::chars_format::general, 17);
      else
        return std::to_chars(field, field + sizeof field, value);
    }();
    text.append(field, r.ptr);
    text.push_back(after);
  };
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double r = p.radius[i];
    balls += 4.0 / 3.0 * std::numbers::pi * r * r * r;
    in_cells += c.ball_volume_in_cell[i];
    cells += c.cell_volume[i];
    const std::int64_t id = p.id.size() == p.size() ? p.id[i] : static_cast<std::int64_t>(i);
    put(id, ',');
    put(r, ',');
    put(c.cell_volume[i], ',');
    put(c.local_volume_fraction[i], ',');
    put(c.overlap_corrected_volume_fraction[i], ',');
    put(c.neighbour_count[i], '\n');
  }
  const std::string tmp = out + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary);
    if (!f) throw std::runtime_error(fmt::format("{}: cannot write", out));
    f.write(text.data(), static_cast<std::streamsize>(text.size()));
    f.close();
    if (!f) throw std::runtime_error(fmt::format("{}: write failed", out));
  }
  std::filesystem::rename(tmp, out);
  const double volume = s.box.volume();
  sum.volume_fraction = balls / volume;
  sum.overlap_corrected_volume_fraction = in_cells / volume;
  sum.cell_volume_sum_error = cells / volume - 1.0;
  return sum;
}

namespace {

bool starts_with_box_line(const std::string& path) {
  std::ifstream in(path);
  std::string first;
  return std::getline(in, first) && first.rfind("# box", 0) == 0;
}

// Frame `frame` of any input: sphere text, our H5MD (random access), or a dump the dump readers
// know (LAMMPS, LIGGGHTS, MercuryDPM; read forwards one frame at a time).
Snapshot read_input(const std::string& input, long frame) {
  if (frame < 0) throw std::runtime_error(fmt::format("{}: --frame {} is negative", input, frame));
  if (starts_with_box_line(input)) {
    if (frame != 0)
      throw std::runtime_error(fmt::format("{}: --frame {}: a sphere text file holds one frame (0)", input, frame));
    return read_sphere_text(input);
  }
  if (is_h5md_file(input)) {
    const H5mdReader reader(input);
    const std::size_t frames = reader.frame_count();
    if (static_cast<std::size_t>(frame) >= frames)
      throw std::runtime_error(fmt::format("{}: --frame {}: the trajectory has frames 0..{}", input, frame,
                                           static_cast<long>(frames) - 1));
    return reader.read_frame(static_cast<std::size_t>(frame), /*with_contacts=*/false);  // not needed
  }
  try {
    io::detect_format(input);
  } catch (const std::exception&) {
    throw std::runtime_error(fmt::format(
        "{}:1: expected `# box xmin xmax ymin ymax zmin zmax` (sphere text file), an H5MD trajectory "
        "or a LAMMPS/LIGGGHTS/MercuryDPM dump", input));
  }
  io::ReadOptions options;
  options.density = 1.0;  // masses play no part in power cells: read dumps without a mass column
  const auto source = io::open_trajectory(input, options);
  Snapshot s;
  for (long k = 0; source->next(s); ++k)
    if (k == frame) return s;
  throw std::runtime_error(fmt::format("{}: --frame {}: the trajectory has fewer frames", input, frame));
}

}  // namespace

VoronoiFileSummary voronoi_file(const std::string& input, long frame, const std::string& out,
                                PowerCellMethod method) {
  const Snapshot s = read_input(input, frame);
  return write_power_cells_csv(s, compute_power_cells(s, method), out);
}

}  // namespace mm::coarse
