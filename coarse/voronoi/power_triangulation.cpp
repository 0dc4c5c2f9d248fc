// The only translation unit of micromacro that includes CGAL (it is slow to compile): builds the
// regular triangulation and hands its tetrahedra to CellSums (power_geometry.cpp).
#include "coarse/voronoi/power_triangulation.hpp"

#include "coarse/voronoi/periodic_power_filter.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Periodic_3_regular_triangulation_3.h>
#include <CGAL/Periodic_3_regular_triangulation_traits_3.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Regular_triangulation_cell_base_3.h>
#include <CGAL/Regular_triangulation_vertex_base_3.h>
#include <CGAL/Spatial_sort_traits_adapter_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <CGAL/property_map.h>
#include <CGAL/spatial_sort.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_map>

namespace mm::coarse::power {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;

namespace p3 {
// Vertex info with a defined default: CGAL creates vertices (reinserting hidden points) that
// we never see being created. -1 marks a dummy point, -2 a vertex not yet identified.
struct Particle {
  int index = -2;
};
using BaseGt = CGAL::Periodic_3_regular_triangulation_traits_3<K>;
// CGAL's traits with a static filter in front of the power test with offsets
// (periodic_power_filter.hpp); CGAL's exact filtered predicate decides what it cannot.
class Gt : public BaseGt {
 public:
  using BaseGt::BaseGt;
  class Power_side_of_oriented_power_sphere_3 {
   public:
    using result_type = CGAL::Oriented_side;
    explicit Power_side_of_oriented_power_sphere_3(const Gt* gt) : gt_(gt) {}
    // Every other form (fewer points, no offsets): CGAL's.
    template <class... Args>
    result_type operator()(const Args&... args) const {
      return gt_->BaseGt::power_side_of_oriented_power_sphere_3_object()(args...);
    }
    result_type operator()(const Weighted_point_3& p, const Weighted_point_3& q, const Weighted_point_3& r,
                           const Weighted_point_3& s, const Weighted_point_3& t, const Offset& op,
                           const Offset& oq, const Offset& or_, const Offset& os, const Offset& ot) const {
      const Iso_cuboid_3& d = gt_->get_domain();
      // The filter translates by o * L from a domain starting at 0 (ours always does).
      if (d.xmin() == 0 && d.ymin() == 0 && d.zmin() == 0) {
        const double length[3] = {d.xmax(), d.ymax(), d.zmax()};
        const int side = power::periodic_power_side_filter(p, q, r, s, t, op, oq, or_, os, ot, length);
        if (side != power::kPowerSideUndecided) return static_cast<result_type>(side);
      }
      return gt_->BaseGt::power_side_of_oriented_power_sphere_3_object()(p, q, r, s, t, op, oq, or_, os, ot);
    }

   private:
    const Gt* gt_;
  };
  Power_side_of_oriented_power_sphere_3 power_side_of_oriented_power_sphere_3_object() const {
    return Power_side_of_oriented_power_sphere_3(this);
  }
};
using VbDS = CGAL::Periodic_3_triangulation_ds_vertex_base_3<>;
using Vb = CGAL::Triangulation_vertex_base_with_info_3<Particle, Gt,
                                                       CGAL::Regular_triangulation_vertex_base_3<Gt, VbDS>>;
using CbDS = CGAL::Periodic_3_triangulation_ds_cell_base_3<>;
using Cb = CGAL::Regular_triangulation_cell_base_3<Gt, CbDS>;
using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb>;
using Triangulation = CGAL::Periodic_3_regular_triangulation_3<Gt, Tds>;
}  // namespace p3

namespace r3 {
using Vb = CGAL::Triangulation_vertex_base_with_info_3<int, K, CGAL::Regular_triangulation_vertex_base_3<K>>;
// Hidden points need not be kept: a particle without a vertex is hidden, that is all we ask.
using Cb = CGAL::Regular_triangulation_cell_base_3<K, CGAL::Triangulation_cell_base_3<K>, CGAL::Discard_hidden_points>;
using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb>;
using Triangulation = CGAL::Regular_triangulation_3<K, Tds>;
}  // namespace r3

Vec3 to_vec(const K::Point_3& p) { return {p.x(), p.y(), p.z()}; }

struct CoordinateHash {
  std::size_t operator()(const std::array<double, 3>& x) const {
    std::size_t h = 0;
    for (double c : x) h = h * 1000003u ^ std::hash<double>{}(c);
    return h;
  }
};

// CGAL's is_large_point_set strategy, with one scan of the hidden points instead of CGAL 5.5's
// scan of every cell for each of the 288 dummies (a third of the time for 5000 spheres): dummy
// points that form a 1-sheeted covering, the spatially sorted particles, then the dummies out.
void insert_after_dummies(const std::vector<p3::Gt::Weighted_point_3>& points, p3::Triangulation& tr) {
  using Vertex_handle = p3::Triangulation::Vertex_handle;
  std::unordered_map<std::array<double, 3>, int, CoordinateHash> dummy;
  for (Vertex_handle v : tr.insert_dummy_points()) {
    v->info().index = -1;
    const auto& p = v->point().point();
    dummy.emplace(std::array<double, 3>{p.x(), p.y(), p.z()}, 0);
  }
  auto is_dummy = [&](const p3::Gt::Weighted_point_3& w) {
    return w.weight() == 0 && dummy.count({w.x(), w.y(), w.z()}) > 0;
  };
  std::vector<std::size_t> order(points.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::vector<K::Point_3> bare(points.size());
  for (std::size_t i = 0; i < bare.size(); ++i) bare[i] = points[i].point();
  using Map = CGAL::Pointer_property_map<K::Point_3>::type;
  CGAL::spatial_sort(order.begin(), order.end(), CGAL::Spatial_sort_traits_adapter_3<K, Map>(CGAL::make_property_map(bare)));
  p3::Triangulation::Cell_handle hint;
  for (std::size_t i : order) {
    const Vertex_handle v = tr.insert(points[i], hint);
    if (v != Vertex_handle()) {
      v->info().index = 0;  // a particle; which one is set from the coordinates afterwards
      hint = v->cell();
    }
  }
  auto purge_hidden_dummies = [&] {
    for (auto c = tr.cells_begin(); c != tr.cells_end(); ++c)
      for (auto it = c->hidden_points_begin(); it != c->hidden_points_end();) {
        const auto next = std::next(it);
        if (is_dummy(*it)) c->unhide_point(it);
        it = next;
      }
  };
  purge_hidden_dummies();
  // Removing a dummy reinserts the points it hid and may hide another dummy: look afresh each time.
  for (;;) {
    Vertex_handle left;
    for (auto v = tr.vertices_begin(); v != tr.vertices_end() && left == Vertex_handle(); ++v)
      if (v->info().index == -1) left = v;
    if (left == Vertex_handle()) break;
    tr.remove(left);
    if (!tr.is_1_cover()) break;  // the caller sees the leftover dummies and falls back
  }
  purge_hidden_dummies();
}

// Inserts the particles, with the dummy-point start (large_point_set) or CGAL's range insert
// without it, then gives every vertex (virtual copies included) its particle through its exact
// coordinates. False if a vertex is no particle: a dummy survived because the set cannot be
// 1-sheeted (CGAL's own range insert does the same on 400 random spheres); the caller falls back.
bool insert_periodic(const PeriodicPoints& pts, bool large_point_set, p3::Triangulation& tr) {
  const std::size_t n = pts.position.size();
  std::vector<p3::Gt::Weighted_point_3> points(n);
  std::unordered_map<std::array<double, 3>, int, CoordinateHash> index;
  index.reserve(2 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& x = pts.position[i];
    points[i] = p3::Gt::Weighted_point_3(K::Point_3(x.x(), x.y(), x.z()), pts.radius[i] * pts.radius[i]);
    const auto [it, fresh] = index.emplace(std::array<double, 3>{x.x(), x.y(), x.z()}, static_cast<int>(i));
    if (!fresh)
      throw std::runtime_error(fmt::format("particles {} and {} have the same centre", it->second, i));
  }
  if (large_point_set)
    insert_after_dummies(points, tr);
  else
    tr.insert(points.begin(), points.end(), false);
  for (auto v = tr.vertices_begin(); v != tr.vertices_end(); ++v) {
    const auto& p = tr.get_original_vertex(v)->point().point();
    const auto it = index.find({p.x(), p.y(), p.z()});
    if (it == index.end()) return false;  // a dummy point survived
    v->info().index = it->second;
  }
  return true;
}

}  // namespace

std::string triangulate_periodic(const PeriodicPoints& pts, CellSums& sums, bool accept_27_sheets) {
  const double L = pts.length.x();
  const p3::Triangulation::Iso_cuboid domain(0, 0, 0, L, L, L);
  p3::Triangulation tr(domain);
  // The dummy-point start pays off for large sets only; with few points CGAL stays 27-sheeted
  // anyway and removing 288 dummies there costs seconds. Below the threshold, automatic mode
  // leaves the work to the images method.
  const bool large = pts.position.size() >= kLargePointSet;
  if (!large && !accept_27_sheets) return {};
  if (!large || !insert_periodic(pts, true, tr) || !tr.is_1_cover()) {
    if (!accept_27_sheets) return {};
    // CGAL's other path: random points one by one in the 27-sheeted covering until it can be
    // 1-sheeted (possibly never: small N, big holes), then the sorted rest. Slower, never leaks.
    tr = p3::Triangulation(domain);
    if (!insert_periodic(pts, false, tr))
      throw std::logic_error("power cells: CGAL left a vertex that is not a particle");
  }
  const bool one_cover = tr.is_1_cover();
  // In the 27-sheeted covering the triangulation is of the 3L-torus holding 27 copies of every
  // point: the same periodic point set, hence the same cells. Only the original copies collect.
  // Every vertex, virtual copies included, was given its particle by insert_periodic.
  for (auto c = tr.cells_begin(); c != tr.cells_end(); ++c) {
    std::array<Vec3, 4> p;
    std::array<double, 4> w;
    std::array<int, 4> particle;
    std::array<bool, 4> owned;
    for (int k = 0; k < 4; ++k) {
      const auto v = c->vertex(k);
      const auto off = tr.get_offset(c, k);
      const auto& x = v->point().point();
      p[k] = Vec3(x.x() + L * off.x(), x.y() + L * off.y(), x.z() + L * off.z());
      particle[k] = v->info().index;  // every vertex, virtual copies included, was given its particle
      w[k] = pts.radius[particle[k]] * pts.radius[particle[k]];
      owned[k] = one_cover || !tr.is_virtual(v);
    }
    sums.add_tetrahedron(p, w, particle, owned);
  }
  return one_cover ? "1-sheeted" : "27-sheeted";
}

namespace {

struct Image {
  int particle;
  bool original;
};

// One attempt with images within `layer` of the box. Returns 0 when every cell is complete, else
// the layer that would suffice for the cells seen (infinity when some touch the hull).
double triangulate_images_once(const PeriodicPoints& pts, double layer, CellSums& sums) {
  const std::size_t n = pts.position.size();
  const Vec3 L = pts.length;
  constexpr double kUnknown = std::numeric_limits<double>::infinity();
  std::array<int, 3> reach;
  double candidates = 1.0;  // image offsets looped over per particle
  for (int a = 0; a < 3; ++a) {
    const double r = std::ceil(layer / L[a]);
    candidates *= 2.0 * r + 1.0;
    reach[a] = static_cast<int>(std::min(r, 1e6));
  }
  // Bounded work on any input (a long thin box with few particles is the worst honest case).
  if (candidates > 4096.0)
    throw std::runtime_error(fmt::format(
        "power cells: the box {} x {} x {} would need images up to {} box lengths away; "
        "refusing (too few particles for so elongated a box)", L.x(), L.y(), L.z(), layer / L.minCoeff()));
  std::vector<std::pair<K::Weighted_point_3, int>> points;
  std::vector<Image> images;
  points.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    for (int a = -reach[0]; a <= reach[0]; ++a)
      for (int b = -reach[1]; b <= reach[1]; ++b)
        for (int c = -reach[2]; c <= reach[2]; ++c) {
          const Vec3 y = pts.position[i] + Vec3(a * L.x(), b * L.y(), c * L.z());
          double out2 = 0.0;  // squared distance from the box
          for (int ax = 0; ax < 3; ++ax) {
            const double o = std::max({0.0, -y[ax], y[ax] - L[ax]});
            out2 += o * o;
          }
          if (out2 > layer * layer) continue;
          const double r = pts.radius[i];
          points.emplace_back(K::Weighted_point_3(K::Point_3(y.x(), y.y(), y.z()), r * r),
                              static_cast<int>(images.size()));
          images.push_back({static_cast<int>(i), a == 0 && b == 0 && c == 0});
        }
  r3::Triangulation tr;
  tr.insert(points.begin(), points.end());
  if (tr.dimension() < 3) return kUnknown;
  std::vector<char> incomplete(n, 0);
  for (auto c = tr.all_cells_begin(); c != tr.all_cells_end(); ++c) {
    if (tr.is_infinite(c)) {
      for (int k = 0; k < 4; ++k)
        if (!tr.is_infinite(c->vertex(k)))
          if (const Image& im = images[c->vertex(k)->info()]; im.original) incomplete[im.particle] = 1;
      continue;
    }
    std::array<Vec3, 4> p;
    std::array<double, 4> w;
    std::array<int, 4> particle;
    std::array<bool, 4> owned;
    for (int k = 0; k < 4; ++k) {
      const Image& im = images[c->vertex(k)->info()];
      p[k] = to_vec(c->vertex(k)->point().point());
      w[k] = c->vertex(k)->point().weight();
      particle[k] = im.particle;
      owned[k] = im.original;
    }
    sums.add_tetrahedron(p, w, particle, owned);
  }
  // A point y of cell i lies within R_i of x_i, so pi_i(y) <= R_i^2 - r_i^2, while an image
  // left out lies beyond `layer` from x_i: pi_j(y) > (layer - R_i)^2 - rmax^2. No such j can cut
  // the cell when (layer - R_i)^2 - rmax^2 >= R_i^2 - r_i^2.
  const double rmax = *std::max_element(pts.radius.begin(), pts.radius.end());
  double needed = 0.0;
  bool complete = true;
  for (std::size_t i = 0; i < n; ++i) {
    if (incomplete[i]) return kUnknown;
    if (!sums.present[i]) continue;  // hidden among a subset: hidden among all
    const double R = std::sqrt(sums.reach2[i]), ri = pts.radius[i];
    // The smallest layer passing the test for this cell as computed (a superset of the true one).
    const double enough_i = R + std::sqrt(std::max(0.0, R * R + rmax * rmax - ri * ri));
    needed = std::max(needed, enough_i);
    if (layer < enough_i) complete = false;
  }
  return complete ? 0.0 : needed;
}

}  // namespace

void triangulate_with_images(const PeriodicPoints& pts, CellSums& sums) {
  const std::size_t n = pts.position.size();
  const Vec3 L = pts.length;
  const double rmax = *std::max_element(pts.radius.begin(), pts.radius.end());
  // Images of i itself bound its cell by the box's Voronoi cell: R_i <= |L|/2, so this layer
  // always suffices.
  const double half_diagonal = 0.5 * L.norm();
  const double enough = half_diagonal + std::sqrt(half_diagonal * half_diagonal + rmax * rmax);
  const double spacing = std::cbrt(L.x() * L.y() * L.z() / static_cast<double>(n));
  // A dense packing needs about R + sqrt(R^2 + rmax^2) with R ~ one spacing; a retry costs a
  // whole triangulation, so start a little above.
  double layer = std::min(enough, 1.5 * spacing + 2.0 * rmax);
  for (;;) {
    CellSums attempt(sums.radius);
    const double needed = triangulate_images_once(pts, layer, attempt);
    if (needed == 0.0) {
      sums = std::move(attempt);
      return;
    }
    if (layer >= enough)
      throw std::logic_error("power cells: images up to the provable layer did not close every cell");
    layer = std::min(enough, std::isfinite(needed) ? std::max(1.05 * needed, 1.25 * layer) : 2.0 * layer);
  }
}

}  // namespace mm::coarse::power
