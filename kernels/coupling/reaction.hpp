#pragma once
// The reaction of the particles' drag on the gas (thesis eq 3.11). Label
// family: dpm::coupling.
//
// Determinism: the reaction is a gather. Particles are binned into the gas
// cells (stable order inside a cell), and each face sums the contributions
// of the particles in the cells around it in that order: no atomics, the
// same bits on any thread count and on a GPU.
#include <Kokkos_Core.hpp>

#include "kernels/common/binning.hpp"
#include "kernels/coupling/drag.hpp"
#include "kernels/coupling/fields.hpp"
#include "kernels/coupling/grid.hpp"

namespace dpm {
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
  // One kernel over the normal faces of the interior cells: the u faces
  // i = 0..nx, j = 1..ny, then the v faces i = 1..nx, j = 0..ny (the
  // boundary faces get 0).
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

}  // namespace dpm
