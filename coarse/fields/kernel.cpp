#include "coarse/fields/kernel.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace mm::coarse {

namespace {
constexpr double pi = std::numbers::pi;
constexpr double default_gaussian_cut = 3.0;

// Fraction of a 3D standard Gaussian's mass inside the ball of radius k.
double gaussian_ball_mass(double k) {
  return std::erf(k / std::sqrt(2.0)) - std::sqrt(2.0 / pi) * k * std::exp(-0.5 * k * k);
}

}  // namespace

KernelType parse_kernel_type(const std::string& name) {
  if (name == "gaussian") return KernelType::gaussian;
  if (name == "lucy") return KernelType::lucy;
  if (name == "heaviside") return KernelType::heaviside;
  throw std::invalid_argument("kernel `" + name + "`: expected gaussian, lucy or heaviside");
}

std::string kernel_name(KernelType type) {
  switch (type) {
    case KernelType::gaussian: return "gaussian";
    case KernelType::lucy: return "lucy";
    case KernelType::heaviside: return "heaviside";
  }
  return "?";
}

double Kernel::truncated_gaussian_std_factor(double k) {
  const double i2 = std::sqrt(pi / 2.0) * gaussian_ball_mass(k);
  return std::sqrt(1.0 - k * k * k * std::exp(-0.5 * k * k) / (3.0 * i2));
}

Kernel::Kernel(KernelType type, double width, double cutoff, double sigma)
    : type_(type), width_(width), cutoff_(cutoff), sigma_(sigma) {
  if (!(width > 0.0) || !std::isfinite(width) || !(cutoff > 0.0) || !std::isfinite(cutoff))
    throw std::invalid_argument("kernel width and cutoff must be positive and finite");
  switch (type) {
    case KernelType::lucy: norm_ = 105.0 / (16.0 * pi * cutoff * cutoff * cutoff); break;
    case KernelType::heaviside: norm_ = 3.0 / (4.0 * pi * cutoff * cutoff * cutoff); break;
    case KernelType::gaussian:
      norm_ = 1.0 / (std::pow(2.0 * pi * sigma * sigma, 1.5) * gaussian_ball_mass(cutoff / sigma));
      break;
  }
}

Kernel Kernel::with_width(KernelType type, double width) {
  switch (type) {
    case KernelType::lucy: return Kernel(type, width, std::sqrt(12.0) * width, 0.0);
    case KernelType::heaviside: return Kernel(type, width, std::sqrt(5.0) * width, 0.0);
    case KernelType::gaussian: {
      const double s = width / truncated_gaussian_std_factor(default_gaussian_cut);
      return Kernel(type, width, default_gaussian_cut * s, s);
    }
  }
  throw std::invalid_argument("unknown kernel type");
}

Kernel Kernel::with_mercury_cutoff(KernelType type, double cutoff) {
  if (!(cutoff > 0.0) || !std::isfinite(cutoff))
    throw std::invalid_argument("kernel cutoff must be positive and finite");
  switch (type) {
    case KernelType::lucy: return with_width(type, cutoff / std::sqrt(12.0));
    case KernelType::heaviside: return with_width(type, cutoff / std::sqrt(5.0));
    case KernelType::gaussian: return gaussian(cutoff / default_gaussian_cut, default_gaussian_cut);
  }
  throw std::invalid_argument("unknown kernel type");
}

Kernel Kernel::gaussian(double s, double cut_sigmas) {
  if (!(s > 0.0) || !(cut_sigmas > 0.0)) throw std::invalid_argument("Gaussian s and cut must be > 0");
  return Kernel(KernelType::gaussian, s * truncated_gaussian_std_factor(cut_sigmas), cut_sigmas * s, s);
}

double Kernel::value(double r2) const {
  if (r2 >= cutoff_ * cutoff_) return 0.0;
  switch (type_) {
    case KernelType::gaussian: return norm_ * std::exp(-0.5 * r2 / (sigma_ * sigma_));
    case KernelType::heaviside: return norm_;
    case KernelType::lucy: {
      const double u2 = r2 / (cutoff_ * cutoff_), u = std::sqrt(u2);
      return norm_ * (1.0 + u2 * (-6.0 + u * (8.0 - 3.0 * u)));
    }
  }
  return 0.0;
}

double Kernel::axial_integral(double s0, double s1, double q) const {
  if (s1 <= s0) return 0.0;
  switch (type_) {
    case KernelType::heaviside: return norm_ * (s1 - s0);
    case KernelType::gaussian: {
      const double a = 1.0 / (std::sqrt(2.0) * sigma_);
      return norm_ * std::exp(-0.5 * q / (sigma_ * sigma_)) * std::sqrt(pi / 2.0) * sigma_ *
             (std::erf(a * s1) - std::erf(a * s0));
    }
    case KernelType::lucy: {
      // phi(r)/norm = 1 - 6 r^2/c^2 + 8 r^3/c^3 - 3 r^4/c^4 with r^2 = s^2 + q. The r^3 term:
      // int R^3 ds = s R^3/4 + 3 q s R/8 + 3 q^2/8 asinh(s/sqrt(q)), R = sqrt(s^2 + q); the asinh
      // difference is taken as one log of |s| + R (no cancellation for s < 0).
      const double c2 = cutoff_ * cutoff_;
      auto even = [&](double s) {
        const double s2 = s * s;
        const double r2 = s * (s2 / 3.0 + q);
        const double r4 = s * (s2 * s2 / 5.0 + 2.0 * q * s2 / 3.0 + q * q);
        return s - 6.0 * r2 / c2 - 3.0 * r4 / (c2 * c2);
      };
      const double r0 = std::sqrt(s0 * s0 + q), r1 = std::sqrt(s1 * s1 + q);
      double r3 = 0.25 * (s1 * r1 * r1 * r1 - s0 * r0 * r0 * r0) + 0.375 * q * (s1 * r1 - s0 * r0);
      if (q > 1e-24 * c2) {  // below, the q^2 term is < 1e-48 c^4: drop it (avoids 0 * inf)
        const double a0 = std::abs(s0) + r0, a1 = std::abs(s1) + r1;
        const double asinh_difference =
            s0 >= 0.0 ? std::log(a1 / a0) : (s1 <= 0.0 ? std::log(a0 / a1) : std::log(a1 * a0 / q));
        r3 += 0.375 * q * q * asinh_difference;
      }
      return norm_ * (even(s1) - even(s0) + 8.0 * r3 / (c2 * cutoff_));
    }
  }
  return 0.0;
}

double Kernel::line_integral(const Vec3& d, const Vec3& l) const {
  const double length = l.norm();
  if (length <= 1e-12 * cutoff_) return value(d.squaredNorm());
  const Vec3 axis = l / length;
  const double p = d.dot(axis);                          // along the segment, from its start
  const double q = std::max(0.0, d.squaredNorm() - p * p);  // squared distance from the line
  const double h2 = cutoff_ * cutoff_ - q;
  if (h2 <= 0.0) return 0.0;
  const double h = std::sqrt(h2);
  // Segment points start + t axis, t in [0, length]; s = t - p is the offset from the foot point.
  const double s0 = std::max(-p, -h), s1 = std::min(length - p, h);
  return axial_integral(s0, s1, q) / length;
}

}  // namespace mm::coarse
