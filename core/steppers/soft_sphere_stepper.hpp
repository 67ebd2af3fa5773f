#pragma once
// Soft-sphere stepper (thesis ch. 2 §3): external forces once per DT, then
// contact sub-steps of DT_contact = DT / contact_substeps, with a Verlet list
// rebuilt whenever a particle has moved half the skin.
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <utility>

#include "core/steppers/coupling_stage.hpp"
#include "core/steppers/open_boundaries.hpp"
#include "core/steppers/particle_transfer.hpp"
#include "core/steppers/simulation.hpp"
#include "core/steppers/statistics_stage.hpp"
#include "core/steppers/stepper_support.hpp"
#include "core/steppers/view_state.hpp"
#include "kernels/common/integrate.hpp"
#include "kernels/soft_sphere/contact_forces.hpp"
#include "kernels/soft_sphere/discrete_gradient.hpp"
#include "kernels/soft_sphere/ledger.hpp"
#include "kernels/soft_sphere/verlet_substep.hpp"
#include "kernels/statistics/tracers.hpp"

namespace dpm {

template <class Space, int D>
class SoftSphereStepper final : public Simulation {
  static constexpr int R = SpinDim<D>::value;

 public:
  SoftSphereStepper(const Scene& s, const HostParticles& hp, std::string backend)
      : scene_(s), backend_(std::move(backend)), stats_(s, hp.size()) {
    if (s.tracers.enabled()) tracers_.emplace(s.tracers.ids);
    const long n = hp.size();
    upload_particles<Space, D>(hp, p_);
    // contact parameters per pair kind
    const int S = s.species_count();
    tab_.species = S;
    tab_.pair = Kokkos::View<SoftSphereParams*, typename Space::memory_space>("dpm::contact::pair", S * S);
    tab_.wall = Kokkos::View<SoftSphereParams*, typename Space::memory_space>("dpm::contact::wall", S);
    auto hpair = Kokkos::create_mirror_view(tab_.pair);
    auto hwall = Kokkos::create_mirror_view(tab_.wall);
    const double kn = s.soft_sphere.normal_stiffness,
                 kt = s.soft_sphere.tangential_stiffness_ratio * s.soft_sphere.normal_stiffness;
    for (int a = 0; a < S; ++a) {
      for (int b = 0; b < S; ++b) {
        const CollisionSpec& c = s.collisions.pair[a * S + b];
        hpair(a * S + b) = make_soft_sphere_params(c.restitution, c.friction, c.tangential_restitution, kn, kt);
      }
      const CollisionSpec& c = s.collisions.wall[a];
      hwall(a) = make_soft_sphere_params(c.restitution, c.friction, c.tangential_restitution, kn, kt);
    }
    Kokkos::deep_copy(tab_.pair, hpair);
    Kokkos::deep_copy(tab_.wall, hwall);

    box_.length[0] = s.domain.width;
    box_.length[1] = s.domain.height;
    box_.length[2] = D == 3 ? s.domain.depth : 0.0;
    box_.open = open_walls(s);
    if (s.particles.open()) open_ = std::make_unique<OpenBoundaries<Space, D>>(scene_, hp);
    double dmax = 0.0;
    for (long i = 0; i < n; ++i) dmax = std::max(dmax, 2.0 * hp.radius[i]);
    if (n == 0 || s.particles.open()) dmax = std::max(dmax, s.max_diameter());  // fed particles: the species' sizes
    skin_ = s.soft_sphere.neighbor_skin * dmax;
    grid_ = make_cell_grid<D>(box_.length, dmax + skin_);
    g_ = s.effects.g();
    dt_ = s.time.dt;
    dtc_ = s.time.contact_dt();
    if (s.time.integrator == Integrator::DiscreteGradient) {  // its state exists only when it is used
      size_dg_state();
      // A position carries a round-off of eps * (box size); through the
      // stiffest spring it moves a velocity by k h / m times that, which is
      // where the iteration stops improving.
      double m_min = std::numeric_limits<double>::infinity(), k_max = 0.0, len = 0.0;
      for (long i = 0; i < n; ++i) m_min = std::min(m_min, hp.mass[i]);
      for (const SpeciesSpec& sp : s.particles.species)  // (fed particles)
        if (s.particles.open()) m_min = std::min(m_min, sp.density * M_PI / 6.0 * std::pow(sp.min_diameter(), 3));
      for (int k = 0; k < D; ++k) len = std::max(len, box_.length[k]);
      k_max = s.soft_sphere.normal_stiffness * std::max(1.0, s.soft_sphere.tangential_stiffness_ratio);
      if (n > 0 || s.particles.open())
        dg_floor_ = 4.0 * std::numeric_limits<double>::epsilon() * len * k_max * dtc_ / m_min;
    }
    if (s.coupled()) gas_ = std::make_unique<GasCoupling<Space, D>>(s, p_, backend_ != "serial");
    rebuild();
    timer_("contact", [&] { contact_forces<Space, D>(p_, nl_, tab_, box_, 0.0); });
    Ledger l0 = ledger();
    elastic0_ = l0.elastic;
    sample_statistics();
  }

  void advance() override {
    const bool verlet = scene_.time.integrator == Integrator::Verlet;
    const double half_skin2 = 0.25 * skin_ * skin_;
    // the gas force, held constant over DT: one impulse of DT at its start
    // ("euler", with gravity in the same kick), or half of it at the start
    // and half at the end (the others apply gravity in every sub-step)
    const bool euler = scene_.time.integrator == Integrator::Euler;
    const double h_gas = euler ? dt_ : 0.5 * dt_;
    if (gas_) gas_->begin_step(p_, h_gas, euler ? g_ : 0.0, timer_);
    // euler (thesis): external impulse once per DT; verlet and
    // discrete-gradient: the external acceleration enters every sub-step
    if (euler && !gas_ && g_ != 0.0) timer_("gravity", [&] { gravity_kick<Space, D>(p_, g_, dt_); });
    const double ga = verlet ? g_ : 0.0;
    if (verlet) {
      // first half kick and drift with the forces of the last evaluation,
      // then per contact sub-step: every contact evaluated once (half list),
      // gathered per particle and integrated (kernels/soft_sphere/contact_forces.hpp)
      double d2;
      timer_("integrate", [&] { d2 = kick_drift<Space, D>(p_, nl_.x_build, 0.5 * dtc_, dtc_, 0.5, false, ga); });
      for (int s = 0; s < scene_.time.contact_substeps; ++s) {
        if (d2 > half_skin2) rebuild();
        const bool last = s + 1 == scene_.time.contact_substeps;
        timer_("contact", [&] {
          contact_pairs<Space, D>(p_, nl_, tab_, box_, dtc_);
          d2 = contact_step<Space, D>(p_, nl_, dtc_, ga, last);
        });
        ++substeps_;
      }
    } else if (scene_.time.integrator == Integrator::DiscreteGradient) {
      for (int s = 0; s < scene_.time.contact_substeps; ++s) {
        double d2 = 0.0, vmax = 0.0;
        timer_("contact", [&] { d2 = dg_substep(vmax); });
        // the list must hold every pair that can touch during the next
        // sub-step, which moves a particle by at most about dt vmax
        const double reach = 0.5 * skin_ - 2.0 * dtc_ * vmax;
        if (reach <= 0.0 || d2 > reach * reach) rebuild();
        ++substeps_;
      }
    } else {
      for (int s = 0; s < scene_.time.contact_substeps; ++s) {
        double d2;
        timer_("contact", [&] { contact_forces<Space, D>(p_, nl_, tab_, box_, dtc_); });
        timer_("integrate", [&] { d2 = kick_drift<Space, D>(p_, nl_.x_build, dtc_, dtc_, 1.0, true, 0.0); });
        if (d2 > half_skin2) rebuild();
        ++substeps_;
      }
    }
    if (gas_ && !euler) gas_->kick(p_, h_gas, 0.0, timer_);
    ++step_;
    time_ = step_ * dt_;
    if (open_) timer_("open", [&] { exchange(); });
    sample_statistics();
  }

  double time() const override { return time_; }
  long step() const override { return step_; }
  long particle_count() const override { return p_.size(); }
  long substeps_done() const override { return substeps_; }
  std::string backend() const override { return backend_; }
  const std::map<std::string, StageStat>& stages() const override { return timer_.stages(); }
  std::size_t bytes() const override {
    return p_.bytes() + nl_.bytes() + cl_.bytes() + dg_.bytes() + (gas_ ? gas_->bytes() : 0);
  }
  const GasSolver* gas() const override { return gas_ ? &gas_->solver() : nullptr; }
  long iterations() const { return iterations_; }

  Ledger ledger() override {
    LedgerSums s;
    timer_("diagnostics", [&] { s = ledger_sums<Space, D>(p_, nl_, tab_, box_, g_); });
    Ledger l;
    l.time = time_;
    l.kinetic = s.kinetic;
    l.rotational = s.rotational;
    l.potential = s.potential;
    l.elastic = s.elastic;
    l.dissipated = -s.work - (s.elastic - elastic0_);  // eq 2.51 summed over all contacts
    if (gas_) gas_->fill_ledger(l);
    l.total = l.kinetic + l.rotational + l.potential + l.elastic + l.dissipated - l.from_gas;  // eq 4.12
    l.particles = p_.size();
    if (open_) {  // the removed particles' contact work, and the energy through the boundaries
      l.open = open_->counts();
      l.dissipated -= l.open.removed_work;
      l.total += -l.open.removed_work + l.open.removed_energy - l.open.fed_energy;
    }
    l.pair_contacts = s.pair_contacts;
    l.wall_contacts = s.wall_contacts;
    l.max_overlap = s.max_overlap;
    l.list_rebuilds = rebuilds_;
    l.iterations = iterations_;
    if (!stats_.empty()) timer_("statistics", [&] { l.segregation_values = stats_.series_values(p_); });
    if (!s.finite) fail_nonfinite();
    if (s.max_overlap > scene_.soft_sphere.max_overlap) fail_overlap(s.max_overlap);
    return l;
  }

  HostParticles snapshot() const override { return download_particles<Space, D>(p_); }

  // The checkpoint (docs/output.md): the particles with their last contact
  // forces and work, the contact list with its tangential histories and
  // slots (its order fixes the order of every force sum), the counters, the
  // elastic energy at t = 0 and the gas. The cell list, the
  // discrete-gradient iterates and the build buffers are rebuilt or
  // rewritten before they are read.
  std::vector<StatisticsResult> statistics() const override { return stats_.results(p_); }
  std::vector<double> tracer_state() const override { return tracers_ ? (*tracers_)(p_) : std::vector<double>{}; }

  void save_state(StateWriter& w) const override {
    stats_.save(w);
    for_each_state(*this, w);
    if (open_) open_->save(w);
    if (gas_) gas_->save_state(w);
  }

  void restore_state(const StateReader& r) override {
    stats_.restore(r);
    for_each_state(*this, r);
    time_ = step_ * dt_;
    if (open_) {
      open_->restore(r);
      size_dg_state();
    }
    if (dg_.x0.extent(0) > 0 && dg_.xi_new.extent(0) != nl_.xi.extent(0)) {
      dg_.xi_new = decltype(dg_.xi_new)("dpm::dg::xi_new", nl_.xi.extent(0));
      dg_.f_t = decltype(dg_.f_t)("dpm::dg::f_t", nl_.xi.extent(0));
    }
    if (gas_) gas_->restore_state(r);
  }

 private:
  // The checkpoint's items (save_state, restore_state): S is this stepper
  // (const when saving), A a StateWriter or a const StateReader.
  template <class S, class A>
  static void for_each_state(S& s, A& a) {
    particle_state(a, s.p_);
    state_item(a, "contacts/offset", s.nl_.offset);
    state_item(a, "contacts/partner", s.nl_.partner);
    state_item(a, "contacts/slot", s.nl_.slot);
    state_item(a, "contacts/first_slot", s.nl_.first_slot);
    state_item(a, "contacts/xi", s.nl_.xi);
    state_item(a, "contacts/sqrt_meff", s.nl_.sqrt_meff);
    state_item(a, "contacts/force", s.nl_.force);
    state_item(a, "contacts/arm", s.nl_.arm);
    state_item(a, "contacts/x_build", s.nl_.x_build);
    state_item(a, "contacts/own_force", s.nl_.own_force);
    state_item(a, "contacts/own_torque", s.nl_.own_torque);
    state_item(a, "contacts/owned", s.nl_.owned);
    state_item(a, "contacts/total", s.nl_.total);
    state_item(a, "contacts/capacity", s.nl_.capacity);
    state_item(a, "stepper/step", s.step_);
    state_item(a, "stepper/substeps", s.substeps_);
    state_item(a, "stepper/rebuilds", s.rebuilds_);
    state_item(a, "stepper/iterations", s.iterations_);
    state_item(a, "stepper/elastic0", s.elastic0_);
  }

  void sample_statistics() {
    if (stats_.empty()) return;
    timer_("statistics", [&] { stats_.sample(p_, time_, gas_ ? &gas_->solver() : nullptr); });
  }

  // The open boundaries' exchange at the end of a step (removal at the
  // outlets, the feeds; core/steppers/open_boundaries.hpp): the contact
  // histories of the survivors carried through the change into the list
  // rebuilt for the new particle set.
  void exchange() {
    const ParticleResize<Space> z = open_->exchange(p_, step_, dt_);
    if (!z.changed()) return;
    nl_ = remap_contact_list(nl_, z);
    if (gas_) gas_->resize(z);
    size_dg_state();
    rebuild();
  }
  // The discrete-gradient iterates for the current count (rewritten in every
  // sub-step before they are read).
  void size_dg_state() {
    const long n = p_.size();
    if (scene_.time.integrator != Integrator::DiscreteGradient || dg_.x0.extent(0) == static_cast<size_t>(n)) return;
    dg_.x0 = decltype(dg_.x0)("dpm::dg::x0", n);
    dg_.v0 = decltype(dg_.v0)("dpm::dg::v0", n);
    dg_.w0 = decltype(dg_.w0)("dpm::dg::w0", n);
  }

  void rebuild() {
    timer_("neighbor", [&] {
      bin_particles<Space, D>(p_.x, p_.size(), grid_, cl_);
      build_contact_list<Space, D>(p_.x, p_.radius, p_.mass, p_.size(), skin_, box_, grid_, cl_, nl_);
      if (dg_.x0.extent(0) > 0 && dg_.xi_new.extent(0) != nl_.xi.extent(0)) {
        dg_.xi_new = decltype(dg_.xi_new)("dpm::dg::xi_new", nl_.xi.extent(0));
        dg_.f_t = decltype(dg_.f_t)("dpm::dg::f_t", nl_.xi.extent(0));
      }
    });
    ++rebuilds_;
  }

  // One discrete-gradient contact sub-step (kernels/soft_sphere/discrete_gradient.hpp):
  // fixed-point iteration to scene.time.iteration_tolerance of the largest speed.
  // Returns the largest squared displacement since the list build and sets
  // vmax to the largest speed at the start of the sub-step.
  double dg_substep(double& vmax) {
    vmax = dg_begin<Space, D>(p_, dg_, dtc_, g_);
    const double tol = std::max(scene_.time.iteration_tolerance * (vmax + std::abs(g_) * dtc_), dg_floor_);
    double change = 0.0;
    for (int it = 0; it < scene_.time.max_iterations; ++it) {
      dg_contact_pairs<Space, D>(p_, dg_, nl_, tab_, box_, dtc_, it == 0);
      change = dg_update<Space, D>(p_, dg_, nl_, dtc_, g_);
      ++iterations_;
      if (!(change > tol)) {
        const double d2 = dg_finish<Space, D>(p_, dg_, nl_, dtc_);
        std::swap(nl_.xi, dg_.xi_new);  // the new histories; the old buffer is the next sub-step's scratch
        return d2;
      }
    }
    std::ostringstream o;
    o.precision(4);
    o << "the discrete-gradient iteration did not converge in time.max_iterations = " << scene_.time.max_iterations
      << " iterations at t = " << time_ << " s (last velocity change " << change << " m/s, tolerance " << tol
      << " m/s). The contact sub-step is too long for the stiffness: raise "
      << "time.contact_substeps (or time.max_iterations), or use integrator = \"verlet\".";
    if (!std::isfinite(change)) fail_nonfinite();
    throw NumericalError(o.str());
  }

  std::string where(long i, const HostParticles& hp) const { return particle_where(scene_, hp, i, 5); }

  [[noreturn]] void fail_nonfinite() const {
    HostParticles hp = snapshot();
    const long bad = first_nonfinite(hp);
    std::ostringstream o;
    o << "the particle state became non-finite (NaN or infinity) at t = " << time_ << " s";
    if (bad >= 0) o << ", first at particle " << hp.id[bad];
    o << ". The contact step is probably too large for the stiffness or the impact velocities: raise "
         "time.contact_substeps or lower soft_sphere.normal_stiffness.";
    throw NumericalError(o.str());
  }

  [[noreturn]] void fail_overlap(double ov) const {
    HostParticles hp = snapshot();
    // find the worst pair on the host (rare path)
    long a = -1, b = -1;
    double worst = 0.0;
    const long n = hp.size();
    for (long i = 0; i < n; ++i) {
      for (int k = 0; k < D; ++k) {
        double gap0 = hp.position[i * D + k], gap1 = box_.length[k] - hp.position[i * D + k];
        double o0 = (hp.radius[i] - std::min(gap0, gap1)) / (2 * hp.radius[i]);
        if (o0 > worst) {
          worst = o0;
          a = i;
          b = -1 - k;
        }
      }
    }
    auto nlh_off = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl_.offset);
    auto nlh_p = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl_.partner);
    for (long i = 0; i < n; ++i)
      for (int e = nlh_off(i); e < nlh_off(i + 1); ++e) {
        const int j = nlh_p(e);
        if (j < 0) continue;
        double d2 = 0;
        for (int k = 0; k < D; ++k) {
          double d = hp.position[j * D + k] - hp.position[i * D + k];
          d2 += d * d;
        }
        double o = (hp.radius[i] + hp.radius[j] - std::sqrt(d2)) / (2 * std::min(hp.radius[i], hp.radius[j]));
        if (o > worst) {
          worst = o;
          a = i;
          b = j;
        }
      }
    std::ostringstream o;
    o.precision(4);
    o << "overlap of " << 100.0 * ov << " % of the diameter at t = " << time_
      << " s exceeds soft_sphere.max_overlap = " << 100.0 * scene_.soft_sphere.max_overlap << " %";
    if (a >= 0) {
      o << ": " << where(a, hp);
      if (b >= 0) o << " and " << where(b, hp);
      else o << " against the " << (b == -1 ? "x" : b == -2 ? "y" : "z") << " walls";
    }
    o << ". The contacts are too soft for the load or the impact velocity: raise soft_sphere.normal_stiffness "
         "(and time.contact_substeps to keep more than 3 steps per contact).";
    throw NumericalError(o.str());
  }

  Scene scene_;
  std::string backend_;
  ParticleViews<Space, D> p_;
  ContactList<Space, D> nl_;
  CellList<Space> cl_;
  ContactTables<Space> tab_;
  BoxGeometry box_;
  CellGrid<D> grid_;
  double skin_ = 0, g_ = 0, dt_ = 0, dtc_ = 0, time_ = 0, elastic0_ = 0;
  DgState<Space, D> dg_;
  std::unique_ptr<GasCoupling<Space, D>> gas_;  // a coupled scene's gas and coupling stage, else null
  double dg_floor_ = 0.0;                       // round-off floor of the iteration's velocity change
  long step_ = 0, substeps_ = 0, rebuilds_ = 0, iterations_ = 0;
  ParticleStatistics<Space, D> stats_;              // the scene's [[statistics]] (none: nothing sampled)
  std::optional<TracerGather<Space, D>> tracers_;   // the scene's [tracers] (none: nothing gathered)
  std::unique_ptr<OpenBoundaries<Space, D>> open_;  // feeds and outlets (null without them)
  StageTimer timer_;
};

}  // namespace dpm
