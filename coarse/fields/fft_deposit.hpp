#pragma once
// FFT path: particles (and points sampled along each contact's branch segment) are deposited onto
// the grid with the cloud-in-cell (trilinear) weights, then every field component is convolved
// with the kernel sampled on the same periodic grid (its discrete sum normalised to 1, so grid
// integrals are conserved to round-off), through FFTW r2c/c2r transforms.
//
// Plans are made once per FftConvolver (one grid size) and reused for every component and every
// frame (FFTW's new-array execute, one buffer pair per thread). Planner flag: FFTW_ESTIMATE by
// default (planning is then free; FFTW_MEASURE costs ~0.1-1 s per size and gains little at 32^3 -
// see docs/coarse-graining.md), FFTW_MEASURE on request.
#include <fftw3.h>

#include <optional>
#include <vector>

#include "coarse/fields/cg_sources.hpp"
#include "coarse/fields/direct_deposit.hpp"
#include "coarse/fields/field_grid.hpp"
#include "coarse/fields/kernel.hpp"

namespace mm::coarse {

class FftConvolver {
 public:
  explicit FftConvolver(const GridSpec& grid, bool measure = false, int threads = 0);
  ~FftConvolver();
  FftConvolver(const FftConvolver&) = delete;
  FftConvolver& operator=(const FftConvolver&) = delete;

  // The kernel's transform; deconvolve_cic divides it by the CIC window prod sinc^2(pi m/n).
  // Default: on for the smooth kernels (Gaussian, Lucy: error down 2-10x at h <= w/2), off for
  // the Heaviside ball, whose jump it amplifies (measured, docs/coarse-graining.md).
  void set_kernel(const Kernel& kernel, std::optional<bool> deconvolve_cic = {});
  // Convolves components [first, first + count) of `sums` in place.
  void convolve(FieldSums& sums, int first, int count);
  const GridSpec& grid() const { return grid_; }

 private:
  struct Buffers {
    double* real = nullptr;
    fftw_complex* spectrum = nullptr;
  };
  GridSpec grid_;
  int threads_;
  std::size_t spectrum_size_;
  std::vector<Buffers> buffers_;  // one pair per thread
  fftw_plan forward_ = nullptr, backward_ = nullptr;
  std::vector<double> kernel_hat_;  // real transform, includes FFTW's 1/N
  bool has_kernel_ = false;
};

struct FftOptions {
  double samples_per_spacing = 2.0;  // contact segments: points per grid spacing (at least 1)
  int threads = 0;
};

// Cloud-in-cell deposit of the raw charges (no kernel): h^3 sum = the particle sums, exactly.
void deposit_cic(const CgSources& sources, FieldSums& raw, const FftOptions& options = {});

// Adds one frame (frames += 1) through CIC + convolution. (Convolution is linear: a run over many
// frames may instead sum the frames' deposit_cic and convolve once, as run_cg does.) The convolver must be on sums.grid with
// the kernel already set.
void deposit_fft(const CgSources& sources, FieldSums& sums, FftConvolver& convolver,
                 const FftOptions& options = {});

}  // namespace mm::coarse
