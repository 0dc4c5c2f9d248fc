#include "coarse/voronoi/power_cells.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "coarse/voronoi/power_triangulation.hpp"

namespace mm::coarse {

namespace {

std::string where(const Snapshot& s) { return s.source.empty() ? "snapshot" : s.source; }

// Checks the snapshot and maps the particles into [0, L)^3.
power::PeriodicPoints periodic_points(const Snapshot& s) {
  const Box& box = s.box;
  const Particles& p = s.particles;
  if (box.triclinic())
    throw std::runtime_error(fmt::format(
        "{}: power cells need an orthogonal box, this one is triclinic (xy={} xz={} yz={})",
        where(s), box.xy, box.xz, box.yz));
  for (int a = 0; a < 3; ++a)
    if (!box.periodic[a])
      throw std::runtime_error(fmt::format(
          "{}: power cells need a box periodic along x, y and z; axis {} is not periodic", where(s), "xyz"[a]));
  const Vec3 L = box.lengths();
  if (!(L.minCoeff() > 0.0) || !L.allFinite())
    throw std::runtime_error(fmt::format("{}: box lengths {} {} {} are not positive", where(s), L.x(), L.y(), L.z()));
  const std::size_t n = p.size();
  if (n == 0) throw std::runtime_error(fmt::format("{}: no particles", where(s)));
  if (n > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::runtime_error(fmt::format("{}: {} particles is too many", where(s), n));
  if (p.radius.size() != n)
    throw std::runtime_error(fmt::format("{}: {} radii for {} particles", where(s), p.radius.size(), n));
  power::PeriodicPoints out;
  out.length = L;
  out.position.resize(n);
  out.radius = p.radius;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = p.radius[i];
    if (!(r >= 0.0) || !std::isfinite(r))
      throw std::runtime_error(fmt::format("{}: particle {} has radius {}", where(s), i, r));
    if (!(r < L.minCoeff()))
      throw std::runtime_error(fmt::format(
          "{}: particle {} has radius {}, not below the shortest box length {}", where(s), i, r, L.minCoeff()));
    if (!p.position[i].allFinite())
      throw std::runtime_error(fmt::format("{}: particle {} has a non-finite position", where(s), i));
    for (int a = 0; a < 3; ++a) {
      double x = std::fmod(p.position[i][a] - box.lo[a], L[a]);
      if (x < 0.0) x += L[a];
      if (x >= L[a]) x = 0.0;  // -tiny + L rounds to L
      out.position[i][a] = x;
    }
  }
  // Bit-identical centres make the vertex -> particle map ambiguous (and are no packing).
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  auto key = [&](std::size_t i) {
    const Vec3& x = out.position[i];
    return std::array<double, 3>{x.x(), x.y(), x.z()};
  };
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
  for (std::size_t k = 1; k < n; ++k)
    if (key(order[k]) == key(order[k - 1]))
      throw std::runtime_error(fmt::format("{}: particles {} and {} have the same centre", where(s),
                                           std::min(order[k], order[k - 1]), std::max(order[k], order[k - 1])));
  return out;
}

// Why CGAL's periodic triangulation cannot take these points, or empty if it can.
std::string periodic_refusal(const power::PeriodicPoints& pts) {
  const Vec3 L = pts.length;
  if (std::abs(L.x() - L.y()) > 1e-12 * L.x() || std::abs(L.x() - L.z()) > 1e-12 * L.x())
    return fmt::format("the box {} x {} x {} is not a cube", L.x(), L.y(), L.z());
  const double rmax = *std::max_element(pts.radius.begin(), pts.radius.end());
  // CGAL: 0 <= weight < L^2/64 (Periodic_3_regular_triangulation_3::insert precondition).
  if (!(rmax * rmax < L.x() * L.x() / 64.0))
    return fmt::format("the largest radius {} is not below L/8 = {}", rmax, L.x() / 8.0);
  return {};
}

}  // namespace

PowerCells compute_power_cells(const Snapshot& snapshot, PowerCellMethod method) {
  const power::PeriodicPoints pts = periodic_points(snapshot);
  const std::size_t n = pts.position.size();
  power::CellSums sums(pts.radius);
  PowerCells out;
  const std::string refusal = periodic_refusal(pts);
  if (method == PowerCellMethod::periodic && !refusal.empty())
    throw std::runtime_error(fmt::format(
        "{}: CGAL's periodic regular triangulation cannot be used: {}", where(snapshot), refusal));
  // automatic: the 27-sheeted covering costs 27 times the work; the images are cheaper then.
  std::string covering;
  if (method != PowerCellMethod::images && refusal.empty())
    covering = power::triangulate_periodic(pts, sums, method == PowerCellMethod::periodic);
  if (!covering.empty()) {
    out.method = "periodic " + covering;
  } else {
    power::triangulate_with_images(pts, sums);
    out.method = "images";
  }
  sums.finish();

  out.cell_volume.assign(n, 0.0);
  out.local_volume_fraction.assign(n, std::numeric_limits<double>::quiet_NaN());
  out.overlap_corrected_volume_fraction = out.local_volume_fraction;
  out.ball_volume_in_cell.assign(n, 0.0);
  out.neighbour_count.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!sums.present[i]) {
      ++out.hidden;
      continue;
    }
    const double r = pts.radius[i];
    const double ball = 4.0 / 3.0 * std::numbers::pi * r * r * r;
    out.cell_volume[i] = sums.volume[i];
    out.neighbour_count[i] = sums.faces[i];
    out.ball_volume_in_cell[i] = std::max(0.0, ball - sums.caps[i]);
    out.local_volume_fraction[i] = ball / sums.volume[i];
    out.overlap_corrected_volume_fraction[i] = out.ball_volume_in_cell[i] / sums.volume[i];
    const auto& planes = sums.cap_planes[i];
    bool exact = true;
    for (std::size_t a = 0; a < planes.size() && exact; ++a)
      for (std::size_t b = a + 1; b < planes.size() && exact; ++b)
        exact = !power::caps_intersect(r, planes[a], planes[b]);
    if (!exact) ++out.overlap_correction_inexact;
  }
  return out;
}

}  // namespace mm::coarse
