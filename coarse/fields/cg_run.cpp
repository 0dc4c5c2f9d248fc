#include "coarse/fields/cg_run.hpp"

#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <memory>
#include <stdexcept>

#include "coarse/fields/direct_deposit.hpp"
#include "coarse/fields/fft_deposit.hpp"
#include "coarse/fields/fields_h5.hpp"

namespace mm::coarse {

CgMethod parse_cg_method(const std::string& name) {
  if (name == "direct") return CgMethod::direct;
  if (name == "fft") return CgMethod::fft;
  if (name == "auto") return CgMethod::auto_pick;
  throw std::invalid_argument("--method `" + name + "`: expected direct, fft or auto");
}

FrameRange FrameRange::parse(const std::string& text) {
  FrameRange r;
  auto number = [&](const std::string& part, const char* what) -> std::size_t {
    std::size_t used = 0;
    long long v = -1;
    try {
      v = std::stoll(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != part.size() || v < 0 || (std::string(what) == "step" && v == 0))
      throw std::invalid_argument(fmt::format("--frames `{}`: bad {} `{}` (expected A:B:S, non-negative, S > 0)",
                                              text, what, part));
    return std::size_t(v);
  };
  const std::size_t c1 = text.find(':');
  if (c1 == std::string::npos) {
    r.first = number(text, "frame");
    r.last = r.first + 1;
    return r;
  }
  const std::size_t c2 = text.find(':', c1 + 1);
  const std::string a = text.substr(0, c1);
  const std::string b = text.substr(c1 + 1, c2 == std::string::npos ? std::string::npos : c2 - c1 - 1);
  if (!a.empty()) r.first = number(a, "start");
  if (!b.empty()) r.last = number(b, "stop");
  if (c2 != std::string::npos) {
    const std::string s = text.substr(c2 + 1);
    if (!s.empty()) r.step = number(s, "step");
  }
  return r;
}

std::vector<std::size_t> FrameRange::indices(std::size_t frame_count) const {
  std::vector<std::size_t> out;
  const std::size_t end = std::min(last.value_or(frame_count), frame_count);
  for (std::size_t i = first; i < end; i += step) out.push_back(i);
  return out;
}

CgMethod pick_method(const Kernel& kernel, const GridSpec& grid, std::size_t particles, std::size_t contacts) {
  if (kernel.type() == KernelType::heaviside) return CgMethod::direct;
  double h_max = 0.0;
  for (int a = 0; a < 3; ++a) h_max = std::max(h_max, grid.spacing(a));
  if (h_max > 0.6 * kernel.width()) return CgMethod::direct;
  // Cost model fitted to the measured table (docs/coarse-graining.md), seconds of one core:
  // direct ~ 7.5e-8 s per (particle or contact) x node inside the cutoff ball;
  // FFT ~ 5e-8 s x N log2 N (34 components, forward + backward) + 2e-7 s per particle/contact.
  const double nodes_in_ball = 4.0 / 3.0 * M_PI * std::pow(kernel.cutoff(), 3) / grid.cell_volume();
  const double direct = 7.5e-8 * nodes_in_ball * double(particles + contacts);
  const double n = double(grid.nodes());
  const double fft = 5e-8 * n * std::log2(std::max(n, 2.0)) + 2e-7 * double(particles + contacts);
  return direct > fft ? CgMethod::fft : CgMethod::direct;
}

CgRunResult run_cg(const CgRunOptions& o, std::size_t frame_count, const FrameReader& read_frame,
                   const std::string& source_name) {
  const std::vector<std::size_t> frames = o.frames.indices(frame_count);
  if (frames.empty())
    throw std::invalid_argument(fmt::format("{}: --frames selects none of its {} frames", source_name, frame_count));
  const int given = int(o.width.has_value()) + int(o.width_mean_radius.has_value()) + int(o.cutoff.has_value());
  if (given > 1) throw std::invalid_argument("give one of --width, --width-mean-radius and --cutoff");

  CgRunResult result;
  FieldsMetadata meta;
  meta.source = source_name;
  meta.kernel = kernel_name(o.kernel);
  meta.rattlers = o.rattlers == RattlerMode::none ? "none" : o.rattlers == RattlerMode::once ? "once" : "iterative";
  std::optional<Kernel> kernel;
  std::optional<FieldSums> sums, box;
  std::unique_ptr<FftConvolver> convolver;
  CgMethod method = o.method;
  DepositOptions dopt;
  dopt.threads = o.threads;
  FftOptions fopt;
  fopt.threads = o.threads;

  for (std::size_t f : frames) {
    const Snapshot snap = read_frame(f);
    CgSources src = make_cg_sources(snap, o.rattlers);
    if (o.cell_volumes) set_cell_volumes(src, o.cell_volumes(snap));
    if (!kernel) {  // the first frame fixes kernel, grid and method
      if (o.cutoff) kernel = Kernel::with_mercury_cutoff(o.kernel, *o.cutoff);
      else if (o.width) kernel = Kernel::with_width(o.kernel, *o.width);
      else kernel = Kernel::with_width(o.kernel, o.width_mean_radius.value_or(1.0) * src.mean_radius);
      box.emplace(box_average_sums(src));
      box->data.assign(box->data.size(), 0.0);
      box->frames = 0;
      if (!o.global) {
        sums.emplace(GridSpec::for_box(snap.box, o.grid));
        check_kernel_fits(*kernel, sums->grid);
        if (method == CgMethod::auto_pick)
          method = pick_method(*kernel, sums->grid, src.position.size(), src.segment.size());
        if (method == CgMethod::fft) {
          convolver = std::make_unique<FftConvolver>(sums->grid, false, o.threads);
          convolver->set_kernel(*kernel);
        }
      }
    } else if ((snap.box.lengths() - box->grid.length).norm() > 1e-9 * box->grid.length.norm()) {
      throw std::runtime_error(fmt::format("{}: frame {} has another box size; time averaging needs a fixed box",
                                           source_name, f));
    }
    box->add(box_average_sums(src));
    if (sums) {
      if (method == CgMethod::fft) {  // CIC now, one convolution after the last frame (linearity)
        deposit_cic(src, *sums, fopt);
        sums->frames += 1;
      } else {
        deposit_direct(*kernel, src, *sums, dopt);
      }
    }
    meta.times.push_back(snap.time);
    meta.steps.push_back(snap.step);
    result.stats = src.stats;
    result.mean_c += src.stats.coordination / frames.size();
    result.mean_c4 += src.stats.coordination_4 / frames.size();
  }
  if (convolver) convolver->convolve(*sums, 0, field_sums::count);
  result.frames = frames.size();
  result.width = kernel->width();
  result.cutoff = kernel->cutoff();
  result.box_average = form_fields(*box);
  result.mean_volume_fraction = result.box_average.get("volume_fraction").values[0];
  result.method = sums ? (method == CgMethod::fft ? "fft" : "direct") : "box";
  meta.width = result.width;
  meta.cutoff = result.cutoff;
  meta.method = result.method;

  if (!sums) {
    result.fields = result.box_average;
  } else if (!o.profile.empty()) {
    std::array<bool, 3> average{true, true, true};
    for (char c : o.profile) {
      if (c < 'x' || c > 'z') throw std::invalid_argument("--profile `" + o.profile + "`: expected axes x, y, z");
      average[c - 'x'] = false;
    }
    result.fields = form_fields(average_over_axes(*sums, average));
  } else {
    result.fields = form_fields(*sums);
  }
  if (!o.out.empty()) {
    const std::string ext = std::filesystem::path(o.out).extension().string();
    if (ext == ".csv") {
      write_fields_csv(o.out, result.fields, meta);
      result.written.push_back(o.out);
    } else {
      result.written.push_back(o.out);
      result.written.push_back(write_fields_h5(o.out, result.fields, meta));
    }
  }
  return result;
}

}  // namespace mm::coarse
