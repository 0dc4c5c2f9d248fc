// Measures the trade of the coarse-graining paths (docs/coarse-graining.md):
//  1. the grid quadrature error of each kernel (h^3 sum phi - 1, worst over random positions);
//  2. the FFT path's relative L2 error against the direct path as a function of h/w;
//  3. the cost of both paths on a dense 5000-particle packing (median of runs).
// Usage: cg_accuracy [quadrature|fft-error|cost|plans|profile|write-trajectory] [threads] [arg]
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstring>
#include <random>

#include "../coarse/cg_test_packing.hpp"
#include "coarse/fields/cg_fields.hpp"
#include "coarse/fields/direct_deposit.hpp"
#include "coarse/fields/fft_deposit.hpp"
#include "coarse/io/h5md_writer.hpp"

using namespace mm::coarse;

namespace {

void quadrature_table() {
  std::printf("# kernel h/w max|h^3 sum phi - 1| (20 random positions)\n");
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  for (KernelType t : {KernelType::gaussian, KernelType::lucy, KernelType::heaviside})
    for (double hw : {1.0, 0.5, 0.25, 0.125}) {
      Snapshot s;
      s.source = "one";
      s.box.hi = Vec3(10, 10, 10);
      s.particles.radius = {0.5};
      s.particles.mass = {1.0};
      const Kernel k = Kernel::with_width(t, 1.0);
      const int n = int(std::lround(10.0 / hw));
      double worst = 0.0;
      for (int r = 0; r < 20; ++r) {
        s.particles.position = {Vec3(u(rng), u(rng), u(rng))};
        FieldSums sums(GridSpec::for_box(s.box, {n, n, n}));
        DepositOptions o;
        o.discrete_normalisation = false;
        o.threads = 1;
        deposit_direct(k, make_cg_sources(s), sums, o);
        worst = std::max(worst, std::abs(sums.integral(field_sums::mass) - 1.0));
      }
      std::printf("%s %.4g %.3e\n", kernel_name(t).c_str(), hw, worst);
    }
}

double rel_l2(const Field& a, const Field& b) {
  double d = 0, n = 0;
  for (std::size_t i = 0; i < a.values.size(); ++i) {
    d += (a.values[i] - b.values[i]) * (a.values[i] - b.values[i]);
    n += b.values[i] * b.values[i];
  }
  return std::sqrt(d / n);
}

void fft_error_table() {
  std::printf("# kernel h/w deconvolve rel_L2(density) rel_L2(contact_stress)\n");
  const Snapshot snap = test::random_packing(300, 0.6, 3);  // box 13.8, w = 1.5: n <= 74
  const CgSources src = make_cg_sources(snap);
  const double l = snap.box.lengths()[0];
  for (KernelType t : {KernelType::gaussian, KernelType::lucy, KernelType::heaviside})
    for (double hw : {1.0, 0.5, 0.25, 0.125}) {
      const Kernel k = Kernel::with_width(t, 1.5);
      const int n = int(std::lround(l / (1.5 * hw)));
      FieldSums direct(GridSpec::for_box(snap.box, {n, n, n}));
      deposit_direct(k, src, direct);
      const CgFields fd = form_fields(direct);
      for (bool dec : {false, true}) {
        FieldSums fft(direct.grid);
        FftConvolver conv(fft.grid);
        conv.set_kernel(k, dec);
        deposit_fft(src, fft, conv);
        const CgFields ff = form_fields(fft);
        std::printf("%s %.4g %d %.3e %.3e\n", kernel_name(t).c_str(), double(l / n / 1.5), int(dec),
                    rel_l2(ff.get("density"), fd.get("density")),
                    rel_l2(ff.get("contact_stress"), fd.get("contact_stress")));
      }
    }
}

// Median process CPU time (the machine is shared: CPU time, not wall time, is the cost of one
// thread; with threads > 1 it is the sum over threads).
template <class F>
double median_seconds(F f, int runs) {
  std::vector<double> t;
  for (int r = 0; r < runs; ++r) {
    const std::clock_t a = std::clock();
    f();
    t.push_back(double(std::clock() - a) / CLOCKS_PER_SEC);
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

void cost_table(int threads) {
  const Snapshot snap = test::random_packing(5000, 0.73, 5);
  const CgSources src = make_cg_sources(snap);
  std::printf("# cost: %zu particles, %zu contacts, box %.3g, <a> = %.3g, threads %d\n",
              snap.particles.size(), src.segment.size(), snap.box.lengths()[0], src.mean_radius, threads);
  std::printf("# kernel n h/w direct_s fft_s fft_plan_s sources_s form_s\n");
  const double t_src = median_seconds([&] { make_cg_sources(snap); }, 5);
  for (KernelType t : {KernelType::gaussian, KernelType::lucy, KernelType::heaviside})
    for (int n : {16, 32, 64}) {
      const Kernel k = Kernel::with_width(t, src.mean_radius);
      const GridSpec g = GridSpec::for_box(snap.box, {n, n, n});
      DepositOptions d;
      d.threads = threads;
      FftOptions fo;
      fo.threads = threads;
      const double td = median_seconds([&] { FieldSums s(g); deposit_direct(k, src, s, d); }, 7);
      FftConvolver* conv = nullptr;
      const double tp = median_seconds([&] { delete conv; conv = new FftConvolver(g, false, threads); conv->set_kernel(k); }, 1);
      const double tf = median_seconds([&] { FieldSums s(g); deposit_fft(src, s, *conv, fo); }, 7);
      FieldSums s(g);
      deposit_direct(k, src, s, d);
      const double tform = median_seconds([&] { form_fields(s); }, 3);
      delete conv;
      std::printf("%s %d %.3g %.4f %.4f %.4f %.4f %.4f\n", kernel_name(t).c_str(), n,
                  snap.box.lengths()[0] / n / src.mean_radius, td, tf, tp, t_src, tform);
    }
}

}  // namespace

int main(int argc, char** argv) {
  const char* what = argc > 1 ? argv[1] : "all";
  const int threads = argc > 2 ? std::atoi(argv[2]) : 1;
  if (!std::strcmp(what, "quadrature") || !std::strcmp(what, "all")) quadrature_table();
  if (!std::strcmp(what, "fft-error") || !std::strcmp(what, "all")) fft_error_table();
  if (!std::strcmp(what, "profile")) {  // one case for perf: direct, KERNEL, 32^3
    const Snapshot snap = test::random_packing(5000, 0.73, 5);
    const CgSources src = make_cg_sources(snap);
    const Kernel k = Kernel::with_width(parse_kernel_type(argc > 3 ? argv[3] : "lucy"), 1.0);
    DepositOptions d;
    d.threads = threads;
    std::printf("%.4f s\n", median_seconds([&] { FieldSums s(GridSpec::for_box(snap.box, {32, 32, 32})); deposit_direct(k, src, s, d); }, 3));
  }
  if (!std::strcmp(what, "write-trajectory") && argc > 3) {  // the 5000-particle snapshot as H5MD
    mm::coarse::H5mdWriterOptions wo;
    wo.overwrite = true;
    mm::coarse::H5mdWriter w(argv[3], wo);
    w.append(test::random_packing(5000, 0.73, 5));
    w.close();
  }
  if (!std::strcmp(what, "plans")) {  // FFTW_ESTIMATE vs FFTW_MEASURE: planning and 34-component convolution
    std::printf("# n flag plan_s convolve34_s\n");
    for (int n : {32, 64})
      for (bool measure : {false, true}) {
        Box b;
        b.hi = Vec3(33, 33, 33);
        const GridSpec g = GridSpec::for_box(b, {n, n, n});
        FftConvolver* c = nullptr;
        const double tp = median_seconds([&] { c = new FftConvolver(g, measure, 1); }, 1);
        c->set_kernel(Kernel::with_width(KernelType::gaussian, 1.0));
        FieldSums s(g);
        const double tc = median_seconds([&] { c->convolve(s, 0, field_sums::count); }, 5);
        delete c;
        std::printf("%d %s %.4f %.4f\n", n, measure ? "MEASURE" : "ESTIMATE", tp, tc);
      }
  }
  if (!std::strcmp(what, "cost") || !std::strcmp(what, "all")) cost_table(threads);
}
