#pragma once
// Particle-gas coupling kernels (thesis ch. 2 §6, ch. 3 §6; DESIGN §2 steps
// 1, 2 and 4). Label family: dpm::coupling.
//
// Grids. The gas grid has nx x ny interior cells of dx x dy (cell (i, j),
// i = 1..nx, j = 1..ny, centre ((i - 1/2) dx, (j - 1/2) dy)); u lives on the
// vertical faces x = i dx of row j, v on the horizontal faces y = j dy of
// column i (core/gas_solver.hpp). Each quantity is interpolated from, and the
// reaction spread to, the grid of points it lives on, by the area weights of
// eqs 2.71-2.72 (laws/void_fraction.hpp, axis_weight):
//   eps, rho_g   cell centres   i = 1..nx,     j = 1..ny
//   u, dp/dx     u faces        i = 1..nx - 1, j = 1..ny
//   v, dp/dy     v faces        i = 1..nx,     j = 1..ny - 1
// The boundary faces (walls, influx, the top) carry prescribed or derived
// values that a source cannot change: their weight goes to the nearest inner
// face, so that every particle's weights sum to 1 on every grid and the
// momentum the particles lose is the momentum the gas receives.
//
// Determinism (DESIGN §4): the reaction is a gather. Particles are binned
// into the gas cells (stable order inside a cell), and each face sums the
// contributions of the particles in the cells around it in that order. The
// void fraction is summed in fixed point, as integers (per-thread rows on
// the host, atomics on a GPU), which do not depend on the order either
// (bin_and_deposit). No atomics on doubles; the same bits on any thread
// count and on a GPU.
#include <Kokkos_Core.hpp>

#include "binning.hpp"
#include "laws/drag.hpp"
#include "laws/lift.hpp"
#include "laws/void_fraction.hpp"
#include "particle_views.hpp"

namespace dpm {

// Geometry of the gas grid as the kernels see it.
struct CouplingGrid {
  int nx = 2, ny = 2;
  double dx = 1.0, dy = 1.0, inv_dx = 1.0, inv_dy = 1.0;
  double depth = 0.0;  // 3-D: the bed depth (cell volume dx dy depth); 2-D: 0 (virtual depth per particle, eq 3.12)

  // the axes (laws/void_fraction.hpp): centres and inner faces in x and y
  KOKKOS_INLINE_FUNCTION AxisWeight centre_x(double x) const { return centre_axis_weight(x, dx, inv_dx, nx); }
  KOKKOS_INLINE_FUNCTION AxisWeight centre_y(double y) const { return centre_axis_weight(y, dy, inv_dy, ny); }
  KOKKOS_INLINE_FUNCTION AxisWeight face_x(double x) const { return face_axis_weight(x, inv_dx, nx); }
  KOKKOS_INLINE_FUNCTION AxisWeight face_y(double y) const { return face_axis_weight(y, inv_dy, ny); }
  // area weights on the three grids (see the file header)
  KOKKOS_INLINE_FUNCTION GridWeights cell_weights(double x, double y) const {
    return grid_weights(centre_x(x), centre_y(y));
  }
  KOKKOS_INLINE_FUNCTION GridWeights u_weights(double x, double y) const {
    return grid_weights(face_x(x), centre_y(y));
  }
  KOKKOS_INLINE_FUNCTION GridWeights v_weights(double x, double y) const {
    return grid_weights(centre_x(x), face_y(y));
  }
  // the cell (i 1..nx, j 1..ny) that holds a coordinate; outside the box the
  // edge cell
  KOKKOS_INLINE_FUNCTION int cell_i(double x) const {
    return clamp_cell(static_cast<int>(::floor(x * inv_dx)) + 1, nx);
  }
  KOKKOS_INLINE_FUNCTION int cell_j(double y) const {
    return clamp_cell(static_cast<int>(::floor(y * inv_dy)) + 1, ny);
  }
  KOKKOS_INLINE_FUNCTION static int clamp_cell(int c, int n) { return c < 1 ? 1 : (c > n ? n : c); }
  // flat indices of the device fields
  KOKKOS_INLINE_FUNCTION int cell(int i, int j) const { return (j - 1) * nx + (i - 1); }   // i 1..nx, j 1..ny
  KOKKOS_INLINE_FUNCTION int uface(int i, int j) const { return (j - 1) * (nx + 1) + i; }  // i 0..nx, j 1..ny
  KOKKOS_INLINE_FUNCTION int vface(int i, int j) const { return j * nx + (i - 1); }        // i 1..nx, j 0..ny
  KOKKOS_INLINE_FUNCTION int node(int i, int j) const { return j * (nx + 1) + i; }         // i 0..nx, j 0..ny
  KOKKOS_INLINE_FUNCTION GridWeights node_weights(double x, double y) const {
    return grid_weights(axis_weight(x, 0.0, inv_dx, 0, nx), axis_weight(y, 0.0, inv_dy, 0, ny));
  }
  int nodes() const { return (nx + 1) * (ny + 1); }
  int cells() const { return nx * ny; }
  int ufaces() const { return (nx + 1) * ny; }
  int vfaces() const { return nx * (ny + 1); }
};

template <class Field>
KOKKOS_INLINE_FUNCTION double interpolate(const GridWeights& g, const Field& q) {
  return g.w[0][0] * q(g.i, g.j) + g.w[1][0] * q(g.i + 1, g.j) + g.w[1][1] * q(g.i + 1, g.j + 1) +
         g.w[0][1] * q(g.i, g.j + 1);
}

// Gas fields on the particles' memory space, copied from the host solver once
// per use (core/gas_coupling.hpp).
template <class Space>
struct GasFields {
  using mem = typename Space::memory_space;
  Kokkos::View<double*, mem> eps, rho;  // cells
  Kokkos::View<double*, mem> u, dpdx;   // u faces
  Kokkos::View<double*, mem> v, dpdy;   // v faces
  Kokkos::View<double*, mem> bu, su;  // u faces: implicit exchange coefficient (kg/(m^3 s)) and explicit source (N/m^3)
  Kokkos::View<double*, mem> bv, sv;  // v faces
  Kokkos::View<double*, mem>
      curl;  // grid nodes (i, j), i = 0..nx, j = 0..ny: gas vorticity dv/dx - du/dy (lift effects only)
  Kokkos::View<double*, mem> solid;  // cells: particle area (2-D) or volume (3-D) in the cell
  // (row, cell): the solid in units of 2^-50 of the cell, one row per chunk
  // of the binning (kernels/binning.hpp; bin_and_deposit); 0 between deposits
  Kokkos::View<unsigned long long**, Kokkos::LayoutRight, mem> solid_fixed;
  void allocate_curl(const CouplingGrid& g) { curl = decltype(curl)("dpm::coupling::curl", g.nodes()); }
  void allocate(const CouplingGrid& g) {
    eps = decltype(eps)("dpm::coupling::eps", g.cells());
    rho = decltype(rho)("dpm::coupling::rho", g.cells());
    solid = decltype(solid)("dpm::coupling::solid", g.cells());
    u = decltype(u)("dpm::coupling::u", g.ufaces());
    dpdx = decltype(dpdx)("dpm::coupling::dpdx", g.ufaces());
    bu = decltype(bu)("dpm::coupling::bu", g.ufaces());
    su = decltype(su)("dpm::coupling::su", g.ufaces());
    v = decltype(v)("dpm::coupling::v", g.vfaces());
    dpdy = decltype(dpdy)("dpm::coupling::dpdy", g.vfaces());
    bv = decltype(bv)("dpm::coupling::bv", g.vfaces());
    sv = decltype(sv)("dpm::coupling::sv", g.vfaces());
    solid_fixed = decltype(solid_fixed)("dpm::coupling::solid_fixed", bin_rows<Space>(), g.cells());
  }
  std::size_t bytes() const {
    return (eps.span() + rho.span() + solid.span() + u.span() + dpdx.span() + bu.span() + su.span() + v.span() +
            dpdy.span() + bv.span() + sv.span() + curl.span()) *
               sizeof(double) +
           solid_fixed.span() * sizeof(unsigned long long);
  }
};

// Steps 1 and 2a: the particles binned into the gas cells (cl, stable
// order inside a cell: kernels/binning.hpp) and the void fraction per gas
// cell: 2-D the exact disc-cell areas (eqs 3.5-3.7) converted by eq 3.8,
// 3-D the sphere-cell volumes of eqs 3.9-3.10 over the cell volume
// dx dy depth. Cells below `floor` are raised to it; the return value
// counts them. f.solid holds the particle area or volume of each cell.
//
// Each particle adds its share to the cells it overlaps, in the pass that
// bins it (one pass over the particles, no candidate search). The shares
// are summed as integers: a share is rounded to a multiple of 2^-50 of the
// cell's area (volume) and added to its chunk's row of sums (a plain add on
// the host, an integer atomic on a GPU: kernels/binning.hpp), and integer
// sums do not depend on their order, so the result is the same bits on any
// thread count and on a GPU (DESIGN §4: no floating-point atomics). The
// rounding is at most 4.4e-16 of the cell per share, below the round-off
// of a floating-point sum of the same shares; a cell can hold 16,384 times
// its own volume before the unsigned 64-bit sum would overflow (unsigned:
// Kokkos' atomics add it with one instruction, a signed long long with a
// compare-and-swap loop). The per-cell pass
// that orders each cell's particles turns the sums into void fractions and
// leaves the sums 0 for the next deposit. Four kernels in all.
constexpr double kSolidScale = 1125899906842624.0;  // 2^50
template <class Space, int D>
long bin_and_deposit(const ParticleViews<Space, D>& p, const CouplingGrid& g, double floor, GasFields<Space>& f,
                     CellList<Space>& cl) {
  const long n = p.size();
  const int nc = g.cells();
  size_cell_list(cl, n, nc);
  auto x = p.x;
  auto rad = p.radius;
  auto eps = f.eps;
  auto solid = f.solid;
  auto fixed = f.solid_fixed;
  auto cell_of = cl.cell_of;
  auto counts = cl.counts;
  auto start = cl.cell_start;
  auto sorted = cl.sorted;
  const BinChunks ch = bin_chunks<Space>(n);
  const CouplingGrid G = g;
  const double measure = D == 2 ? g.dx * g.dy : g.dx * g.dy * g.depth;  // of a cell
  const double to_fixed = kSolidScale / measure;
  Kokkos::parallel_for(
      "dpm::coupling::bin_and_shares", Kokkos::RangePolicy<Space>(0, ch.chunks), KOKKOS_LAMBDA(const long t) {
        // the row of sums of this chunk: a plain add on the host, an atomic on a GPU
        auto add = [&](int c, double share) {
          const unsigned long long q =
              static_cast<unsigned long long>(share * to_fixed + 0.5);  // share > 0: to nearest
          if (bins_in_chunks<Space>()) fixed(t, c) += q;
          else Kokkos::atomic_add(&fixed(0, c), q);
        };
        for (long ii = ch.lo(t); ii < ch.hi(t); ++ii) {
          const int a = static_cast<int>(ii);
          const double r = rad(a), px = x(a, 0), py = x(a, 1);
          const int c = G.cell(G.cell_i(px), G.cell_j(py));  // the bin: the cell of the centre
          cell_of(a) = c;
          bin_count<Space>(counts, t, c);
          // the cells the particle's bounding square touches (clamped: a
          // particle pressed beyond a wall counts in the edge cells)
          const int i0 = G.cell_i(px - r), i1 = G.cell_i(px + r), j0 = G.cell_j(py - r), j1 = G.cell_j(py + r);
          if (i1 - i0 <= 1 && j1 - j0 <= 1) {
            // at most one line x = i0 dx and one y = j0 dy crossed (a
            // particle smaller than the cells): the two or four shares at once
            const bool sx = i1 > i0, sy = j1 > j0;
            double sh[2][2];
            if (D == 2) disc_cross_areas(r, i0 * G.dx - px, j0 * G.dy - py, sx, sy, sh);
            else sphere_cross_volumes(r, i0 * G.dx - px, j0 * G.dy - py, sx, sy, sh);
            for (int q = 0; q <= (sy ? 1 : 0); ++q)
              for (int pp = 0; pp <= (sx ? 1 : 0); ++pp)
                if (sh[pp][q] > 0.0) add(G.cell(i0 + pp, j0 + q), sh[pp][q]);
            continue;
          }
          for (int j = j0; j <= j1; ++j)
            for (int i = i0; i <= i1; ++i) {
              // a particle larger than the cells: each cell's share by itself
              const double x0 = (i - 1) * G.dx, x1 = i * G.dx, y0 = (j - 1) * G.dy, y1 = j * G.dy;
              const double share = D == 2 ? disc_rectangle_area(r, px, py, x0, x1, y0, y1)
                                          : sphere_cell_volume(r, px, py, x0, x1, y0, y1);
              if (share > 0.0) add(G.cell(i, j), share);
            }
        }
      });
  bin_offsets(cl, nc);
  bin_slots(cl, ch);
  long clipped = 0;
  const int rows = static_cast<int>(fixed.extent(0));
  Kokkos::parallel_reduce(
      "dpm::coupling::order_and_void_fraction", Kokkos::RangePolicy<Space>(0, nc),
      KOKKOS_LAMBDA(const int c, long& clip) {
        order_cell(sorted, start(c), start(c + 1));
        clear_counts(counts, c);
        unsigned long long sum = 0;
        for (int t = 0; t < rows; ++t) {
          sum += fixed(t, c);
          fixed(t, c) = 0;
        }
        const double fraction = static_cast<double>(sum) / kSolidScale;
        solid(c) = fraction * measure;
        double e = D == 2 ? void_fraction_3d_from_2d(1.0 - fraction) : 1.0 - fraction;
        if (e < floor) {
          e = floor;
          ++clip;
        }
        eps(c) = e;
      },
      clipped);
  return clipped;
}

// Each particle's lower u and v points and upper fractions (axis_weight)
// and its reaction terms, kept by drag_coefficients in the binned order
// (entry e is particle cl.sorted(e)), so that spread_reaction reads the
// particles of a cell as one contiguous block: k(e) = (u i, u j, v i, v j),
// f(e) the matching fractions, r(e) = (K_a / V_a, v_a x, v_a y).
template <class Space>
struct FaceWeights {
  Kokkos::View<int* [4], typename Space::memory_space> k;
  Kokkos::View<double* [4], typename Space::memory_space> f;
  Kokkos::View<double* [3], typename Space::memory_space> r;
  void allocate(long n) {
    k = decltype(k)("dpm::coupling::face_points", n);
    f = decltype(f)("dpm::coupling::face_fractions", n);
    r = decltype(r)("dpm::coupling::reaction_terms", n);
  }
  std::size_t bytes() const { return k.span() * sizeof(int) + (f.span() + r.span()) * sizeof(double); }
};

// The weight of point (i, j) for a particle whose lower point is (ki, kj)
// with upper fractions fx, fy: the factor of grid_weights for that corner.
KOKKOS_INLINE_FUNCTION double face_weight(int ki, int kj, double fx, double fy, int i, int j) {
  const int a = i - ki, b = j - kj;
  if (a < 0 || a > 1 || b < 0 || b > 1) return 0.0;
  return (a ? fx : 1.0 - fx) * (b ? fy : 1.0 - fy);
}

struct GasLaws {
  double viscosity = 1.8e-5;  // mu_g, Pa s
  bool riser = false;         // the drag law: Ergun / Wen & Yu (eqs 2.67-2.70), or the riser's eq 7.2
  bool drag = true;           // the drag term of eq 2.66
  bool pressure = true;       // the -V_p grad p term of eq 2.66
};

// Volume of the particle (a sphere in both dimensions, as its mass) and the
// cell volume that turns its reaction force into a force per volume (eq 3.12
// in 2-D, dx dy depth in 3-D).
KOKKOS_INLINE_FUNCTION double particle_volume(double r) { return 4.0 / 3.0 * kPi * r * r * r; }
KOKKOS_INLINE_FUNCTION double reaction_volume(const CouplingGrid& g, double r) {
  return g.dx * g.dy * (g.depth > 0.0 ? g.depth : virtual_depth(2.0 * r));
}

// Step 2b: the drag coefficient of every particle, K_a = V_p beta/(1 - eps)
// (kg/s, eq 2.66), from eps, rho_g and u interpolated to its centre (the
// void fraction just deposited, the gas velocity of the last gas step), and
// the weights and reaction terms of FaceWeights in the order of cl (the
// binning of bin_and_deposit for the same positions).
template <class Space, int D>
void drag_coefficients(const ParticleViews<Space, D>& p, const CellList<Space>& cl, const CouplingGrid& g,
                       const GasLaws& laws, const GasFields<Space>& f,
                       const Kokkos::View<double*, typename Space::memory_space>& K, const FaceWeights<Space>& fw) {
  auto wk = fw.k;
  auto wf = fw.f;
  auto wr = fw.r;
  auto sorted = cl.sorted;
  auto x = p.x;
  auto vel = p.v;
  auto rad = p.radius;
  auto eps = f.eps;
  auto rho = f.rho;
  auto u = f.u;
  auto v = f.v;
  const CouplingGrid G = g;
  const double mu = laws.viscosity;
  const bool riser = laws.riser;
  Kokkos::parallel_for(
      "dpm::coupling::drag_coefficients", Kokkos::RangePolicy<Space>(0, p.size()), KOKKOS_LAMBDA(const long e) {
        const int a = sorted(e);
        const double px = x(a, 0), py = x(a, 1);
        // the four axes give the three grids' weights (cells: centres in
        // both directions, u: faces in x, v: faces in y)
        const AxisWeight cx = G.centre_x(px), cy = G.centre_y(py), fx = G.face_x(px), fy = G.face_y(py);
        const GridWeights wc = grid_weights(cx, cy);
        const double ea = interpolate(wc, [&](int i, int j) { return eps(G.cell(i, j)); });
        const double ra = interpolate(wc, [&](int i, int j) { return rho(G.cell(i, j)); });
        const double ua = interpolate(grid_weights(fx, cy), [&](int i, int j) { return u(G.uface(i, j)); });
        const double va = interpolate(grid_weights(cx, fy), [&](int i, int j) { return v(G.vface(i, j)); });
        // the face points and fractions for spread_reaction and gas_forces
        // (face_weight and grid_weights form the same products from them)
        wk(e, 0) = fx.k;
        wk(e, 1) = cy.k;
        wk(e, 2) = cx.k;
        wk(e, 3) = fy.k;
        wf(e, 0) = fx.f;
        wf(e, 1) = cy.f;
        wf(e, 2) = cx.f;
        wf(e, 3) = fy.f;
        const double vx = vel(a, 0), vy = vel(a, 1);
        double s2 = (ua - vx) * (ua - vx) + (va - vy) * (va - vy);
        if (D == 3) s2 += vel(a, D - 1) * vel(a, D - 1);  // the 2-D gas has no z velocity
        const double r = rad(a);
        const double slip = sqrt_(s2);
        const double k = particle_volume(r) * (riser ? riser_drag_factor(ea, slip, 2.0 * r, ra, mu)
                                                     : ergun_wen_yu_drag_factor(ea, slip, 2.0 * r, ra, mu));
        K(a) = k;
        wr(e, 0) = k / reaction_volume(G, r);
        wr(e, 1) = vx;
        wr(e, 2) = vy;
      });
}

// The sums of spread_reaction for one face (i, j): over the particles of
// the gas cells [ci0, ci1] x [cj0, cj1] (clamped to the grid), rows outer,
// in the binned order, b += w K_a/V_a and s += w K_a/V_a v_a[comp], w the
// face's weight from the particle's points and fractions in slots slot and
// slot + 1 of FaceWeights.
template <class Start, class WK, class WF, class WR>
KOKKOS_INLINE_FUNCTION void gather_face(const CouplingGrid& G, const Start& start, const WK& wk, const WF& wf,
                                        const WR& wr, int slot, int comp, int i, int j, int ci0, int ci1, int cj0,
                                        int cj1, double& b, double& s) {
  if (ci0 < 1) ci0 = 1;
  if (ci1 > G.nx) ci1 = G.nx;
  if (cj0 < 1) cj0 = 1;
  if (cj1 > G.ny) cj1 = G.ny;
  for (int cj = cj0; cj <= cj1; ++cj) {
    // the cells ci0..ci1 of a row are one block of entries
    const int e0 = start(G.cell(ci0, cj)), e1 = start(G.cell(ci1, cj) + 1);
    for (int e = e0; e < e1; ++e) {
      const double w = face_weight(wk(e, slot), wk(e, slot + 1), wf(e, slot), wf(e, slot + 1), i, j);
      if (w == 0.0) continue;
      const double k = w * wr(e, 0);
      b += k;
      s += k * wr(e, 1 + comp);
    }
  }
}

// Step 2c: the reaction of the particles' drag on the gas faces (eq 3.11),
// split as in Kuipers et al. (ch. 3 §6.2): the gas feels
// -B_f (u_f - ubar_f) with the implicit coefficient B_f = sum_a w_af K_a / V_a
// and the explicit source S_f = sum_a w_af K_a v_a / V_a, w_af the area
// weight of face f for particle a and V_a its reaction volume (the terms
// drag_coefficients kept in fw). Gathered per face over the particles of
// the gas cells around it.
template <class Space>
void spread_reaction(const CellList<Space>& cl, const CouplingGrid& g, const FaceWeights<Space>& fw,
                     GasFields<Space>& f) {
  auto wk = fw.k;
  auto wf = fw.f;
  auto wr = fw.r;
  auto start = cl.cell_start;
  auto bu = f.bu;
  auto su = f.su;
  auto bv = f.bv;
  auto sv = f.sv;
  const CouplingGrid G = g;
  // u face (i, j): the particles whose u-grid points include it lie in the
  // cells i..i+1 (x) and j-1..j+1 (y); v face (i, j): cells i-1..i+1, j..j+1.
  // One kernel over the u faces, then the v faces.
  const int nu = g.ufaces();
  Kokkos::parallel_for(
      "dpm::coupling::spread", Kokkos::RangePolicy<Space>(0, nu + g.vfaces()), KOKKOS_LAMBDA(const int k) {
        double b = 0.0, s = 0.0;
        if (k < nu) {
          const int i = k % (G.nx + 1), j = k / (G.nx + 1) + 1;
          if (i >= 1 && i <= G.nx - 1) gather_face(G, start, wk, wf, wr, 0, 0, i, j, i, i + 1, j - 1, j + 1, b, s);
          bu(k) = b;
          su(k) = s;
        } else {
          const int fi = k - nu;
          const int i = fi % G.nx + 1, j = fi / G.nx;
          if (j >= 1 && j <= G.ny - 1) gather_face(G, start, wk, wf, wr, 2, 1, i, j, i - 1, i + 1, j, j + 1, b, s);
          bv(fi) = b;
          sv(fi) = s;
        }
      });
}

// The first kick of a step, fused into gas_forces when no other force is
// added to the gas force before it (no lift effect): gas_kick's update with
// the same h, g and booked work, applied as soon as the force is known.
template <class Space>
struct FusedKick {
  bool apply = false;
  double h = 0.0, g = 0.0;
  Kokkos::View<double*, typename Space::memory_space> work;  // gas_kick's gas_work
};

// Step 4: the gas force on every particle (eq 2.66 without gravity),
// F_a = K_a (u(x_a) - v_a) - V_p grad p(x_a), with the gas state after the
// gas step, into fext. Terms the scene switches off are not evaluated. With
// the drag on, the u and v weights are those drag_coefficients kept in fw
// for the same positions (the same bits as computing them again); with
// kick.apply the kick of gas_kick follows in the same pass.
template <class Space, int D>
void gas_forces(const ParticleViews<Space, D>& p, const CellList<Space>& cl, const CouplingGrid& g, const GasLaws& laws,
                const GasFields<Space>& f, const Kokkos::View<double*, typename Space::memory_space>& K,
                const FaceWeights<Space>& fw, const Kokkos::View<double* [D], typename Space::memory_space>& fext,
                const FusedKick<Space>& kick = {}) {
  auto sorted = cl.sorted;
  auto x = p.x;
  auto vel = p.v;
  auto rad = p.radius;
  auto mass = p.mass;
  auto u = f.u;
  auto v = f.v;
  auto dpdx = f.dpdx;
  auto dpdy = f.dpdy;
  auto wk = fw.k;
  auto wf = fw.f;
  auto work = kick.work;
  const CouplingGrid G = g;
  const bool drag = laws.drag, pressure = laws.pressure, apply = kick.apply;
  const double h = kick.h, gy = kick.g;
  Kokkos::parallel_for(
      "dpm::coupling::gas_forces", Kokkos::RangePolicy<Space>(0, p.size()), KOKKOS_LAMBDA(const long e) {
        // with the drag on, entry e of fw is particle sorted(e); else the
        // particles in their own order
        const int a = drag ? sorted(e) : static_cast<int>(e);
        GridWeights wu, wv;
        if (drag) {  // fw holds (u i, u j, v i, v j) and their fractions
          wu = grid_weights(AxisWeight{wk(e, 0), wf(e, 0)}, AxisWeight{wk(e, 1), wf(e, 1)});
          wv = grid_weights(AxisWeight{wk(e, 2), wf(e, 2)}, AxisWeight{wk(e, 3), wf(e, 3)});
        } else {
          const double px = x(a, 0), py = x(a, 1);
          wu = G.u_weights(px, py);
          wv = G.v_weights(px, py);
        }
        double F[D];
        for (int k = 0; k < D; ++k) F[k] = 0.0;
        if (drag) {
          const double Ka = K(a);
          F[0] = Ka * (interpolate(wu, [&](int i, int j) { return u(G.uface(i, j)); }) - vel(a, 0));
          F[1] = Ka * (interpolate(wv, [&](int i, int j) { return v(G.vface(i, j)); }) - vel(a, 1));
          if (D == 3) F[D - 1] = -Ka * vel(a, D - 1);
        }
        if (pressure) {
          const double vp = particle_volume(rad(a));
          F[0] -= vp * interpolate(wu, [&](int i, int j) { return dpdx(G.uface(i, j)); });
          F[1] -= vp * interpolate(wv, [&](int i, int j) { return dpdy(G.vface(i, j)); });
        }
        for (int k = 0; k < D; ++k) fext(a, k) = F[k];
        if (apply) {  // gas_kick without a torque
          const double inv_m = 1.0 / mass(a);
          double pw = 0.0;
          for (int k = 0; k < D; ++k) {
            const double v0 = vel(a, k);
            const double v1 = v0 + (F[k] * inv_m - (k == 1 ? gy : 0.0)) * h;
            vel(a, k) = v1;
            pw += F[k] * 0.5 * (v0 + v1);
          }
          work(a) += pw * h;
        }
      });
}

// The lift effects of ch. 7 §2.2 (kernels/laws/lift.hpp), each only when
// the scene switches it on: Saffman (shear) lift with the gas vorticity
// (eq 7.5), Magnus (rotation) lift with the spin relative to the gas (eqs
// 7.6-7.7), both added to fext, and the rotational drag torque (eq 7.8) into
// text. The slip, rho_g and the vorticity are interpolated to the particle
// (vorticity from the grid nodes). The thesis spreads only the drag onto the
// gas (eq 3.11); these forces have no reaction there.
struct LiftLaws {
  bool saffman = false, magnus = false, torque = false;
  double viscosity = 1.8e-5;
  bool any() const { return saffman || magnus || torque; }
};
template <class Space, int D>
void gas_lift(const ParticleViews<Space, D>& p, const CouplingGrid& g, const LiftLaws& laws, const GasFields<Space>& f,
              const Kokkos::View<double* [D], typename Space::memory_space>& fext,
              const Kokkos::View<double * [SpinDim<D>::value], typename Space::memory_space>& text) {
  constexpr int R = SpinDim<D>::value;
  auto x = p.x;
  auto vel = p.v;
  auto spin = p.w;
  auto rad = p.radius;
  auto rho = f.rho;
  auto u = f.u;
  auto v = f.v;
  auto curl = f.curl;
  const CouplingGrid G = g;
  const LiftLaws L = laws;
  Kokkos::parallel_for(
      "dpm::coupling::lift", Kokkos::RangePolicy<Space>(0, p.size()), KOKKOS_LAMBDA(const long ii) {
        const int a = static_cast<int>(ii);
        const double px = x(a, 0), py = x(a, 1), d = 2.0 * rad(a);
        const double ra = interpolate(G.cell_weights(px, py), [&](int i, int j) { return rho(G.cell(i, j)); });
        Vec<D> slip;
        slip[0] = interpolate(G.u_weights(px, py), [&](int i, int j) { return u(G.uface(i, j)); }) - vel(a, 0);
        slip[1] = interpolate(G.v_weights(px, py), [&](int i, int j) { return v(G.vface(i, j)); }) - vel(a, 1);
        if (D == 3) slip[D - 1] = -vel(a, D - 1);
        const double wz = interpolate(G.node_weights(px, py), [&](int i, int j) { return curl(G.node(i, j)); });
        Spin<D> wg = Spin<D>::zero();  // the 2-D gas vorticity is along z
        wg[R - 1] = wz;
        Spin<D> wp;
        for (int k = 0; k < R; ++k) wp[k] = spin(a, k);
        const Spin<D> wr = relative_spin(wp, wg);
        Vec<D> F = Vec<D>::zero();
        if (L.saffman) F = F + saffman_lift_force<D>(slip, wg, d, ra, L.viscosity);
        if (L.magnus) F = F + magnus_lift_force<D>(slip, wr, d, ra, L.viscosity);
        for (int k = 0; k < D; ++k) fext(a, k) += F[k];
        if (L.torque) {  // text exists only then
          const Spin<D> T = rotational_drag_torque(wr, d, ra, L.viscosity);
          for (int k = 0; k < R; ++k) text(a, k) = T[k];
        }
      });
}

// The gas force, with gravity g along -y when the scheme applies gravity as
// impulses too, as one kick of length h: v += (F/m - g e_y) h, and the gas
// force's work F . (v_before + v_after)/2 h booked into gas_work (eq 4.11).
// One combined kick: with the velocity's midpoint over the whole kick the
// booked work and the change of kinetic energy agree to round-off, and
// gravity's share matches the change of potential energy over free flights
// between two half kicks exactly (a gas kick followed by a separate gravity
// kick would leave -m g a h^2 per step in the ledger).
// With a torque (rotational drag; text non-empty) the spin gets T/I h and
// the torque's work T . (w_before + w_after)/2 h is booked as well.
template <class Space, int D>
void gas_kick(const ParticleViews<Space, D>& p, const Kokkos::View<double* [D], typename Space::memory_space>& fext,
              double h, double g, const Kokkos::View<double*, typename Space::memory_space>& gas_work,
              const Kokkos::View<double * [SpinDim<D>::value], typename Space::memory_space>& text = {}) {
  constexpr int R = SpinDim<D>::value;
  auto v = p.v;
  auto w = p.w;
  auto rad = p.radius;
  auto mass = p.mass;
  const bool torque = text.extent(0) > 0;
  Kokkos::parallel_for(
      "dpm::coupling::kick", Kokkos::RangePolicy<Space>(0, p.size()), KOKKOS_LAMBDA(const long i) {
        const double inv_m = 1.0 / mass(i);
        double pw = 0.0;
        for (int k = 0; k < D; ++k) {
          const double v0 = v(i, k), F = fext(i, k);
          const double v1 = v0 + (F * inv_m - (k == 1 ? g : 0.0)) * h;
          v(i, k) = v1;
          pw += F * 0.5 * (v0 + v1);
        }
        if (torque) {
          const double inv_i = 1.0 / (0.4 * mass(i) * rad(i) * rad(i));  // I = 2/5 m R^2 (eq 2.8)
          for (int k = 0; k < R; ++k) {
            const double w0 = w(i, k), T = text(i, k);
            const double w1 = w0 + T * inv_i * h;
            w(i, k) = w1;
            pw += T * 0.5 * (w0 + w1);
          }
        }
        gas_work(i) += pw * h;
      });
}

}  // namespace dpm
