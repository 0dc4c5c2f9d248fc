#include "coarse/fields/fft_deposit.hpp"

#include <omp.h>

#include <cmath>
#include <mutex>
#include <numbers>
#include <stdexcept>

#include "coarse/fields/parallel_deposit.hpp"

namespace mm::coarse {

namespace {
std::mutex& planner_mutex() {  // FFTW's planner is not thread-safe
  static std::mutex m;
  return m;
}

// The 8 CIC nodes and weights of a point (grid nodes at cell centres, periodic wrap).
struct CicStencil {
  std::size_t node[8];
  double weight[8];
  CicStencil(const GridSpec& g, const Vec3& x) {
    int i0[3], i1[3];
    double f[3];
    for (int a = 0; a < 3; ++a) {
      const double u = (x[a] - g.lo[a]) / g.spacing(a) - 0.5;
      const double fl = std::floor(u);
      f[a] = u - fl;
      const int n = g.n[a];
      i0[a] = ((int(fl) % n) + n) % n;
      i1[a] = (i0[a] + 1) % n;
    }
    int k = 0;
    for (int cz = 0; cz < 2; ++cz)
      for (int cy = 0; cy < 2; ++cy)
        for (int cx = 0; cx < 2; ++cx, ++k) {
          node[k] = g.index(cx ? i1[0] : i0[0], cy ? i1[1] : i0[1], cz ? i1[2] : i0[2]);
          weight[k] = (cx ? f[0] : 1 - f[0]) * (cy ? f[1] : 1 - f[1]) * (cz ? f[2] : 1 - f[2]);
        }
  }
};
}  // namespace

FftConvolver::FftConvolver(const GridSpec& grid, bool measure, int threads) : grid_(grid) {
  threads_ = threads > 0 ? threads : omp_get_max_threads();
  const int nx = grid.n[0], ny = grid.n[1], nz = grid.n[2];
  spectrum_size_ = std::size_t(nz) * ny * (nx / 2 + 1);
  buffers_.resize(threads_);
  for (auto& b : buffers_) {
    b.real = fftw_alloc_real(grid.nodes());
    b.spectrum = fftw_alloc_complex(spectrum_size_);
    if (!b.real || !b.spectrum) throw std::bad_alloc();
  }
  std::lock_guard lock(planner_mutex());
  const unsigned flags = measure ? FFTW_MEASURE : FFTW_ESTIMATE;
  forward_ = fftw_plan_dft_r2c_3d(nz, ny, nx, buffers_[0].real, buffers_[0].spectrum, flags);
  backward_ = fftw_plan_dft_c2r_3d(nz, ny, nx, buffers_[0].spectrum, buffers_[0].real, flags);
  if (!forward_ || !backward_) throw std::runtime_error("FFTW could not plan the grid transform");
}

FftConvolver::~FftConvolver() {
  std::lock_guard lock(planner_mutex());
  if (forward_) fftw_destroy_plan(forward_);
  if (backward_) fftw_destroy_plan(backward_);
  for (auto& b : buffers_) fftw_free(b.real), fftw_free(b.spectrum);
}

void FftConvolver::set_kernel(const Kernel& kernel, std::optional<bool> deconvolve) {
  const bool deconvolve_cic = deconvolve.value_or(kernel.type() != KernelType::heaviside);
  check_kernel_fits(kernel, grid_);
  // The kernel centred on node 0, all periodic images summed, discrete sum normalised.
  double* k = buffers_[0].real;
  std::fill(k, k + grid_.nodes(), 0.0);
  int reach[3];
  for (int a = 0; a < 3; ++a) reach[a] = int(std::ceil(kernel.cutoff() / grid_.spacing(a)));
  double sum = 0.0;
  for (int z = -reach[2]; z <= reach[2]; ++z)
    for (int y = -reach[1]; y <= reach[1]; ++y)
      for (int x = -reach[0]; x <= reach[0]; ++x) {
        const Vec3 d(x * grid_.spacing(0), y * grid_.spacing(1), z * grid_.spacing(2));
        const double w = kernel.value(d.squaredNorm());
        if (w <= 0.0) continue;
        auto wrap = [&](int i, int a) { return ((i % grid_.n[a]) + grid_.n[a]) % grid_.n[a]; };
        k[grid_.index(wrap(x, 0), wrap(y, 1), wrap(z, 2))] += w;
        sum += w;
      }
  if (!(sum > 0.0)) throw std::runtime_error("kernel reaches no grid node");
  fftw_execute_dft_r2c(forward_, k, buffers_[0].spectrum);
  kernel_hat_.resize(spectrum_size_);
  const int nx = grid_.n[0], ny = grid_.n[1], nz = grid_.n[2], hx = nx / 2 + 1;
  auto sinc2 = [](int m, int n) {
    const double t = std::numbers::pi * m / n;
    return m == 0 ? 1.0 : std::pow(std::sin(t) / t, 2);
  };
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < hx; ++x) {
        const std::size_t i = (std::size_t(z) * ny + y) * hx + x;
        double v = buffers_[0].spectrum[i][0] / sum / double(grid_.nodes());
        if (deconvolve_cic) {
          const int mz = z <= nz / 2 ? z : z - nz, my = y <= ny / 2 ? y : y - ny;
          v /= sinc2(x, nx) * sinc2(my, ny) * sinc2(mz, nz);
        }
        kernel_hat_[i] = v;
      }
  has_kernel_ = true;
}

void FftConvolver::convolve(FieldSums& sums, int first, int count) {
  if (!has_kernel_) throw std::logic_error("FftConvolver::convolve before set_kernel");
  if (sums.grid.n != grid_.n) throw std::invalid_argument("FftConvolver: field sums on another grid");
  const std::size_t nodes = grid_.nodes();
#pragma omp parallel for num_threads(threads_) schedule(dynamic, 1)
  for (int c = first; c < first + count; ++c) {
    const Buffers& b = buffers_[omp_get_thread_num()];
    for (std::size_t i = 0; i < nodes; ++i) b.real[i] = sums.data[i * field_sums::count + c];
    fftw_execute_dft_r2c(forward_, b.real, b.spectrum);
    for (std::size_t i = 0; i < spectrum_size_; ++i) {
      b.spectrum[i][0] *= kernel_hat_[i];
      b.spectrum[i][1] *= kernel_hat_[i];
    }
    fftw_execute_dft_c2r(backward_, b.spectrum, b.real);
    for (std::size_t i = 0; i < nodes; ++i) sums.data[i * field_sums::count + c] = b.real[i];
  }
}

void deposit_cic(const CgSources& src, FieldSums& raw, const FftOptions& o) {
  const GridSpec& g = raw.grid;
  const double inv_cell = 1.0 / g.cell_volume();
  parallel_deposit(raw, src.position.size(), o.threads, [&] {
    return [&](std::size_t p, double* out) {
      const CicStencil s(g, src.position[p]);
      const auto& q = src.particle[p];
      for (int k = 0; k < 8; ++k) {
        double* node = out + s.node[k] * field_sums::count;
        const double w = s.weight[k] * inv_cell;
        for (int c = 0; c < field_sums::particle_count; ++c) node[c] += q[c] * w;
      }
    };
  });
  double h_min = g.spacing(0);
  for (int a = 1; a < 3; ++a) h_min = std::min(h_min, g.spacing(a));
  parallel_deposit(raw, src.segment.size(), o.threads, [&] {
    return [&](std::size_t c, double* out) {
      const Vec3& a = src.segment_start[c];
      const Vec3& l = src.segment[c];
      const int m = std::max(1, int(std::ceil(o.samples_per_spacing * l.norm() / h_min)));
      const auto& fl = src.contact[c];
      for (int t = 0; t < m; ++t) {  // midpoint rule along the segment
        const CicStencil s(g, a + ((t + 0.5) / m) * l);
        for (int k = 0; k < 8; ++k) {
          double* node = out + s.node[k] * field_sums::count + field_sums::contact_stress;
          const double w = s.weight[k] * inv_cell / m;
          for (int e = 0; e < 9; ++e) node[e] += fl[e] * w;
        }
      }
    };
  });
}

void deposit_fft(const CgSources& sources, FieldSums& sums, FftConvolver& convolver, const FftOptions& o) {
  if (sums.frames == 0) {  // empty sums: deposit and convolve in place (no second grid)
    std::fill(sums.data.begin(), sums.data.end(), 0.0);
    deposit_cic(sources, sums, o);
    convolver.convolve(sums, 0, field_sums::count);
    sums.frames = 1;
    return;
  }
  FieldSums raw(sums.grid);
  deposit_cic(sources, raw, o);
  convolver.convolve(raw, 0, field_sums::count);
  raw.frames = 1;
  sums.add(raw);
}

}  // namespace mm::coarse
