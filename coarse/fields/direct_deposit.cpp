#include "coarse/fields/direct_deposit.hpp"

#include <cmath>
#include <fmt/format.h>
#include <stdexcept>
#include <utility>
#include <vector>

#include "coarse/fields/parallel_deposit.hpp"

namespace mm::coarse {

void check_kernel_fits(const Kernel& kernel, const GridSpec& grid) {
  const double c = kernel.cutoff();
  double half_diagonal2 = 0.0;
  for (int a = 0; a < 3; ++a) {
    half_diagonal2 += 0.25 * grid.spacing(a) * grid.spacing(a);
    if (c > grid.length[a])
      throw std::invalid_argument(fmt::format(
          "kernel cutoff {:g} exceeds the box length {:g} along {}: use the box average (--global)", c,
          grid.length[a], "xyz"[a]));
  }
  if (c * c <= half_diagonal2)
    throw std::invalid_argument(fmt::format(
        "grid too coarse for the kernel: cutoff {:g} is below half the cell diagonal {:g}; use more nodes",
        c, std::sqrt(half_diagonal2)));
}

namespace {

// The unwrapped node indices whose positions lie within [xmin - c, xmax + c] along one axis, their
// wrapped indices and offsets from `origin`.
struct AxisNodes {
  std::vector<int> index;
  std::vector<double> offset;
  void fill(const GridSpec& g, int axis, double xmin, double xmax, double c, double origin) {
    const double h = g.spacing(axis), lo = g.lo[axis];
    const int first = int(std::ceil((xmin - c - lo) / h - 0.5));
    const int last = int(std::floor((xmax + c - lo) / h - 0.5));
    index.clear(), offset.clear();
    const int n = g.n[axis];
    for (int i = first; i <= last; ++i) {
      index.push_back(((i % n) + n) % n);
      offset.push_back(lo + (i + 0.5) * h - origin);
    }
  }
};

struct Weights {
  std::vector<std::pair<std::size_t, double>> list;
  double sum = 0.0;
  void clear() { list.clear(), sum = 0.0; }
  void push(std::size_t node, double w) {
    if (w > 0.0) list.emplace_back(node, w), sum += w;
  }
  // Scale so that h^3 sum w = 1 (or leave the kernel's own values).
  double scale(const DepositOptions& o, double cell_volume, const char* what, std::size_t item) const {
    if (!o.discrete_normalisation) return 1.0;
    if (!(sum > 0.0))
      throw std::runtime_error(fmt::format("{} {} reaches no grid node (grid too coarse)", what, item));
    return 1.0 / (sum * cell_volume);
  }
};

class ParticleWorker {
 public:
  ParticleWorker(const Kernel& k, const CgSources& s, const GridSpec& g, const DepositOptions& o)
      : kernel_(k), src_(s), grid_(g), opt_(o) {}
  void operator()(std::size_t p, double* out) {
    const Vec3& x = src_.position[p];
    const double c = kernel_.cutoff(), c2 = c * c;
    for (int a = 0; a < 3; ++a) nodes_[a].fill(grid_, a, x[a], x[a], c, x[a]);
    const bool gauss = kernel_.type() == KernelType::gaussian;
    if (gauss) {  // separable: phi = phi(0) g(dx) g(dy) g(dz) inside the cutoff ball
      const double inv = -0.5 / (kernel_.sigma() * kernel_.sigma());
      for (int a = 0; a < 3; ++a) {
        g_[a].resize(nodes_[a].offset.size());
        for (std::size_t k = 0; k < g_[a].size(); ++k)
          g_[a][k] = std::exp(inv * nodes_[a].offset[k] * nodes_[a].offset[k]);
      }
    }
    const double peak = kernel_.value(0.0);
    w_.clear();
    const auto &X = nodes_[0], &Y = nodes_[1], &Z = nodes_[2];
    for (std::size_t kz = 0; kz < Z.index.size(); ++kz) {
      const double dz2 = Z.offset[kz] * Z.offset[kz];
      for (std::size_t ky = 0; ky < Y.index.size(); ++ky) {
        const double dyz2 = dz2 + Y.offset[ky] * Y.offset[ky];
        if (dyz2 >= c2) continue;
        const std::size_t row = grid_.index(0, Y.index[ky], Z.index[kz]);
        for (std::size_t kx = 0; kx < X.index.size(); ++kx) {
          const double r2 = dyz2 + X.offset[kx] * X.offset[kx];
          if (r2 >= c2) continue;
          w_.push(row + X.index[kx], gauss ? peak * g_[0][kx] * g_[1][ky] * g_[2][kz] : kernel_.value(r2));
        }
      }
    }
    const double scale = w_.scale(opt_, grid_.cell_volume(), "particle", p);
    const auto& q = src_.particle[p];
    for (const auto& [node, w] : w_.list) {
      double* g = out + node * field_sums::count;
      const double ws = w * scale;
      for (int k = 0; k < field_sums::particle_count; ++k) g[k] += q[k] * ws;
    }
  }

 private:
  const Kernel& kernel_;
  const CgSources& src_;
  const GridSpec& grid_;
  const DepositOptions& opt_;
  AxisNodes nodes_[3];
  std::vector<double> g_[3];
  Weights w_;
};

class ContactWorker {
 public:
  ContactWorker(const Kernel& k, const CgSources& s, const GridSpec& g, const DepositOptions& o)
      : kernel_(k), src_(s), grid_(g), opt_(o) {}
  void operator()(std::size_t c, double* out) {
    const Vec3& a = src_.segment_start[c];
    const Vec3& l = src_.segment[c];
    const double cut = kernel_.cutoff(), c2 = cut * cut;
    for (int ax = 0; ax < 3; ++ax)
      nodes_[ax].fill(grid_, ax, std::min(a[ax], a[ax] + l[ax]), std::max(a[ax], a[ax] + l[ax]), cut, a[ax]);
    const double length = l.norm();
    const bool point = length <= 1e-12 * cut;
    const Vec3 axis = point ? Vec3::Zero() : Vec3(l / length);
    w_.clear();
    const auto &X = nodes_[0], &Y = nodes_[1], &Z = nodes_[2];
    for (std::size_t kz = 0; kz < Z.index.size(); ++kz)
      for (std::size_t ky = 0; ky < Y.index.size(); ++ky) {
        const std::size_t row = grid_.index(0, Y.index[ky], Z.index[kz]);
        for (std::size_t kx = 0; kx < X.index.size(); ++kx) {
          const Vec3 d(X.offset[kx], Y.offset[ky], Z.offset[kz]);
          const double d2 = d.squaredNorm();
          if (point) {
            w_.push(row + X.index[kx], kernel_.value(d2));
            continue;
          }
          const double p = d.dot(axis), q = std::max(0.0, d2 - p * p);
          if (q >= c2) continue;
          const double h = std::sqrt(c2 - q);
          const double s0 = std::max(-p, -h), s1 = std::min(length - p, h);
          if (s1 > s0) w_.push(row + X.index[kx], kernel_.axial_integral(s0, s1, q) / length);
        }
      }
    const double scale = w_.scale(opt_, grid_.cell_volume(), "contact", c);
    const auto& fl = src_.contact[c];
    for (const auto& [node, w] : w_.list) {
      double* g = out + node * field_sums::count + field_sums::contact_stress;
      const double ws = w * scale;
      for (int k = 0; k < 9; ++k) g[k] += fl[k] * ws;
    }
  }

 private:
  const Kernel& kernel_;
  const CgSources& src_;
  const GridSpec& grid_;
  const DepositOptions& opt_;
  AxisNodes nodes_[3];
  Weights w_;
};

}  // namespace

void deposit_direct(const Kernel& kernel, const CgSources& sources, FieldSums& sums,
                    const DepositOptions& options) {
  check_kernel_fits(kernel, sums.grid);
  const GridSpec& g = sums.grid;
  parallel_deposit(sums, sources.position.size(), options.threads,
                   [&] { return ParticleWorker(kernel, sources, g, options); });
  parallel_deposit(sums, sources.segment.size(), options.threads,
                   [&] { return ContactWorker(kernel, sources, g, options); });
  sums.frames += 1;
}

}  // namespace mm::coarse
