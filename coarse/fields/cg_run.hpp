#pragma once
// One coarse-graining run as `micromacro cg` does it, callable from C++: frames of a trajectory
// -> time-averaged fields on a grid, a profile or the box average -> fields.h5 + fields.xdmf (or a
// CSV profile), plus the box-averaged stress, nu, C and C4* for the printout.
#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "coarse/fields/cg_fields.hpp"
#include "coarse/fields/cg_sources.hpp"
#include "coarse/fields/kernel.hpp"

namespace mm::coarse {

enum class CgMethod { direct, fft, auto_pick };
CgMethod parse_cg_method(const std::string& name);

// Python-like frame selection a:b:s (b exclusive; empty parts: 0, end, 1), or a single index.
struct FrameRange {
  std::size_t first = 0, step = 1;
  std::optional<std::size_t> last;  // exclusive
  static FrameRange parse(const std::string& text);
  std::vector<std::size_t> indices(std::size_t frame_count) const;
};

struct CgRunOptions {
  std::string out;                        // .h5 (grid) or .csv (profile); --global: optional
  KernelType kernel = KernelType::gaussian;
  std::optional<double> width;            // per-axis std
  std::optional<double> width_mean_radius;  // w = X <a> (first frame)
  std::optional<double> cutoff;           // MercuryCG convention
  std::array<int, 3> grid{32, 32, 32};
  std::string profile;                    // kept axes ("x", "yz", ...), the others averaged
  bool global = false;                    // box average only
  CgMethod method = CgMethod::auto_pick;
  FrameRange frames;
  RattlerMode rattlers = RattlerMode::none;
  int threads = 0;
  // When set, gives each frame's per-particle power-cell volumes (in the snapshot's particle
  // order): the fields then include voronoi_volume_fraction.
  std::function<std::vector<double>(const Snapshot&)> cell_volumes;
};

struct CgRunResult {
  CgFields fields;            // what was written (grid, profile or 1x1x1 box average)
  CgFields box_average;       // exact box average over the frames
  ContactStatistics stats;    // of the last frame
  double mean_volume_fraction = 0.0;
  double mean_c = 0.0, mean_c4 = 0.0;  // C and C4* averaged over the frames
  std::string method;         // "direct", "fft" or "box"
  double width = 0.0, cutoff = 0.0;
  std::size_t frames = 0;
  std::vector<std::string> written;
};

// The rule behind --method auto (docs/coarse-graining.md): FFT when the kernel is smooth
// (Gaussian, Lucy), the grid resolves it (h_max <= 0.6 w: FFT error below ~1%) and the modelled direct
// cost exceeds the FFT cost; direct otherwise.
CgMethod pick_method(const Kernel& kernel, const GridSpec& grid, std::size_t particles, std::size_t contacts);

using FrameReader = std::function<Snapshot(std::size_t)>;
CgRunResult run_cg(const CgRunOptions& options, std::size_t frame_count, const FrameReader& read_frame,
                   const std::string& source_name);

}  // namespace mm::coarse
