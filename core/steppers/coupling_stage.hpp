#pragma once
// The particle-gas coupling stage (thesis ch. 2 §6, ch. 3 §6;
// docs/architecture.md), owned by a stepper when its scene has particles
// and an enabled [gas]. Once per DT, before the particle interactions of
// the step:
//   1. bin the particles into the gas cells; deposit the void fraction
//      (kernels/coupling/deposition.hpp)                        [coupling]
//   2. each particle's drag coefficient K = V_p beta/(1 - eps) from the
//      void fraction just deposited and the gas velocity of the last gas
//      step; its reaction spread onto the gas faces as an implicit
//      coefficient and an explicit source (two-way coupling;
//      kernels/coupling/drag.hpp, reaction.hpp)                 [coupling]
//   3. the gas step with these inputs (core/gas/gas_solver.hpp)  [gas]
//   4. the gas force on each particle, eq 2.66 without gravity, from the
//      new gas state; applied as one impulse per DT (in the same pass
//      unless a lift effect adds to it first), its work booked per
//      particle (eq 4.11; kernels/coupling/gas_forces.hpp)       [coupling]
// The gas solver and the coupling kernels share one index space
// (kernels/common/gas_grid.hpp): fields cross between the host solver and
// the particles' memory space as whole arrays, once per use.
#include <Kokkos_Core.hpp>
#include <cmath>
#include <sstream>
#include <vector>

#include "core/common/errors.hpp"
#include "core/gas/bubbles.hpp"
#include "core/gas/gas_solver.hpp"
#include "core/scene/scene.hpp"
#include "core/steppers/simulation.hpp"
#include "core/steppers/view_state.hpp"
#include "kernels/common/compaction.hpp"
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
  using HostArray = Kokkos::View<double*, Kokkos::HostSpace, Kokkos::MemoryUnmanaged>;

 public:
  GasCoupling(const Scene& s, const ParticleViews<Space, D>& p, bool parallel_host)
      : floor_(s.gas.void_fraction_floor), two_way_(s.gas.coupling == CouplingMode::TwoWay), probes_(s.probes),
        gas_(s.gas, s.domain.width, s.domain.height, s.time.dt, s.effects.g(), parallel_host) {
    const long n = p.size();
    static_cast<GasGrid&>(g_) = gas_.grid();
    g_.inv_dx = 1.0 / g_.dx;
    g_.inv_dy = 1.0 / g_.dy;
    g_.depth = D == 3 ? s.domain.depth : 0.0;
    laws_.viscosity = s.gas.viscosity;
    laws_.drag_law = s.gas.drag;
    laws_.drag = s.effects.drag;
    laws_.pressure = s.effects.pressure_gradient;
    lift_.saffman = s.effects.lift_saffman;
    lift_.magnus = s.effects.lift_magnus;
    lift_.torque = s.effects.rotational_drag;
    lift_.viscosity = s.gas.viscosity;
    lift_.thesis_shear = s.effects.lift_shear == LiftShear::Thesis;
    lift_reaction_ = s.effects.lift_reaction && two_way_;
    f_.allocate(g_);
    // no lift before the first step: no reaction in it
    if (lift_reaction_) flift_ = Kokkos::View<double* [D], mem>("dpm::coupling::lift", n);
    size_scratch(n);
    work_ = Kokkos::View<double*, mem>("dpm::coupling::gas_work", n);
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
        if (lift_reaction_) spread_lift_reaction<Space, D>(cl_, g_, fw_, flift_, p.radius, lift_terms_, f_);
        download(gas_.face_exchange_field(0), f_.bu);
        download(gas_.face_source_field(0), f_.su);
        download(gas_.face_exchange_field(1), f_.bv);
        download(gas_.face_source_field(1), f_.sv);
      }
    });
    timed("gas", [&] { gas_.step(); });
    timed("coupling", [&] {
      upload_velocities();
      if (laws_.pressure) Kokkos::deep_copy(f_.p, host(gas_.gauge_pressure_field(), f_.p));
      gas_forces<Space, D>(p, cl_, g_, laws_, f_, K_, fw_, fext_, kick);
    });
    if (lift_.any()) timed("lift", [&] { gas_lift<Space, D>(p, g_, lift_, f_, fext_, text_, flift_); });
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
  // the lift forces of the last step, whose reaction the gas feels in the
  // next (empty unless effects.lift_reaction)
  const Kokkos::View<double* [D], mem>& lift() const {
    return flift_;
  } const Kokkos::View<double* [SpinDim<D>::value], mem>& torque() const {
    return text_;
  }  // empty unless rotational_drag
  const GasSolver& solver() const {
    return gas_;
  }
  const CouplingGrid& grid() const { return g_; }
  const GasFields<Space>& fields() const { return f_; }
  std::size_t bytes() const {
    return gas_.bytes() + f_.bytes() + fw_.bytes() + cl_.bytes() +
           (K_.span() + fext_.span() + work_.span() + text_.span() + flift_.span() + lift_terms_.span()) *
               sizeof(double);
  }

  // Carries the per-particle arrays through a change of the particle set
  // (core/steppers/open_boundaries.hpp): the gas work and the last lift
  // forces of the survivors; the removed particles' gas work stays in
  // E_drag (eq 4.11). The rest is rewritten in every step before it is read.
  void resize(const ParticleResize<Space>& z) {
    const long n = z.n_new;
    removed_work_ += removed_sum(work_, z);
    work_ = remap_rows(work_, z);
    if (lift_reaction_) flift_ = remap_rows(flift_, z);
    size_scratch(n);
  }

  // The checkpoint (docs/output.md): the gas solver's state, the work of
  // the gas forces per particle and the last deposit's statistics. The
  // device copies of the gas fields are uploaded again from the solver; the
  // drag coefficients, weights and forces are recomputed in every step
  // before they are read.
  void save_state(StateWriter& w) const {
    gas_.save_state(w);
    save_view(w, "coupling/gas_work", work_);
    w.put("coupling/removed_work", removed_work_);
    if (lift_reaction_) save_view(w, "coupling/lift", flift_);  // its reaction acts in the next step
    w.put("coupling/clipped_cells", clipped_last_);
    w.put("coupling/min_void_fraction", eps_min_);
  }
  void restore_state(const StateReader& r) {
    gas_.restore_state(r);
    load_view(r, "coupling/gas_work", work_);
    r.get("coupling/removed_work", removed_work_);
    if (lift_reaction_) load_view(r, "coupling/lift", flift_);
    if (K_.extent(0) != work_.extent(0)) size_scratch(static_cast<long>(work_.extent(0)));  // a count changed by feeds
    r.get("coupling/clipped_cells", clipped_last_);
    r.get("coupling/min_void_fraction", eps_min_);
    upload_velocities();
  }

  // E_drag of eq 4.11: the work of the gas forces on the particles so far, J
  // (fixed-block sums).
  double energy_from_gas() const {
    Kokkos::View<double**, mem> vals("dpm::coupling::work_vals", work_.extent(0), 1);
    auto w = work_;
    Kokkos::parallel_for(
        "dpm::coupling::work_vals", Kokkos::RangePolicy<Space>(0, w.extent(0)),
        KOKKOS_LAMBDA(const long i) { vals(i, 0) = w(i); });
    return block_column_sums<Space>(vals)[0] + removed_work_;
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
  // A host array of the solver in the shape of a device field.
  template <class V>
  static HostArray host(const double* data, const V& like) {
    return HostArray(const_cast<double*>(data), like.extent(0));
  }
  template <class V>
  static void download(double* to, const V& from) {
    Kokkos::deep_copy(host(to, from), from);
  }
  // The per-particle arrays rewritten in every step before they are read,
  // for n particles (not zeroed: a feed resizes them at most every step).
  void size_scratch(long n) {
    if (lift_reaction_) lift_terms_ = decltype(lift_terms_)(uninitialized("dpm::coupling::lift_terms"), n);
    if (lift_.torque) text_ = decltype(text_)(uninitialized("dpm::coupling::torque"), n);
    K_ = decltype(K_)(uninitialized("dpm::coupling::K"), n);
    fw_.allocate(n);
    fext_ = decltype(fext_)(uninitialized("dpm::coupling::force"), n);
  }
  static auto uninitialized(const char* label) {
    return Kokkos::view_alloc(Kokkos::WithoutInitializing, std::string(label));
  }
  // The void fraction into the gas solver, checked.
  void deposit(const ParticleViews<Space, D>& p) {
    clipped_last_ = bin_and_deposit<Space, D>(p, g_, floor_, f_, cl_);
    download(gas_.void_fraction_field(), f_.eps);
    double emin = 1.0;
    for (int j = 1; j <= g_.ny; ++j)
      for (int i = 1; i <= g_.nx; ++i) {
        const double e = gas_.void_fraction_at(i, j);
        if (!(e > 0.0 && e <= 1.0)) {
          std::ostringstream o;
          o << "void fraction " << e << " in gas cell (" << i << ", " << j << ") at t = " << gas_.time()
            << " s: the particles' volume exceeds the cell's; set gas.void_fraction_floor";
          throw NumericalError(o.str());
        }
        emin = std::min(emin, e);
      }
    eps_min_ = emin;
  }
  void upload_velocities() {
    Kokkos::deep_copy(f_.rho, host(gas_.density_field(), f_.rho));
    Kokkos::deep_copy(f_.u, host(gas_.velocity_field(0), f_.u));
    Kokkos::deep_copy(f_.v, host(gas_.velocity_field(1), f_.v));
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
  bool lift_reaction_ = false;
  Kokkos::View<double* [D], mem> flift_;       // the last step's lift forces (effects.lift_reaction)
  Kokkos::View<double* [2], mem> lift_terms_;  // their reaction terms per binned entry
  GasFields<Space> f_;
  FaceWeights<Space> fw_;
  Kokkos::View<double*, mem> K_, work_;
  Kokkos::View<double* [D], mem> fext_;
  long clipped_last_ = 0;
  double eps_min_ = 1.0;
  double removed_work_ = 0.0;  // the gas work of the particles removed at an outlet, J
};

}  // namespace dpm
