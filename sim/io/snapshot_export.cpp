#include "sim/io/snapshot_export.hpp"

namespace mm::sim {

coarse::Snapshot export_snapshot(const System& s, const std::vector<ContactRecord>* contacts,
                                 bool velocities) {
  coarse::Snapshot snap;
  snap.step = s.step_count();
  snap.time = s.time();
  const double L = s.box().length;
  snap.box.lo = coarse::Vec3::Zero();
  snap.box.hi = coarse::Vec3(L, L, L);
  const Particles& p = s.particles();
  const std::size_t n = p.size();
  coarse::Particles& q = snap.particles;
  // Particle i goes to row home[i]: every frame lists the particles in the input order.
  const std::vector<std::uint32_t>& h = p.home;
  q.id.resize(n);
  q.radius.resize(n);
  q.mass.resize(n);
  q.position.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    q.id[h[i]] = p.id[i];
    q.radius[h[i]] = p.radius[i];
    q.mass[h[i]] = p.mass[i];
    q.position[h[i]] = {p.x[i], p.y[i], p.z[i]};
  }
  if (velocities) {
    q.velocity.resize(n);
    for (std::size_t i = 0; i < n; ++i) q.velocity[h[i]] = {p.vx[i], p.vy[i], p.vz[i]};
    if (p.has_rotation()) {
      q.angular_velocity.resize(n);
      for (std::size_t i = 0; i < n; ++i) q.angular_velocity[h[i]] = {p.wx[i], p.wy[i], p.wz[i]};
    }
  }
  if (contacts) {
    coarse::Contacts c;
    const std::size_t m = contacts->size();
    for (auto* v : {&c.force, &c.force_normal, &c.force_tangential, &c.branch, &c.contact_point})
      v->resize(m);
    c.id_i.resize(m);
    c.id_j.resize(m);
    c.overlap.resize(m);
    c.delta_max.resize(m);
    for (std::size_t k = 0; k < m; ++k) {
      const ContactRecord& r = (*contacts)[k];
      c.id_i[k] = p.id[r.i];
      c.id_j[k] = p.id[r.j];
      const coarse::Vec3 fn(r.force_n[0], r.force_n[1], r.force_n[2]);
      const coarse::Vec3 ft(r.force_t[0], r.force_t[1], r.force_t[2]);
      const coarse::Vec3 l(r.branch[0], r.branch[1], r.branch[2]);
      c.force_normal[k] = fn;
      c.force_tangential[k] = ft;
      c.force[k] = fn + ft;
      c.branch[k] = l;
      // contact point: from x_j along the normal by a_j - delta/2, wrapped into the box
      const double dist = l.norm();
      coarse::Vec3 cp = coarse::Vec3(p.x[r.j], p.y[r.j], p.z[r.j]) +
                        l * ((p.radius[r.j] - 0.5 * r.overlap) / dist);
      for (int a = 0; a < 3; ++a) cp[a] -= L * std::floor(cp[a] / L);
      c.contact_point[k] = cp;
      c.overlap[k] = r.overlap;
      c.delta_max[k] = r.delta_max;
    }
    snap.contacts = std::move(c);
  }
  return snap;
}

}  // namespace mm::sim
