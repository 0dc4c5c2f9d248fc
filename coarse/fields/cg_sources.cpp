#include "coarse/fields/cg_sources.hpp"

#include "coarse/trajectory/contact_network.hpp"

#include <cmath>
#include <fmt/format.h>
#include <numbers>
#include <stdexcept>
#include <unordered_map>

namespace mm::coarse {

RattlerMode parse_rattler_mode(const std::string& name) {
  if (name == "none") return RattlerMode::none;
  if (name == "once") return RattlerMode::once;
  if (name == "iterative") return RattlerMode::iterative;
  throw std::invalid_argument("rattler mode `" + name + "`: expected none, once or iterative");
}

namespace {

struct ResolvedContact {
  std::size_t i, j;
  Vec3 branch;
};

void check_box(const Snapshot& s) {
  const Box& b = s.box;
  if (b.triclinic()) throw std::runtime_error(s.source + ": coarse-graining needs an orthogonal box");
  for (int a = 0; a < 3; ++a)
    if (!b.periodic[a])
      throw std::runtime_error(fmt::format("{}: axis {} is not periodic; the fields need a periodic box",
                                           s.source, "xyz"[a]));
  if (!b.lo.allFinite() || !b.hi.allFinite() || !((b.hi - b.lo).minCoeff() > 0.0))
    throw std::runtime_error(s.source + ": box lengths must be positive and finite");
}

// Rattler removal as asked; the iterative criterion is the k-core of contact_network.hpp.
std::vector<char> remove_rattlers(std::size_t n, const std::vector<ResolvedContact>& contacts,
                                  RattlerMode mode, int min_contacts) {
  std::vector<char> alive(n, 1);
  if (mode == RattlerMode::none) return alive;
  std::vector<std::uint32_t> ci, cj;
  ci.reserve(contacts.size());
  cj.reserve(contacts.size());
  for (const auto& c : contacts) {
    ci.push_back(static_cast<std::uint32_t>(c.i));
    cj.push_back(static_cast<std::uint32_t>(c.j));
  }
  if (mode == RattlerMode::iterative) {
    const std::vector<char> rattler = iterative_rattlers(n, ci, cj, min_contacts);
    for (std::size_t q = 0; q < n; ++q) alive[q] = !rattler[q];
    return alive;
  }
  const std::vector<std::uint32_t> count = contact_counts(n, ci, cj);
  for (std::size_t q = 0; q < n; ++q) alive[q] = static_cast<int>(count[q]) >= min_contacts;
  return alive;
}

}  // namespace

CgSources make_cg_sources(const Snapshot& s, RattlerMode rattlers, int min_contacts) {
  check_box(s);
  const Particles& p = s.particles;
  const std::size_t n = p.size();
  if (p.radius.size() != n || p.mass.size() != n)
    throw std::runtime_error(fmt::format("{}: {} positions but {} radii and {} masses", s.source, n,
                                         p.radius.size(), p.mass.size()));
  if (p.has_velocity() && p.velocity.size() != n)
    throw std::runtime_error(fmt::format("{}: {} positions but {} velocities", s.source, n, p.velocity.size()));
  if (!p.id.empty() && p.id.size() != n)
    throw std::runtime_error(fmt::format("{}: {} positions but {} ids", s.source, n, p.id.size()));

  CgSources out;
  out.box = s.box;
  const Vec3 lo = s.box.lo, len = s.box.lengths();
  out.position.resize(n);
  double radius_sum = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3& x = p.position[k];
    if (!x.allFinite() || !std::isfinite(p.radius[k]) || !(p.radius[k] >= 0.0) ||
        !std::isfinite(p.mass[k]) || (p.has_velocity() && !p.velocity[k].allFinite()))
      throw std::runtime_error(fmt::format("{}: particle {} has a non-finite or negative value", s.source,
                                           p.id.empty() ? std::int64_t(k) : p.id[k]));
    Vec3 w = x;
    for (int a = 0; a < 3; ++a) {
      w[a] = lo[a] + len[a] * ((x[a] - lo[a]) / len[a] - std::floor((x[a] - lo[a]) / len[a]));
      if (w[a] >= lo[a] + len[a]) w[a] = lo[a];  // the floor's round-off at the upper face
    }
    out.position[k] = w;
    radius_sum += p.radius[k];
  }
  out.mean_radius = n ? radius_sum / n : 0.0;

  // Resolve contacts to indices and branch vectors.
  std::vector<ResolvedContact> resolved;
  std::vector<Vec3> force;
  if (s.contacts) {
    const Contacts& c = *s.contacts;
    const std::size_t m = c.size();
    if (c.id_j.size() != m || c.force.size() != m || (!c.branch.empty() && c.branch.size() != m))
      throw std::runtime_error(fmt::format("{}: contact columns have different lengths", s.source));
    std::unordered_map<std::int64_t, std::size_t> index;
    index.reserve(n);
    for (std::size_t k = 0; k < n; ++k) index.emplace(p.id.empty() ? std::int64_t(k) : p.id[k], k);
    resolved.reserve(m);
    for (std::size_t k = 0; k < m; ++k) {
      const auto a = index.find(c.id_i[k]), b = index.find(c.id_j[k]);
      if (a == index.end() || b == index.end())
        throw std::runtime_error(fmt::format("{}: contact {} names unknown particle {}", s.source, k,
                                             a == index.end() ? c.id_i[k] : c.id_j[k]));
      Vec3 l = c.branch.empty() ? s.box.minimum_image(p.position[a->second] - p.position[b->second])
                                : c.branch[k];
      if (!l.allFinite() || !c.force[k].allFinite())
        throw std::runtime_error(fmt::format("{}: contact {} has a non-finite force or branch", s.source, k));
      for (int ax = 0; ax < 3; ++ax)
        if (std::abs(l[ax]) > 0.5 * len[ax] * (1.0 + 1e-12))
          throw std::runtime_error(fmt::format(
              "{}: contact {} branch vector exceeds half the box along {}", s.source, k, "xyz"[ax]));
      resolved.push_back({a->second, b->second, l});
      force.push_back(c.force[k]);
    }
  }

  const std::vector<char> alive = remove_rattlers(n, resolved, rattlers, min_contacts);
  std::vector<int> count_all(n, 0), count(n, 0);
  std::vector<std::array<double, 6>> fabric(n, std::array<double, 6>{});
  for (const auto& c : resolved) {
    ++count_all[c.i], ++count_all[c.j];
    if (!alive[c.i] || !alive[c.j]) continue;
    ++count[c.i], ++count[c.j];
    ++out.stats.kept_contacts;
    const double len2 = c.branch.squaredNorm();
    if (len2 <= 0.0) continue;  // coincident centres: no normal
    for (int t = 0; t < 6; ++t) {
      const double nn = c.branch[field_sums::sym_a[t]] * c.branch[field_sums::sym_b[t]] / len2;
      fabric[c.i][t] += nn, fabric[c.j][t] += nn;
    }
  }
  ContactStatistics& st = out.stats;
  st.particles = n;
  st.contacts = resolved.size();
  st.coordination = n ? 2.0 * double(resolved.size()) / n : 0.0;
  std::size_t m4 = 0;
  for (std::size_t k = 0; k < n; ++k) {
    st.kept_particles += alive[k];
    if (count_all[k] >= 4) ++st.particles_4, m4 += count_all[k];
  }
  st.coordination_4 = st.particles_4 ? double(m4) / st.particles_4 : 0.0;

  out.particle.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    auto& q = out.particle[k];
    q.fill(0.0);
    const double m = p.mass[k], r = p.radius[k];
    const double vol = 4.0 / 3.0 * std::numbers::pi * r * r * r;
    q[field_sums::mass] = m;
    q[field_sums::volume] = vol;
    if (p.has_velocity()) {
      const Vec3& v = p.velocity[k];
      for (int a = 0; a < 3; ++a) q[field_sums::momentum + a] = m * v[a];
      for (int t = 0; t < 6; ++t)
        q[field_sums::kinetic + t] = m * v[field_sums::sym_a[t]] * v[field_sums::sym_b[t]];
    }
    if (!alive[k]) continue;  // rattlers carry no number, contacts or fabric
    q[field_sums::number] = 1.0;
    q[field_sums::contact_number] = count[k];
    for (int t = 0; t < 6; ++t) {
      q[field_sums::fabric + t] = fabric[k][t];
      q[field_sums::volume_fabric + t] = vol * fabric[k][t];
    }
  }

  out.segment_start.reserve(resolved.size());
  for (std::size_t k = 0; k < resolved.size(); ++k) {
    const auto& c = resolved[k];
    out.segment_start.push_back(out.position[c.j]);
    out.segment.push_back(c.branch);
    std::array<double, 9> fl;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) fl[3 * a + b] = force[k][a] * c.branch[b];
    out.contact.push_back(fl);
  }
  return out;
}

void set_cell_volumes(CgSources& sources, const std::vector<double>& cell_volume) {
  if (cell_volume.size() != sources.particle.size())
    throw std::runtime_error(fmt::format("{} cell volumes for {} particles", cell_volume.size(),
                                         sources.particle.size()));
  for (std::size_t k = 0; k < cell_volume.size(); ++k) {
    if (!(cell_volume[k] >= 0.0) || !std::isfinite(cell_volume[k]))
      throw std::runtime_error(fmt::format("cell volume {} of particle {} is not a volume", cell_volume[k], k));
    sources.particle[k][field_sums::cell_volume] = cell_volume[k];
  }
}

}  // namespace mm::coarse
