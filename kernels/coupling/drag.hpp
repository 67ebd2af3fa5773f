#pragma once
// The drag coefficient of every particle (thesis eq 2.66 with eqs
// 2.67-2.70, or the riser's eq 7.2) and the weights its reaction is spread
// with (kernels/coupling/reaction.hpp). Label family: dpm::coupling.
#include <Kokkos_Core.hpp>

#include "kernels/common/binning.hpp"
#include "kernels/common/particle_views.hpp"
#include "kernels/coupling/drag_law.hpp"
#include "kernels/coupling/fields.hpp"
#include "kernels/coupling/grid.hpp"
#include "kernels/laws/drag.hpp"
#include "kernels/laws/void_fraction.hpp"

namespace dpm {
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
  double viscosity = 1.8e-5;               // mu_g, Pa s
  DragLaw drag_law = DragLaw::ErgunWenYu;  // Ergun / Wen & Yu (eqs 2.67-2.70), or the riser's eq 7.2
  bool drag = true;                        // the drag term of eq 2.66
  bool pressure = true;                    // the -V_p grad p term of eq 2.66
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
template <class Space, int D, class Layout>
void drag_coefficients(const ParticleViews<Space, D, Layout>& p, const CellList<Space>& cl, const CouplingGrid& g,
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
  const bool riser = laws.drag_law == DragLaw::RichardsonZaki;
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

}  // namespace dpm
