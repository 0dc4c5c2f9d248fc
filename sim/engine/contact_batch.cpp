#include "sim/engine/contact_batch.hpp"

#include <algorithm>
#include <cmath>

#include "sim/contact/luding_normal.hpp"
#include "sim/contact/tangential_spring.hpp"
#include "sim/engine/contact_find.hpp"
#include "sim/engine/contact_inputs.hpp"
#include "sim/engine/history_write.hpp"
#include "sim/engine/simd_clones.hpp"

namespace mm::sim {

namespace {

// The law's constants, in the form the one-pass loop computes them (same values, bit for bit):
// taken from the same objects it takes them from, the pair law's base and the tangential law.
struct LawConstants {
  double gamma_n, k1, k2hat, kc, star_per_a12, k2hat_minus_k1, k1_plus_kc, adhesive_linear;
  // Switches as doubles (1 or 0): the vectoriser selects on a double comparison, not on a bool.
  double current_k2;
  double kt, gamma_t, mu_s, mu_d, arm_shift, dt;
  double coulomb_total;

  LawConstants(const ContactParams& params, const LudingPairFactory& pair_law, const TangentialLaw& tangential,
               double step)
      : gamma_n(params.gamma_n),
        k1(pair_law.base.k1),
        k2hat(pair_law.base.k2hat),
        kc(pair_law.base.kc),
        star_per_a12(pair_law.star_per_a12),
        k2hat_minus_k1(k2hat - k1),
        k1_plus_kc(k1 + kc),
        adhesive_linear((k2hat + kc) / (k2hat - k1)),  // LudingPairLaw::delta_max_on_adhesive_branch
        current_k2(pair_law.base.update == AdhesiveUpdate::current_k2 ? 1.0 : 0.0),
        kt(tangential.kt),
        gamma_t(tangential.gamma_t),
        mu_s(tangential.mu_s),
        mu_d(tangential.mu_d),
        arm_shift(params.tangential_arm == TangentialArm::contact_point ? 0.5 : 0.0),
        dt(step),
        coulomb_total(tangential.normal == CoulombNormal::total ? 1.0 : 0.0) {}
};

// Pointers of pass 2: inputs are the block's contacts and the particles, outputs the block's
// arrays. Plain pointers, not the block: GCC does not vectorise the loop through the struct.
struct LawArrays {
  const std::uint64_t* j;
  const double *dx, *dy, *dz, *ai, *aj, *sliding_before;
  const double *vx, *vy, *vz, *wx, *wy, *wz;
  double *fx, *fy, *fz, *ti_x, *ti_y, *ti_z, *tj_x, *tj_y, *tj_z, *delta, *delta_max, *xi_x, *xi_y, *xi_z, *sliding;
  double *f_normal, *dashpot_n, *dashpot_t, *viscous, *slip, *virial;
};

// Pass 2, in three stages over the block, each a loop of its own: the normal force, the
// tangential velocity with the spring turned into the tangent plane, and the Coulomb test with
// the outputs. Each stage has one chain of square root and division; in one loop an iteration
// (16 contacts) held ~1200 instructions, more than the core keeps in flight, so the three chains
// ran one after the other (docs/performance.md, ninth round). Every branch of the one-pass loop is a
// select here, with the same arithmetic on each side, so the compiler runs 8 (AVX-512) or 4
// (AVX2) contacts per instruction; the indices are 64-bit so that AVX-512 takes 8 contacts per
// vector, not 16 in pairs of registers that spill. Cloned for those instruction sets and
// dispatched at load time: the default build runs anywhere.
//
// Before the stages, copy_contact_inputs puts v_i in tj, omega_i in ti, and the history before
// the step in delta_max and xi (contact_inputs.hpp). Between the stages, arrays that the last
// stage writes carry the intermediate values (the block stays in L1): fx/fy/fz the normal, tj the
// velocity difference v_i - v_j, ti the tangential velocity, xi the spring before the Coulomb
// test, f_normal the normal force.
template <bool Friction, bool Plastic, bool Budget>
MM_SIMD_CLONES void normal_stage(std::size_t n, const LawConstants& c, const LawArrays& a) {
  const std::uint64_t* __restrict J = a.j;
  const double* __restrict DX = a.dx;
  const double* __restrict DY = a.dy;
  const double* __restrict DZ = a.dz;
  const double* __restrict AI = a.ai;
  const double* __restrict AJ = a.aj;
  const double* __restrict vx = a.vx;
  const double* __restrict vy = a.vy;
  const double* __restrict vz = a.vz;
  double* __restrict FX = a.fx;
  double* __restrict FY = a.fy;
  double* __restrict FZ = a.fz;
  double* __restrict DVX = a.tj_x;  // in: v_i (copy_contact_inputs); out: v_i - v_j
  double* __restrict DVY = a.tj_y;
  double* __restrict DVZ = a.tj_z;
  double* __restrict FN = a.f_normal;
  double* __restrict DELTA = a.delta;
  double* __restrict DM = a.delta_max;
  double* __restrict DASH_N = a.dashpot_n;
  double* __restrict VISC = a.viscous;
  double* __restrict VIR = a.virial;
#pragma omp simd
  for (std::size_t q = 0; q < n; ++q) {
    const std::uint64_t j = J[q];
    const double dx = DX[q], dy = DY[q], dz = DZ[q];
    const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double inv_r = 1.0 / r;
    const double nx = dx * inv_r, ny = dy * inv_r, nz = dz * inv_r;
    const double ai = AI[q], aj = AJ[q];
    const double rsum = ai + aj;
    const double delta = rsum - r;
    const double dvx = DVX[q] - vx[j], dvy = DVY[q] - vy[j], dvz = DVZ[q] - vz[j];
    const double vn = dvx * nx + dvy * ny + dvz * nz;

    double f_hys;
    if constexpr (Plastic) {
      const double a12 = ai * aj / rsum;
      const double star = c.star_per_a12 * a12;
      const double slope = c.k2hat_minus_k1 / star;
      const double before = DM[q];  // in: before the step (copy_contact_inputs)
      const double loaded = delta > before ? (delta < star ? delta : star) : before;  // std::min
      const double k2v = loaded >= star ? c.k2hat : c.k1 + slope * loaded;
      const double f = k2v * delta - (k2v - c.k1) * loaded;
      const double f_adhesive = -c.kc * delta;
      // The history that puts (delta, -kc delta) on the un/reloading line (LudingPairLaw), by
      // either update. One division serves both (the divider bounds this stage), its operands
      // chosen by the update: each update's quotient has the bits of its own division.
      const bool current = c.current_k2 != 0.0;
      const double quotient = (current ? k2v + c.kc : c.k1_plus_kc * delta) / (current ? k2v - c.k1 : slope);
      const double m = quotient * delta;  // current k2: (k2 + kc) / (k2 - k1) * delta
      const double with_current_k2 = star < m ? star : m;
      const double linear = c.adhesive_linear * delta;
      const double half = 0.5 * delta;
      const double root = half + std::sqrt(half * half + quotient);  // consistent: (k1 + kc) delta / slope
      const double consistent = linear >= star ? star : root;
      const double on_branch = current ? with_current_k2 : consistent;
      const bool adhesive = f < f_adhesive;
      DM[q] = adhesive ? on_branch : loaded;
      f_hys = adhesive ? f_adhesive : f;
    } else {
      f_hys = c.k2hat * delta;
    }
    const double f_n = f_hys - c.gamma_n * vn;
    if constexpr (Budget) {
      DASH_N[q] = c.gamma_n * vn * vn;
      VISC[q] = c.gamma_n * vn * r;
    }
    if constexpr (Friction) {  // the later stages finish the contact
      FX[q] = nx;
      FY[q] = ny;
      FZ[q] = nz;
      DVX[q] = dvx;
      DVY[q] = dvy;
      DVZ[q] = dvz;
      FN[q] = f_n;
      DELTA[q] = delta;
    } else {
      const double fx = f_n * nx, fy = f_n * ny, fz = f_n * nz;
      FX[q] = fx;
      FY[q] = fy;
      FZ[q] = fz;
      if constexpr (Plastic && Budget) DELTA[q] = delta;  // only pass 3's plastic dissipation reads it
      VIR[q] = fx * dx + fy * dy + fz * dz;
    }
  }
}

// The relative tangential velocity at the contact, and the spring turned into the tangent plane
// at its old length (rotate_into_tangent_plane) and stretched by v_t dt.
MM_SIMD_CLONES void tangential_stage(std::size_t n, const LawConstants& c, const LawArrays& a) {
  const std::uint64_t* __restrict J = a.j;
  const double* __restrict AI = a.ai;
  const double* __restrict AJ = a.aj;
  const double* __restrict wx = a.wx;
  const double* __restrict wy = a.wy;
  const double* __restrict wz = a.wz;
  const double* __restrict NX = a.fx;
  const double* __restrict NY = a.fy;
  const double* __restrict NZ = a.fz;
  const double* __restrict DVX = a.tj_x;
  const double* __restrict DVY = a.tj_y;
  const double* __restrict DVZ = a.tj_z;
  const double* __restrict DELTA = a.delta;
  double* __restrict VTX = a.ti_x;
  double* __restrict VTY = a.ti_y;
  double* __restrict VTZ = a.ti_z;
  double* __restrict EX = a.xi_x;
  double* __restrict EY = a.xi_y;
  double* __restrict EZ = a.xi_z;
#pragma omp simd
  for (std::size_t q = 0; q < n; ++q) {
    const std::uint64_t j = J[q];
    const double nx = NX[q], ny = NY[q], nz = NZ[q];
    const double dvx = DVX[q], dvy = DVY[q], dvz = DVZ[q];
    const double ai = AI[q], aj = AJ[q], delta = DELTA[q];
    const double vi_arm = ai - c.arm_shift * delta, vj_arm = aj - c.arm_shift * delta;
    const double ax = vi_arm * VTX[q] + vj_arm * wx[j];  // VTX: omega_i (copy_contact_inputs)
    const double ay = vi_arm * VTY[q] + vj_arm * wy[j];
    const double az = vi_arm * VTZ[q] + vj_arm * wz[j];
    const double rx = dvx - (ay * nz - az * ny);
    const double ry = dvy - (az * nx - ax * nz);
    const double rz = dvz - (ax * ny - ay * nx);
    const double rn = rx * nx + ry * ny + rz * nz;
    const double vtx = rx - rn * nx, vty = ry - rn * ny, vtz = rz - rn * nz;
    const double sx = EX[q], sy = EY[q], sz = EZ[q];  // before the step (copy_contact_inputs)
    const double before2 = sx * sx + sy * sy + sz * sz;
    const double sn = sx * nx + sy * ny + sz * nz;
    const double px = sx - sn * nx, py = sy - sn * ny, pz = sz - sn * nz;
    const double after2 = px * px + py * py + pz * pz;
    const double scale = after2 > 0.0 ? std::sqrt(before2 / after2) : 1.0;
    const bool keep = before2 == 0.0;
    const bool rescale = after2 > 0.0;
    const double ex = keep ? sx : (rescale ? px * scale : px);
    const double ey = keep ? sy : (rescale ? py * scale : py);
    const double ez = keep ? sz : (rescale ? pz * scale : pz);
    VTX[q] = vtx;
    VTY[q] = vty;
    VTZ[q] = vtz;
    EX[q] = ex + vtx * c.dt;
    EY[q] = ey + vty * c.dt;
    EZ[q] = ez + vtz * c.dt;
  }
}

// The trial force and the Coulomb test (tangential_force), then the contact's force, torques,
// spring, state and energy terms.
template <bool Budget>
MM_SIMD_CLONES void coulomb_stage(std::size_t n, const LawConstants& c, const LawArrays& a) {
  const double* __restrict DX = a.dx;
  const double* __restrict DY = a.dy;
  const double* __restrict DZ = a.dz;
  const double* __restrict AI = a.ai;
  const double* __restrict AJ = a.aj;
  const double* __restrict SL0 = a.sliding_before;
  const double* __restrict FN = a.f_normal;
  const double* __restrict DELTA = a.delta;
  double* __restrict FX = a.fx;  // in: the normal; out: the force
  double* __restrict FY = a.fy;
  double* __restrict FZ = a.fz;
  double* __restrict TIx = a.ti_x;  // in: the tangential velocity; out: the torque on i
  double* __restrict TIy = a.ti_y;
  double* __restrict TIz = a.ti_z;
  double* __restrict TJx = a.tj_x;
  double* __restrict TJy = a.tj_y;
  double* __restrict TJz = a.tj_z;
  double* __restrict XIx = a.xi_x;  // in: the trial spring; out: the spring
  double* __restrict XIy = a.xi_y;
  double* __restrict XIz = a.xi_z;
  double* __restrict SL = a.sliding;
  double* __restrict DASH_T = a.dashpot_t;
  double* __restrict SLIP = a.slip;
  double* __restrict VIR = a.virial;
#pragma omp simd
  for (std::size_t q = 0; q < n; ++q) {
    const double nx = FX[q], ny = FY[q], nz = FZ[q];
    const double vtx = TIx[q], vty = TIy[q], vtz = TIz[q];
    const double ex = XIx[q], ey = XIy[q], ez = XIz[q];
    const double f_n = FN[q], delta = DELTA[q];
    double tx = -c.kt * ex - c.gamma_t * vtx;
    double ty = -c.kt * ey - c.gamma_t * vty;
    double tz = -c.kt * ez - c.gamma_t * vtz;
    const double repulsive = f_n + c.kc * delta;
    const double limit_normal = c.coulomb_total != 0.0 ? std::fabs(f_n) : (repulsive > 0.0 ? repulsive : 0.0);
    const double f2 = tx * tx + ty * ty + tz * tz;
    const double was_sliding = SL0[q];  // 0 or 1, copied by pass 1: the vectoriser takes no byte gathers
    const double limit = (was_sliding != 0.0 ? c.mu_d : c.mu_s) * limit_normal;
    const bool slides = f2 > limit * limit;
    const double s = c.mu_d * limit_normal / std::sqrt(f2);
    const double gx = tx * s, gy = ty * s, gz = tz * s;
    const double trial2 = ex * ex + ey * ey + ez * ez;
    const double hx = -(gx + c.gamma_t * vtx) / c.kt;
    const double hy = -(gy + c.gamma_t * vty) / c.kt;
    const double hz = -(gz + c.gamma_t * vtz) / c.kt;
    if constexpr (Budget) {
      SLIP[q] = slides ? 0.5 * c.kt * (trial2 - (hx * hx + hy * hy + hz * hz)) : 0.0;
      DASH_T[q] = c.gamma_t * (vtx * vtx + vty * vty + vtz * vtz);
    }
    tx = slides ? gx : tx;
    ty = slides ? gy : ty;
    tz = slides ? gz : tz;
    XIx[q] = slides ? hx : ex;
    XIy[q] = slides ? hy : ey;
    XIz[q] = slides ? hz : ez;
    SL[q] = slides ? 1.0 : 0.0;
    const double fx = f_n * nx + tx, fy = f_n * ny + ty, fz = f_n * nz + tz;
    // Torques about each centre: both contact arms point against the tangential force.
    const double nxf_x = ny * tz - nz * ty, nxf_y = nz * tx - nx * tz, nxf_z = nx * ty - ny * tx;
    const double li = AI[q] - 0.5 * delta, lj = AJ[q] - 0.5 * delta;
    TIx[q] = li * nxf_x;
    TIy[q] = li * nxf_y;
    TIz[q] = li * nxf_z;
    TJx[q] = lj * nxf_x;
    TJy[q] = lj * nxf_y;
    TJz[q] = lj * nxf_z;
    FX[q] = fx;
    FY[q] = fy;
    FZ[q] = fz;
    VIR[q] = fx * DX[q] + fy * DY[q] + fz * DZ[q];
  }
}

template <bool Friction, bool Plastic, bool Budget>
void contact_law(std::size_t n, const LawConstants& c, const LawArrays& a) {
  normal_stage<Friction, Plastic, Budget>(n, c, a);
  if constexpr (Friction) {
    tangential_stage(n, c, a);
    coulomb_stage<Budget>(n, c, a);
  }
}

// Fills the block's contact list up to a multiple of 8 with a harmless contact (the last
// contact's row particle and entry, or particle 0 and entry 0 in an empty block; neighbour 0; a
// unit branch vector) and returns that count. Pass 2 then runs whole vectors only: its scalar and
// 4-wide remainder loops took a quarter of its time with ~65 contacts per block. The row and
// entry keep the last group in order for copy_contact_inputs. Pass 3 reads only the first n.
template <bool History>  // the law has history: pass 1 wrote the entries k
std::size_t pad_to_lanes(std::size_t n, ContactBatch& b) {
  const std::size_t padded = (n + 7) & ~std::size_t{7};
  const std::uint64_t row = n > 0 ? b.i[n - 1] : 0, entry = History && n > 0 ? b.k[n - 1] : 0;
  for (std::size_t q = n; q < padded; ++q) {
    b.i[q] = row;
    b.k[q] = entry;
    b.j[q] = 0;
    b.dx[q] = 1.0;
    b.dy[q] = b.dz[q] = 0.0;
    b.ai[q] = b.aj[q] = 1.0;
    b.sliding_before[q] = 0.0;
  }
  return padded;
}

// What pass 3 carries from block to block: the step's sums, in the order the one-pass loop adds
// them, and the row whose forces are still being summed (a row may go on in the next block).
struct ScatterState {
  double dashpot_power = 0.0, slip_dissipation = 0.0, viscous_virial = 0.0, virial_trace = 0.0;
  std::size_t row = 0;
  bool open = false;  // a row's sums are pending (they are zero when none is)
  double fxi = 0.0, fyi = 0.0, fzi = 0.0, txi = 0.0, tyi = 0.0, tzi = 0.0;
};

// After the last block: adds the pending row's sums to its particle. No later row touches that
// particle (the half list has j > i, rows in order), so adding it late gives the one-pass value.
template <bool Friction>
void finish_row(const ScatterState& s, const ForceTarget& out) {
  if (!s.open) return;
  if (out.defers(s.row)) {
    out.defer<Friction>(s.row, s.fxi, s.fyi, s.fzi, s.txi, s.tyi, s.tzi);
    return;
  }
  out.fx[s.row] += s.fxi;
  out.fy[s.row] += s.fyi;
  out.fz[s.row] += s.fzi;
  if constexpr (Friction) {
    out.tx[s.row] += s.txi;
    out.ty[s.row] += s.tyi;
    out.tz[s.row] += s.tzi;
  }
}

// Pass 3: forces, torques and the energy sums of the block's n contacts, serially in list order,
// summing exactly as the one-pass loop does (the history goes back to the list after it:
// history_write.hpp). Local __restrict pointers: through the target
// every force store could alias the block.
// Defers: a thread above the first, which may have to defer contributions (ForceTarget).
// Without SLP vectorisation: GCC 12 paired the row sums and the loads into 2-lane vectors, which
// took a load and a movhpd per pair and unpacks at each row change; the scalar loop is 12 % fewer
// samples here and the benchmark 2-3 % faster (docs/performance.md, fifteenth round). Clang 19
// leaves this loop scalar by itself.
// On 512 bytes: with every function on 64 bytes, where this one lands still moved the benchmark
// by 6-7 % (7.9 -> 8.4 s when a change elsewhere put it on 0x...b40 instead of 0x...500; perf:
// the samples went to the row change, the same code). 512 gave back 7.95 s (eighteenth round).
template <bool Friction, bool Plastic, bool Budget, bool Defers>
[[gnu::noinline, gnu::aligned(512), gnu::optimize("no-tree-slp-vectorize")]] void scatter_contacts(
    std::size_t n, const ContactBatch& __restrict b, const NeighborList& list, const LudingPairFactory& pair_law,
    const ForceTarget& out, ScatterState& state) {
  if (n == 0) return;
  double* __restrict fx = out.fx;
  double* __restrict fy = out.fy;
  double* __restrict fz = out.fz;
  double* __restrict tx = out.tx;
  double* __restrict ty = out.ty;
  double* __restrict tz = out.tz;
  const double* __restrict delta_max = list.delta_max.data();
  const std::uint16_t* __restrict first = out.first;
  const std::uint16_t thread = out.thread;
  ScatterState s = state;
  // A row carried over from the last block goes on here, or the loop's row change finishes it.
  std::size_t current = s.open ? s.row : b.i[0];
  double fxi = s.fxi, fyi = s.fyi, fzi = s.fzi, txi = s.txi, tyi = s.tyi, tzi = s.tzi;
  for (std::size_t q = 0; q < n; ++q) {
    const std::size_t i = b.i[q];
    const std::uint64_t j = b.j[q];
    if (i != current) {
      if (Defers && out.defers(current)) {
        out.defer<Friction>(current, fxi, fyi, fzi, txi, tyi, tzi);
      } else {
        fx[current] += fxi;
        fy[current] += fyi;
        fz[current] += fzi;
        if constexpr (Friction) {
          tx[current] += txi;
          ty[current] += tyi;
          tz[current] += tzi;
        }
      }
      fxi = fyi = fzi = txi = tyi = tzi = 0.0;
      current = i;
    }
    if constexpr (Plastic && Budget) {  // the list still holds delta_max before the step (write_history)
      const double before = delta_max[b.k[q]], after = b.delta_max[q];
      if (after != before) {
        const double ai = b.ai[q], aj = b.aj[q];
        s.slip_dissipation += pair_law(ai * aj / (ai + aj)).plastic_dissipation(b.delta[q], before, after);
      }
    }
    if constexpr (Budget) {
      s.dashpot_power += b.dashpot_n[q];
      s.viscous_virial -= b.viscous[q];
    }
    if constexpr (Friction) {
      if constexpr (Budget) {
        s.dashpot_power += b.dashpot_t[q];
        s.slip_dissipation += b.slip[q];
      }
      txi -= b.ti_x[q];
      tyi -= b.ti_y[q];
      tzi -= b.ti_z[q];
    }
    const double f_x = b.fx[q], f_y = b.fy[q], f_z = b.fz[q];
    fxi += f_x;
    fyi += f_y;
    fzi += f_z;
    if (Defers && first[j] < thread) {  // rare: only a thread's rows at the interface
      out.defer<Friction>(j, -f_x, -f_y, -f_z, Friction ? -b.tj_x[q] : 0.0, Friction ? -b.tj_y[q] : 0.0,
                          Friction ? -b.tj_z[q] : 0.0);
    } else {
      if constexpr (Friction) {
        tx[j] -= b.tj_x[q];
        ty[j] -= b.tj_y[q];
        tz[j] -= b.tj_z[q];
      }
      fx[j] -= f_x;
      fy[j] -= f_y;
      fz[j] -= f_z;
    }
    s.virial_trace += b.virial[q];
  }
  s.row = current;
  s.open = true;
  s.fxi = fxi;
  s.fyi = fyi;
  s.fzi = fzi;
  s.txi = txi;
  s.tyi = tyi;
  s.tzi = tzi;
  state = s;
}

}  // namespace

template <bool Friction, bool Plastic, bool Budget>
void batched_force_rows(std::size_t row_begin, std::size_t row_end, const Particles& p,
                        NeighborList& list, const PeriodicCube& box, const ContactParams& params,
                        double dt, bool prefetch, const std::uint32_t* row_of, const ForceTarget& out,
                        ThreadSums& sums, ContactBatch& b) {
  const double L = box.length, half = 0.5 * L;
  const LudingPairFactory pair_law(params);
  const LawConstants law(params, pair_law, TangentialLaw(params), dt);
  const LawArrays arrays{b.j, b.dx, b.dy, b.dz, b.ai, b.aj, b.sliding_before, p.vx.data(), p.vy.data(),
                         p.vz.data(), p.wx.data(), p.wy.data(), p.wz.data(), b.fx, b.fy, b.fz, b.ti_x, b.ti_y,
                         b.ti_z, b.tj_x, b.tj_y, b.tj_z, b.delta, b.delta_max, b.xi_x, b.xi_y, b.xi_z, b.sliding,
                         b.f_normal, b.dashpot_n, b.dashpot_t, b.viscous, b.slip, b.virial};
  ScatterState state;
  // Pass 1 in AVX-512 where the CPU has it: 8 entries per instruction, the same block bit for bit.
  const auto find = [avx512 = cpu_has_avx512_find()](bool ahead) {
    if (avx512)
      return ahead ? find_contacts_avx512<Friction, Plastic, true> : find_contacts_avx512<Friction, Plastic, false>;
    return ahead ? find_contacts_scalar<Friction, Plastic, true> : find_contacts_scalar<Friction, Plastic, false>;
  };
  const ContactInputs inputs{p.vx.data(),         p.vy.data(),     p.vz.data(),     p.wx.data(),
                             p.wy.data(),         p.wz.data(),     list.delta_max.data(), list.xi_x.data(),
                             list.xi_y.data(),    list.xi_z.data(), p.size(),       list.j.size()};
  const auto copy_inputs = cpu_has_avx512_inputs() ? copy_contact_inputs_avx512<Friction, Plastic>
                                                   : copy_contact_inputs_portable<Friction, Plastic>;
  // The history back to the list, from pass 1's masks: in AVX-512 8 entries per store.
  const auto write_history = [avx512 = cpu_has_avx512_history_write()] {
    if constexpr (Friction || Plastic)
      return avx512 ? write_history_avx512<Friction, Plastic> : write_history_portable<Friction, Plastic>;
    else
      return nullptr;
  }();
  const std::size_t entries = list.j.size();
  std::size_t contacts = 0;
  const std::uint32_t e_end = list.start[row_end];
  for (std::uint32_t e = list.start[row_begin]; e < e_end;) {
    const std::uint32_t block_end = e_end - e > ContactBatch::kEntries
                                        ? e + static_cast<std::uint32_t>(ContactBatch::kEntries)
                                        : e_end;
    const bool ahead = prefetch && block_end + kPrefetchAhead <= entries;
    const std::size_t n = find(ahead)(row_of, e, block_end, p, list, L, half, b);
    const std::size_t lanes = pad_to_lanes<Friction || Plastic>(n, b);
    copy_inputs(lanes, inputs, b);
    contact_law<Friction, Plastic, Budget>(lanes, law, arrays);
    if (out.thread == 0)  // thread 0 (and one thread) never defers
      scatter_contacts<Friction, Plastic, Budget, false>(n, b, list, pair_law, out, state);
    else
      scatter_contacts<Friction, Plastic, Budget, true>(n, b, list, pair_law, out, state);
    if constexpr (Friction || Plastic) write_history(e, block_end, b, list);
    contacts += n;
    e = block_end;
  }
  finish_row<Friction>(state, out);
  sums.dissipation += state.dashpot_power * dt + state.slip_dissipation;
  sums.viscous_virial += state.viscous_virial;
  sums.virial_trace += state.virial_trace;
  sums.contacts += contacts;
}

#define MM_BATCHED_FORCE_ROWS(F, P, B)                                                             \
  template void batched_force_rows<F, P, B>(std::size_t, std::size_t, const Particles&, NeighborList&, \
                                            const PeriodicCube&, const ContactParams&, double, bool, const std::uint32_t*, \
                                            const ForceTarget&, ThreadSums&, ContactBatch&);
MM_BATCHED_FORCE_ROWS(true, true, true)
MM_BATCHED_FORCE_ROWS(true, true, false)
MM_BATCHED_FORCE_ROWS(true, false, true)
MM_BATCHED_FORCE_ROWS(true, false, false)
MM_BATCHED_FORCE_ROWS(false, true, true)
MM_BATCHED_FORCE_ROWS(false, true, false)
MM_BATCHED_FORCE_ROWS(false, false, true)
MM_BATCHED_FORCE_ROWS(false, false, false)
#undef MM_BATCHED_FORCE_ROWS

}  // namespace mm::sim
