#pragma once
// Coarse-graining kernels phi(r) of Weinhart et al. (2012) / MercuryCG, all normalised so that
// int phi d^3r = 1 exactly, and their line integrals psi along a contact's branch vector.
//
// One width convention: `width` w is the kernel's per-axis standard deviation,
//   w^2 = int x^2 phi(r) d^3r.
//  - Lucy (compact, MercuryCG's):  phi = 105/(16 pi c^3) (1 - 6u^2 + 8u^3 - 3u^4), u = r/c < 1;
//    <r^2> = c^2/4, so w = c/sqrt(12).
//  - Heaviside (uniform ball of radius c): w = c/sqrt(5).
//  - Gaussian exp(-r^2/(2 s^2)) cut at r = k s (k = 3) and renormalised; the cut lowers the std:
//    w = s sqrt(1 - k^3 e^{-k^2/2} / (3 I2(k))), I2(k) = int_0^k u^2 e^{-u^2/2} du; for k = 3,
//    w = 0.958029 s. MercuryCG's Gaussian "width" is s (cutoff 3 s).
#include <string>

#include "coarse/snapshot.hpp"

namespace mm::coarse {

enum class KernelType { gaussian, lucy, heaviside };

KernelType parse_kernel_type(const std::string& name);  // throws naming the bad value
std::string kernel_name(KernelType type);

class Kernel {
 public:
  // The kernel whose per-axis standard deviation is `width` (> 0).
  static Kernel with_width(KernelType type, double width);
  // MercuryCG's convention: the cutoff radius c (Gaussian: c = 3 s with s its std parameter).
  static Kernel with_mercury_cutoff(KernelType type, double cutoff);
  // A Gaussian of std parameter s cut at k s (k large: the untruncated Gaussian, for tests).
  static Kernel gaussian(double s, double cut_sigmas);

  KernelType type() const { return type_; }
  double width() const { return width_; }    // per-axis standard deviation
  double cutoff() const { return cutoff_; }  // phi = 0 for r >= cutoff
  double sigma() const { return sigma_; }    // Gaussian's std parameter s (0 for the others)

  // phi at squared distance r2 from the particle.
  double value(double r2) const;
  // psi(d) = int_0^1 phi(d - s l) ds: the kernel averaged over the segment from the segment's
  // start point to start + l, at the point start + d. Closed form for every kernel.
  double line_integral(const Vec3& d, const Vec3& l) const;
  // int_{s0}^{s1} phi(sqrt(s^2 + q)) ds (q >= 0, the squared distance from the line), closed form.
  double axial_integral(double s0, double s1, double q) const;

  // Per-axis std of a Gaussian cut at k sigmas, divided by sigma.
  static double truncated_gaussian_std_factor(double k);

 private:
  Kernel(KernelType type, double width, double cutoff, double sigma);
  KernelType type_;
  double width_, cutoff_, sigma_;
  double norm_;  // phi(0) for Lucy/Heaviside; 1/((2 pi s^2)^{3/2} P(k)) for the Gaussian
};

}  // namespace mm::coarse
