#pragma once
// The particle-gas coupling stage (thesis ch. 2 §6, ch. 3 §6; DESIGN §2),
// owned by a stepper when its scene has particles and an enabled [gas]. Once
// per DT, before the particle interactions of the step:
//   1. bin the particles into the gas cells; deposit the void fraction
//      (kernels/coupling.hpp)                                   [coupling]
//   2. each particle's drag coefficient K = V_p beta/(1 - eps) from the
//      void fraction just deposited and the gas velocity of the last gas
//      step; its reaction spread onto the gas faces as an implicit
//      coefficient and an explicit source (two-way coupling)   [coupling]
//   3. the gas step with these inputs (core/gas_solver.hpp)     [gas]
//   4. the gas force on each particle, eq 2.66 without gravity, from the
//      new gas state; applied as one impulse per DT (in the same pass
//      unless a lift effect adds to it first), its work booked per
//      particle (eq 4.11)                                      [coupling]
// Fields cross between the host solver and the particles' memory space by
// deep copies of mirrors, once per use.
#include <Kokkos_Core.hpp>
#include <cmath>
#include <sstream>
#include <vector>

#include "core/common/errors.hpp"
#include "core/gas/bubbles.hpp"
#include "core/gas/gas_solver.hpp"
#include "core/scene/scene.hpp"
#include "core/steppers/simulation.hpp"
#include "kernels/common/reduce.hpp"
#include "kernels/coupling/deposition.hpp"
#include "kernels/coupling/drag.hpp"
#include "kernels/coupling/gas_forces.hpp"
#include "kernels/coupling/lift.hpp"
#include "kernels/coupling/reaction.hpp"

namespace dpm {

template <class Space, int D>
class GasCoupling {
  using mem = typename Space::memory_space;

 public:
  GasCoupling(const Scene& s, const ParticleViews<Space, D>& p, bool parallel_host)
      : floor_(s.gas.void_fraction_floor), two_way_(s.gas.coupling == CouplingMode::TwoWay), probes_(s.probes),
        gas_(s.gas, s.domain.width, s.domain.height, s.time.dt, s.effects.g(), parallel_host) {
    const long n = p.size();
    g_.nx = gas_.nx();
    g_.ny = gas_.ny();
    g_.dx = gas_.dx();
    g_.dy = gas_.dy();
    g_.inv_dx = 1.0 / g_.dx;
    g_.inv_dy = 1.0 / g_.dy;
    g_.depth = D == 3 ? s.domain.depth : 0.0;
    laws_.viscosity = s.gas.viscosity;
    laws_.drag_law = s.gas.drag;
    lift_.saffman = s.effects.lift_saffman;
    lift_.magnus = s.effects.lift_magnus;
    lift_.torque = s.effects.rotational_drag;
    lift_.viscosity = s.gas.viscosity;
    laws_.drag = s.effects.drag;
    laws_.pressure = s.effects.pressure_gradient;
    f_.allocate(g_);
    if (lift_.any()) {  // only a scene with a lift effect holds its fields
      f_.allocate_curl(g_);
      h_curl_ = Kokkos::create_mirror_view(f_.curl);
    }
    if (lift_.torque) text_ = Kokkos::View<double * [SpinDim<D>::value], mem>("dpm::coupling::torque", n);
    K_ = Kokkos::View<double*, mem>("dpm::coupling::K", n);
    fw_.allocate(n);
    fext_ = Kokkos::View<double* [D], mem>("dpm::coupling::force", n);
    work_ = Kokkos::View<double*, mem>("dpm::coupling::gas_work", n);
    h_eps_ = Kokkos::create_mirror_view(f_.eps);
    h_rho_ = Kokkos::create_mirror_view(f_.rho);
    h_u_ = Kokkos::create_mirror_view(f_.u);
    h_v_ = Kokkos::create_mirror_view(f_.v);
    h_dpdx_ = Kokkos::create_mirror_view(f_.dpdx);
    h_dpdy_ = Kokkos::create_mirror_view(f_.dpdy);
    h_bu_ = Kokkos::create_mirror_view(f_.bu);
    h_su_ = Kokkos::create_mirror_view(f_.su);
    h_bv_ = Kokkos::create_mirror_view(f_.bv);
    h_sv_ = Kokkos::create_mirror_view(f_.sv);
    // the initial gas state: hydrostatic for the particles' void fraction
    deposit(p);
    gas_.initialize();
    upload_velocities();  // the gas state the first step's drag coefficients see
  }

  // Steps 1-4 of the file header; afterwards force() holds the gas force on
  // every particle for this DT. `timed(stage, f)` is the stepper's timer.
  template <class Timed>
  void step(const ParticleViews<Space, D>& p, Timed&& timed, const FusedKick<Space>& kick = {}) {
    timed("coupling", [&] {
      deposit(p);  // the gas velocities on the device are those of the last gas step (or the start)
      if (laws_.drag) drag_coefficients<Space, D>(p, cl_, g_, laws_, f_, K_, fw_);
      if (laws_.drag && two_way_) {
        spread_reaction<Space>(cl_, g_, fw_, f_);
        Kokkos::deep_copy(h_bu_, f_.bu);
        Kokkos::deep_copy(h_su_, f_.su);
        Kokkos::deep_copy(h_bv_, f_.bv);
        Kokkos::deep_copy(h_sv_, f_.sv);
        for (int j = 1; j <= g_.ny; ++j)
          for (int i = 0; i <= g_.nx; ++i) {
            gas_.face_exchange_u(i, j) = h_bu_(g_.uface(i, j));
            gas_.face_source_u(i, j) = h_su_(g_.uface(i, j));
          }
        for (int j = 0; j <= g_.ny; ++j)
          for (int i = 1; i <= g_.nx; ++i) {
            gas_.face_exchange_v(i, j) = h_bv_(g_.vface(i, j));
            gas_.face_source_v(i, j) = h_sv_(g_.vface(i, j));
          }
      }
    });
    timed("gas", [&] { gas_.step(); });
    timed("coupling", [&] {
      upload_velocities();
      if (laws_.pressure) upload_gradients();
      gas_forces<Space, D>(p, cl_, g_, laws_, f_, K_, fw_, fext_, kick);
    });
    if (lift_.any())
      timed("lift", [&] {
        upload_curl();
        gas_lift<Space, D>(p, g_, lift_, f_, fext_, text_);
      });
  }

  // step(), then the gas force as an impulse of h on every particle, its
  // work booked: h = DT with the thesis' scheme (time.integrator "euler":
  // external forces once per DT at its start), h = DT/2 with the split
  // scheme, whose second half kick() applies at the end of the step (the
  // force of the step held constant over DT). `g`: gravity applied in the
  // same kick (gas_kick), 0 when the stepper applies gravity itself.
  template <class Timed>
  void begin_step(const ParticleViews<Space, D>& p, double h, double g, Timed&& timed) {
    if (lift_.any()) {  // the lift forces join the gas force before the kick
      step(p, timed);
      kick(p, h, g, timed);
      return;
    }
    FusedKick<Space> k;  // the kick in gas_forces' pass
    k.apply = true;
    k.h = h;
    k.g = g;
    k.work = work_;
    step(p, timed, k);
  }
  template <class Timed>
  void kick(const ParticleViews<Space, D>& p, double h, double g, Timed&& timed) {
    timed("coupling", [&] { gas_kick<Space, D>(p, fext_, h, g, work_, text_); });
  }

  const Kokkos::View<double* [D], mem>& force() const {
    return fext_;
  } const Kokkos::View<double*, mem>& gas_work() const {
    return work_;
  }
  const Kokkos::View<double* [SpinDim<D>::value], mem>& torque() const {
    return text_;
  }  // empty unless rotational_drag
  const GasSolver& solver() const {
    return gas_;
  }
  const CouplingGrid& grid() const { return g_; }
  const GasFields<Space>& fields() const { return f_; }
  std::size_t bytes() const {
    return gas_.bytes() + f_.bytes() + fw_.bytes() + cl_.bytes() +
           (K_.span() + fext_.span() + work_.span() + text_.span()) * sizeof(double);
  }

  // E_drag of eq 4.11: the work of the gas forces on the particles so far, J
  // (fixed-block sums).
  double energy_from_gas() const {
    Kokkos::View<double**, mem> vals("dpm::coupling::work_vals", work_.extent(0), 1);
    auto w = work_;
    Kokkos::parallel_for(
        "dpm::coupling::work_vals", Kokkos::RangePolicy<Space>(0, w.extent(0)),
        KOKKOS_LAMBDA(const long i) { vals(i, 0) = w(i); });
    return block_column_sums<Space>(vals)[0];
  }

  // The coupling's part of the ledger: E_drag (eq 4.11), the cells clipped
  // in the last deposit, the smallest void fraction, the probe values.
  void fill_ledger(Ledger& l) const {
    l.from_gas = energy_from_gas();
    l.clipped_cells = clipped_last_;
    l.min_void_fraction = eps_min_;
    l.probe_values.clear();
    for (const ProbeSpec& pr : probes_) l.probe_values.push_back(probe_value(gas_, pr));
  }

 private:
  void deposit(const ParticleViews<Space, D>& p) {
    clipped_last_ = bin_and_deposit<Space, D>(p, g_, floor_, f_, cl_);
    Kokkos::deep_copy(h_eps_, f_.eps);
    double emin = 1.0;
    for (int j = 1; j <= g_.ny; ++j)
      for (int i = 1; i <= g_.nx; ++i) {
        const double e = h_eps_(g_.cell(i, j));
        if (!(e > 0.0 && e <= 1.0)) {
          std::ostringstream o;
          o << "void fraction " << e << " in gas cell (" << i << ", " << j << ") at t = " << gas_.time()
            << " s: the particles' volume exceeds the cell's; set gas.void_fraction_floor";
          throw NumericalError(o.str());
        }
        emin = std::min(emin, e);
        gas_.void_fraction(i, j) = e;
      }
    eps_min_ = emin;
  }
  void upload_velocities() {
    for (int j = 1; j <= g_.ny; ++j)
      for (int i = 1; i <= g_.nx; ++i) h_rho_(g_.cell(i, j)) = gas_.density(i, j);
    for (int j = 1; j <= g_.ny; ++j)
      for (int i = 0; i <= g_.nx; ++i) h_u_(g_.uface(i, j)) = gas_.u(i, j);
    for (int j = 0; j <= g_.ny; ++j)
      for (int i = 1; i <= g_.nx; ++i) h_v_(g_.vface(i, j)) = gas_.v(i, j);
    Kokkos::deep_copy(f_.rho, h_rho_);
    Kokkos::deep_copy(f_.u, h_u_);
    Kokkos::deep_copy(f_.v, h_v_);
  }
  // the gas vorticity dv/dx - du/dy at the grid nodes (the ghost velocities
  // carry the wall conditions)
  void upload_curl() {
    for (int j = 0; j <= g_.ny; ++j)
      for (int i = 0; i <= g_.nx; ++i)
        h_curl_(g_.node(i, j)) = (gas_.v(i + 1, j) - gas_.v(i, j)) / g_.dx - (gas_.u(i, j + 1) - gas_.u(i, j)) / g_.dy;
    Kokkos::deep_copy(f_.curl, h_curl_);
  }
  void upload_gradients() {
    for (int j = 1; j <= g_.ny; ++j)
      for (int i = 0; i <= g_.nx; ++i) h_dpdx_(g_.uface(i, j)) = gas_.dpdx(i, j);
    for (int j = 0; j <= g_.ny; ++j)
      for (int i = 1; i <= g_.nx; ++i) h_dpdy_(g_.vface(i, j)) = gas_.dpdy(i, j);
    Kokkos::deep_copy(f_.dpdx, h_dpdx_);
    Kokkos::deep_copy(f_.dpdy, h_dpdy_);
  }

  double floor_;
  bool two_way_;
  std::vector<ProbeSpec> probes_;
  GasSolver gas_;
  CouplingGrid g_;
  CellList<Space> cl_;
  GasLaws laws_;
  LiftLaws lift_;
  Kokkos::View<double * [SpinDim<D>::value], mem> text_;  // rotational drag torque (empty unless switched on)
  typename Kokkos::View<double*, mem>::HostMirror h_curl_;
  GasFields<Space> f_;
  FaceWeights<Space> fw_;
  Kokkos::View<double*, mem> K_, work_;
  Kokkos::View<double* [D], mem> fext_;
  typename Kokkos::View<double*, mem>::HostMirror h_eps_, h_rho_, h_u_, h_v_, h_dpdx_, h_dpdy_, h_bu_, h_su_, h_bv_,
      h_sv_;
  long clipped_last_ = 0;
  double eps_min_ = 1.0;
};

}  // namespace dpm
