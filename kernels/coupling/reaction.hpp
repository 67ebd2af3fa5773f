#pragma once
// The reaction of the particles' drag on the gas (thesis eq 3.11). Label
// family: dpm::coupling.
//
// Determinism: the reaction is a gather. Particles are binned into the gas
// cells (stable order inside a cell), and each face sums the contributions
// of the particles in the cells around it in that order: no atomics, the
// same bits on any thread count and on a GPU.
#include <math.h>

#include <Kokkos_Core.hpp>
#include <algorithm>

#include "kernels/common/binning.hpp"
#include "kernels/coupling/drag.hpp"
#include "kernels/coupling/fields.hpp"
#include "kernels/coupling/grid.hpp"

namespace dpm {
// One particle's terms of a face's sums: b += k and s += k v_c, k = w K_a / V_a.
// The second as one fused multiply-add, written out: whether a compiler
// would contract k v_c + s depends on the shape of the code around it, and
// the two kernels below must give the same bits (on every backend).
KOKKOS_INLINE_FUNCTION void add_reaction_terms(double& b, double& s, double k, double vc) {
  b += k;
  s = fma(k, vc, s);
}

// Calls f(e, w) for each particle entry e of the gas cells [ci0, ci1] x
// [cj0, cj1] (clamped to the grid), rows outer, in the binned order, whose
// weight w for face (i, j) is not 0: w from the particle's points and
// fractions in slots slot and slot + 1 of FaceWeights.
template <class Start, class WK, class WF, class F>
KOKKOS_INLINE_FUNCTION void for_face_entries(const CouplingGrid& G, const Start& start, const WK& wk, const WF& wf,
                                             int slot, int i, int j, int ci0, int ci1, int cj0, int cj1, F&& f) {
  if (ci0 < 1) ci0 = 1;
  if (ci1 > G.nx) ci1 = G.nx;
  if (cj0 < 1) cj0 = 1;
  if (cj1 > G.ny) cj1 = G.ny;
  for (int cj = cj0; cj <= cj1; ++cj) {
    // the cells ci0..ci1 of a row are one block of entries
    const int e0 = start(G.cell(ci0, cj)), e1 = start(G.cell(ci1, cj) + 1);
    for (int e = e0; e < e1; ++e) {
      const double w = face_weight(wk(e, slot), wk(e, slot + 1), wf(e, slot), wf(e, slot + 1), i, j);
      if (w != 0.0) f(e, w);
    }
  }
}

// The sums of spread_reaction for one face (i, j) over for_face_entries:
// b += w K_a/V_a and s += w K_a/V_a v_a[comp].
template <class Start, class WK, class WF, class WR>
KOKKOS_INLINE_FUNCTION void gather_face(const CouplingGrid& G, const Start& start, const WK& wk, const WF& wf,
                                        const WR& wr, int slot, int comp, int i, int j, int ci0, int ci1, int cj0,
                                        int cj1, double& b, double& s) {
  for_face_entries(G, start, wk, wf, slot, i, j, ci0, ci1, cj0, cj1,
                   [&](int e, double w) { add_reaction_terms(b, s, w * wr(e, 0), wr(e, 1 + comp)); });
}

// As gather_face, the sum of w t[comp] alone (t a per-entry term).
template <class Start, class WK, class WF, class WT>
KOKKOS_INLINE_FUNCTION double gather_face_terms(const CouplingGrid& G, const Start& start, const WK& wk, const WF& wf,
                                                const WT& t, int slot, int comp, int i, int j, int ci0, int ci1,
                                                int cj0, int cj1) {
  double s = 0.0;
  for_face_entries(G, start, wk, wf, slot, i, j, ci0, ci1, cj0, cj1,
                   [&](int e, double w) { s = fma(w, t(e, comp), s); });
  return s;
}

// Step 2c: the reaction of the particles' drag on the gas faces (eq 3.11),
// split as in Kuipers et al. (ch. 3 §6.2): the gas feels
// -B_f (u_f - ubar_f) with the implicit coefficient B_f = sum_a w_af K_a / V_a
// and the explicit source S_f = sum_a w_af K_a v_a / V_a, w_af the area
// weight of face f for particle a and V_a its reaction volume (the terms
// drag_coefficients kept in fw). Each face sums its particles in the binned
// order (ascending entry of cl), so that the result does not depend on the
// thread count or the backend. Two kernels give these same bits:
// spread_reaction_faces, one gather per face (the parallelism a GPU needs;
// it visits each particle about 12 times), and spread_reaction_blocks, a
// scatter in blocks of face rows, one per thread, that visits each particle
// once (the host's). spread_reaction picks the one of the backend.
//
// u face (i, j): the particles whose u-grid points include it lie in the
// cells i..i+1 (x) and j-1..j+1 (y); v face (i, j): cells i-1..i+1, j..j+1.
// Only the inner faces get a sum: the u faces i = 1..nx-1 of the rows
// j = 1..ny, the v faces j = 1..ny-1; the other normal faces of the
// interior cells (u: i = 0, nx; v: j = 0, ny) get 0.
template <class Space>
void spread_reaction_faces(const CellList<Space>& cl, const CouplingGrid& g, const FaceWeights<Space>& fw,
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
  // one kernel over the normal faces of the interior cells: the u faces
  // i = 0..nx, j = 1..ny, then the v faces i = 1..nx, j = 0..ny
  const int nu = (g.nx + 1) * g.ny;
  Kokkos::parallel_for(
      "dpm::coupling::spread", Kokkos::RangePolicy<Space>(0, nu + g.nx * (g.ny + 1)), KOKKOS_LAMBDA(const int k) {
        double b = 0.0, s = 0.0;
        if (k < nu) {
          const int i = k % (G.nx + 1), j = k / (G.nx + 1) + 1;
          if (i >= 1 && i <= G.nx - 1) gather_face(G, start, wk, wf, wr, 0, 0, i, j, i, i + 1, j - 1, j + 1, b, s);
          bu(G.uface(i, j)) = b;
          su(G.uface(i, j)) = s;
        } else {
          const int fi = k - nu;
          const int i = fi % G.nx + 1, j = fi / G.nx;
          if (j >= 1 && j <= G.ny - 1) gather_face(G, start, wk, wf, wr, 2, 1, i, j, i - 1, i + 1, j, j + 1, b, s);
          bv(G.vface(i, j)) = b;
          sv(G.vface(i, j)) = s;
        }
      });
}

// The sums of spread_reaction_faces as a scatter: the rows of faces cut
// into one block per thread; each block's faces set to 0, then the
// particles of the cell rows that reach the block, in ascending entry, each
// adding its (up to) four u-face and four v-face terms to the faces of the
// block. A particle's nonzero weights lie on faces whose gather
// (spread_reaction_faces) takes its cell (the points of its weights are
// next to its cell, a clamped point has weight 0), so a face's sum gets
// the same terms in the same order: the same bits. Rows of faces
// j = 0..ny (u faces: 1..ny).
template <class Space>
void spread_reaction_blocks(const CellList<Space>& cl, const CouplingGrid& g, const FaceWeights<Space>& fw,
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
  const int rows = g.ny + 1;
  const int blocks = std::max(1, std::min(rows, static_cast<int>(Space().concurrency())));
  Kokkos::parallel_for(
      "dpm::coupling::spread_blocks", Kokkos::RangePolicy<Space>(0, blocks), KOKKOS_LAMBDA(const int t) {
        const int r0 = t * rows / blocks, r1 = (t + 1) * rows / blocks;  // face rows [r0, r1)
        for (int j = r0; j < r1; ++j) {
          if (j >= 1)
            for (int i = 0; i <= G.nx; ++i) bu(G.uface(i, j)) = su(G.uface(i, j)) = 0.0;
          for (int i = 1; i <= G.nx; ++i) bv(G.vface(i, j)) = sv(G.vface(i, j)) = 0.0;
        }
        // the cell rows whose particles reach them: u face row j takes cell
        // rows j-1..j+1, v face row j cell rows j..j+1
        const int c0 = r0 - 1 < 1 ? 1 : r0 - 1, c1 = r1 > G.ny ? G.ny : r1;
        if (c0 > c1) return;
        const int e0 = start(G.cell(1, c0)), e1 = start(G.cell(G.nx, c1) + 1);
        for (int e = e0; e < e1; ++e) {
          const double k0 = wr(e, 0);
          for (int q = 0; q < 2; ++q) {  // u (q = 0) and v (q = 1) faces
            const int ki = wk(e, 2 * q), kj = wk(e, 2 * q + 1);
            const double fx = wf(e, 2 * q), fy = wf(e, 2 * q + 1), vc = wr(e, 1 + q);
            for (int db = 0; db < 2; ++db) {
              const int j = kj + db;
              if (j < r0 || j >= r1) continue;
              double* b = q == 0 ? &bu(G.uface(ki, j)) : &bv(G.vface(ki, j));
              double* s = q == 0 ? &su(G.uface(ki, j)) : &sv(G.vface(ki, j));
              for (int da = 0; da < 2; ++da) {
                const double w = face_weight(ki, kj, fx, fy, ki + da, j);
                if (w != 0.0) add_reaction_terms(b[da], s[da], w * k0, vc);
              }
            }
          }
        }
      });
}

// The reaction of the lift forces (effects.lift_reaction, ch. 7 §2.2):
// -F_L,a / V_a of every particle spread onto the gas faces with the drag's
// area weights and added to the explicit sources su, sv that
// spread_reaction has just set (so it runs after it, on the same binning
// and weights of drag_coefficients). `lift` holds each particle's lift
// force of the last step (it is computed after the gas step, from the new
// gas state, so the gas feels it one DT later); `scratch` [N, 2] holds the
// per-entry terms. One gather per face in the binned order, as
// spread_reaction_faces: the same bits on any thread count and backend.
template <class Space, int D>
void spread_lift_reaction(const CellList<Space>& cl, const CouplingGrid& g, const FaceWeights<Space>& fw,
                          const Kokkos::View<double* [D], typename Space::memory_space>& lift,
                          const Kokkos::View<double*, typename Space::memory_space>& radius,
                          const Kokkos::View<double* [2], typename Space::memory_space>& scratch, GasFields<Space>& f) {
  auto wk = fw.k;
  auto wf = fw.f;
  auto sorted = cl.sorted;
  auto start = cl.cell_start;
  auto su = f.su;
  auto sv = f.sv;
  auto lr = scratch;
  const CouplingGrid G = g;
  Kokkos::parallel_for(
      "dpm::coupling::lift_reaction_terms", Kokkos::RangePolicy<Space>(0, lift.extent(0)), KOKKOS_LAMBDA(const long e) {
        const int a = sorted(e);
        const double vr = reaction_volume(G, radius(a));
        lr(e, 0) = -lift(a, 0) / vr;
        lr(e, 1) = -lift(a, 1) / vr;  // (the 2-D gas has no z component)
      });
  const int nu = (g.nx - 1) * g.ny;  // the inner u faces i = 1..nx-1, j = 1..ny, then the inner v faces
  Kokkos::parallel_for(
      "dpm::coupling::lift_reaction", Kokkos::RangePolicy<Space>(0, nu + g.nx * (g.ny - 1)),
      KOKKOS_LAMBDA(const int k) {
        if (k < nu) {
          const int i = k % (G.nx - 1) + 1, j = k / (G.nx - 1) + 1;
          su(G.uface(i, j)) += gather_face_terms(G, start, wk, wf, lr, 0, 0, i, j, i, i + 1, j - 1, j + 1);
        } else {
          const int fi = k - nu;
          const int i = fi % G.nx + 1, j = fi / G.nx + 1;
          sv(G.vface(i, j)) += gather_face_terms(G, start, wk, wf, lr, 2, 1, i, j, i - 1, i + 1, j, j + 1);
        }
      });
}

template <class Space>
void spread_reaction(const CellList<Space>& cl, const CouplingGrid& g, const FaceWeights<Space>& fw,
                     GasFields<Space>& f) {
  if (bins_in_chunks<Space>()) spread_reaction_blocks<Space>(cl, g, fw, f);
  else spread_reaction_faces<Space>(cl, g, fw, f);
}

}  // namespace dpm
