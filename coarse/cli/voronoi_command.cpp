#include "coarse/cli/voronoi_command.hpp"

#include <fmt/format.h>

#include <cstdint>
#include <cstdlib>
#include <memory>

#if defined(__GLIBC__) && defined(__linux__)
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>
#endif

#include "coarse/io/output_path.hpp"
#include "coarse/voronoi/voronoi_file.hpp"

namespace mm::coarse {

namespace {

struct VoronoiOptions {
  std::string input, out;
  long frame = 0;
  std::string method = "auto";
};

PowerCellMethod method_named(const std::string& name) {
  if (name == "periodic") return PowerCellMethod::periodic;
  if (name == "images") return PowerCellMethod::images;
  return PowerCellMethod::automatic;
}

// The triangulation is many small blocks (cells, vertices, hidden-point lists), about 6 MB for
// 5000 spheres, and the kernel's first touch of each 4 KB page was the largest part of the system
// time (1400 of the run's 1850 page faults). What glibc's `glibc.malloc.hugetlb=1` tunable does,
// for this command only: the heap grows in 32 MB steps and its first step is on transparent huge
// pages (THP's `madvise` mode, Debian's default). Measured on 5000 spheres (21 alternating runs):
// 1850 -> 750 page faults, CPU 106 -> 90 ms (user time drops too: fewer TLB misses). A hint:
// without THP the heap is merely reserved in bigger steps.
void* heap_filler = nullptr;  // kept reachable: not a leak

void heap_on_huge_pages() {
#if defined(__GLIBC__) && defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::size_t step = std::size_t{32} << 20;  // glibc's largest mmap threshold
  constexpr std::size_t probe_size = std::size_t{1} << 20;
  constexpr std::uintptr_t huge = std::uintptr_t{2} << 20;
  mallopt(M_TOP_PAD, static_cast<int>(step));
  mallopt(M_MMAP_THRESHOLD, static_cast<int>(step));  // large blocks from the heap as well
  void* probe = std::malloc(probe_size);  // makes the heap grow by `step` now
  if (probe == nullptr) return;
  const auto at = reinterpret_cast<std::uintptr_t>(probe);
  const auto top = reinterpret_cast<std::uintptr_t>(sbrk(0));
  std::free(probe);  // back into the top chunk, which starts at `at` again
  if (top <= at || top - at > 2 * step) return;  // not glibc's brk heap (a sanitizer's allocator)
  // Huge pages only where nothing has been touched: malloc wrote the top chunk's header just past
  // the probe, and a 2 MB range with one 4 KB page in it stays on 4 KB pages.
  const std::uintptr_t begin = (at + probe_size + 4096 + huge - 1) & ~(huge - 1), end = top & ~(huge - 1);
  if (end <= begin) return;
  madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);  // failure is harmless
  // A block up to `begin`, never touched (no memory) and never freed, makes what follows start on
  // the first huge page.
  heap_filler = std::malloc(begin - at - 64);
#endif
}

void run_voronoi(const VoronoiOptions& o) {
  io::check_output_path({"--out", o.out}, {{"input", o.input}});
  heap_on_huge_pages();
  const VoronoiFileSummary s = voronoi_file(o.input, o.frame, o.out, method_named(o.method));
  fmt::print("wrote {} ({} particles, {} hidden, method {})\n", o.out, s.particles, s.hidden, s.method);
  fmt::print("global volume fraction {:.10g} (sum of ball volumes / box volume)\n", s.volume_fraction);
  fmt::print("overlap-corrected volume fraction {:.10g} (union of balls / box volume)\n",
             s.overlap_corrected_volume_fraction);
  fmt::print("sum of cell volumes / box volume - 1 = {:.3g}\n", s.cell_volume_sum_error);
  if (s.overlap_correction_inexact > 0)
    fmt::print("note: {} particles have intersecting caps (triple overlaps): their overlap-corrected "
               "value is a lower bound\n", s.overlap_correction_inexact);
}

}  // namespace

void add_voronoi_command(CLI::App& app) {
  auto opts = std::make_shared<VoronoiOptions>();
  CLI::App* sub = app.add_subcommand(
      "voronoi", "Power (radical Voronoi) cells of a periodic sphere packing: per-particle CSV");
  sub->add_option("input", opts->input,
                  "trajectory.h5 (H5MD), a LAMMPS/LIGGGHTS/MercuryDPM dump, or a sphere text file: "
                  "`# box xmin xmax ymin ymax zmin zmax`, then `[id] x y z r` lines")
      ->required()->check(CLI::ExistingFile);
  sub->add_option("--out", opts->out,
                  "Output CSV: id,radius,cell_volume,local_volume_fraction,local_volume_fraction_overlap_corrected,neighbours")
      ->required();
  sub->add_option("--frame", opts->frame, "Frame of the trajectory, from 0 (default 0; a text file has only 0)");
  sub->add_option("--method", opts->method,
                  "auto (CGAL periodic triangulation if it ends 1-sheeted, else images) | periodic | "
                  "images (docs/voronoi.md)")
      ->check(CLI::IsMember({"auto", "periodic", "images"}));
  sub->callback([opts] { run_voronoi(*opts); });
}

}  // namespace mm::coarse
