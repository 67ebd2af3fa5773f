// The run summary (core/app/summary.hpp).
#include "core/app/summary.hpp"

#include "core/app/flow_balance.hpp"

#include <algorithm>
#include <iomanip>
#include <ostream>

#include "core/common/format.hpp"
#include "core/gas/gas_solver.hpp"
#include "kernels/laws/drag.hpp"

namespace dpm {

namespace {

void print_throughput(std::ostream& out, const Scene& s, const Simulation& sim, const Ledger& last, const RunTimes& t) {
  const double wall = t.wall;
  if (!s.has_particles() || !(wall > 0)) return;  // single-phase gas flow: no particle lines
  out << "  throughput " << std::scientific << std::setprecision(3);
  if (s.hard_sphere_model())
    out << static_cast<double>(last.collisions + last.wall_collisions - t.start_events) / wall << " collisions/s ("
        << std::defaultfloat << last.collisions << " pair, " << last.wall_collisions << " wall), " << std::scientific;
  else
    out << static_cast<double>(sim.substeps_done() - t.start_substeps) * sim.particle_count() / wall
        << " particle-substeps/s, ";
  if (sim.time() > t.start_time) out << wall / (sim.time() - t.start_time) << " wall s per simulated s";
  else out << "no step taken";
  out << "\n" << std::defaultfloat;
}

// Hard sphere: how the collisions spread over the particles.
void print_collision_spread(std::ostream& out, const Simulation& sim) {
  const CollisionSpread c = sim.collision_spread();
  if (c.total == 0) return;
  const double per_step = static_cast<double>(c.busiest) / std::max<long>(1, sim.step());
  out << "  collisions by particle: " << c.collided << " of " << c.particles << " particles collided; the busiest "
      << c.top << " (1 %) had " << std::setprecision(3) << 100.0 * c.top_share
      << " % of the particle collisions; the busiest, id " << c.busiest_id << ", " << c.busiest << " (" << per_step
      << " per step), now at (";
  for (size_t k = 0; k < c.busiest_position.size(); ++k) out << (k ? ", " : "") << c.busiest_position[k];
  out << ") m" << std::setprecision(6);
  if (per_step > 10.0)
    out << "; particles that collide this often rest on each other (a static zone, thesis ch. 4 §1): the "
           "hard-sphere model's events there cost the most time, the soft-sphere model's contacts do not";
  out << "\n";
}

// Hard sphere: the event processor that ran and the parallel one's work
// (its undone events depend on thread timing and are not in the series).
void print_event_processor(std::ostream& out, const Scene& s, const Simulation& sim, const Ledger& last) {
  if (s.hard_sphere.processor == EventProcessor::Auto)
    out << "  event processor: " << name_of(sim.event_processor().value_or(EventProcessor::Serial))
        << " (hard_sphere.processor = \"auto\": the parallel one "
        << "from " << kAutoParallelParticles << " particles on 2 or more threads)\n";
  if (sim.event_processor() != EventProcessor::Parallel) return;
  const long ev = last.collisions + last.wall_collisions;
  out << "  parallel events: " << last.regions << " slabs on " << last.threads << " threads";
  if (!last.region_cuts.empty()) {
    out << " (borders at x =";
    for (size_t k = 0; k < last.region_cuts.size() && k < 8; ++k) out << (k ? ", " : " ") << last.region_cuts[k];
    out << (last.region_cuts.size() > 8 ? ", ..." : "") << " m in the last step, balanced by its collisions)";
  }
  out << ", " << last.border_events << " border events processed serially ("
      << (ev > 0 ? 100.0 * last.border_events / ev : 0.0) << " %), " << last.segments << " segments, " << last.undone
      << " events undone, " << last.rollbacks << " steps redone serially (collision limit)";
  if (last.stalls > 0)
    out << "; " << last.stalls
        << " of them because a segment made no progress (a defect of the parallel processor, the results are the"
           " serial reference's: please report the scene)";
  out << "\n";
}

void print_gas(std::ostream& out, const Scene& s, const GasSolver& gas) {
  const GasTotals& gt = gas.totals();
  const double st = std::max<long>(1, gt.steps);
  out << "  gas: " << gas.nx() << " x " << gas.ny() << " cells, " << std::setprecision(3)
      << static_cast<double>(gt.iterations) / st << " pressure corrections per step";
  if (s.gas.linear_solver == GasLinearSolver::Iterative)
    out << ", " << static_cast<double>(gt.linear_iterations) / st << " linear iterations per step";
  out << ", " << gt.factorizations << " factorisations";
  if (gt.reversals > 0)
    out << ", " << static_cast<double>(gt.reversals) / st << " face flow reversals per step (upwind side held on "
        << gt.held_faces << " faces in " << gt.held_steps << " steps)";
  out << "; " << std::scientific
      << (gt.seconds > 0 ? static_cast<double>(gas.nx()) * gas.ny() * gt.steps / gt.seconds : 0.0)
      << " cell-updates/s, linear solver " << std::defaultfloat << std::setprecision(3)
      << (gt.seconds > 0 ? 100.0 * gt.linear_seconds / gt.seconds : 0.0) << " % of the gas time\n";
  out << "  gas mass " << gas.gas_mass() << " kg/m; in " << gt.inflow_mass << " kg/m, out " << gt.outflow_mass
      << " kg/m since t = 0; last step: residual " << gas.last_step().residual << ", Courant number "
      << gas.last_step().courant << "; memory " << human_bytes(static_cast<double>(gas.bytes())) << "\n";
}

// A coupled scene: each species' u_mf (Wen & Yu) in the scene's gas.
void print_minimum_fluidisation(std::ostream& out, const Scene& s, const GasSolver* gas) {
  if (!s.coupled() || !(s.effects.g() > 0)) return;
  const std::streamsize precision = out.precision(3);
  out << "  u_mf (Wen-Yu, the scene's gas):";
  const char* sep = " ";
  for (const SpeciesSpec& sp : s.particles.species) {
    out << sep << sp.name << " "
        << wen_yu_minimum_fluidisation_velocity(sp.diameter, sp.density, s.gas.reference_density(), s.gas.viscosity,
                                                s.effects.g())
        << " m/s";
    sep = ", ";
  }
  out << "\n";
  // the packing's own: Ergun at the mean void fraction of the dense cells
  // (below 0.8, Ergun's range in eq 2.67: the freeboard and bubbles left out)
  if (gas) {
    double sum = 0.0;
    long cells = 0;
    for (int j = 1; j <= gas->ny(); ++j)
      for (int i = 1; i <= gas->nx(); ++i) {
        const double e = gas->void_fraction_at(i, j);
        if (e < 0.8) {
          sum += e;
          ++cells;
        }
      }
    if (cells > 0) {
      const double eps = sum / cells;
      out << "  u_mf (Ergun at the bed's mean void fraction " << eps << " over its " << cells
          << " cells below 0.8, now):";
      sep = " ";
      for (const SpeciesSpec& sp : s.particles.species) {
        out << sep << sp.name << " "
            << ergun_minimum_fluidisation_velocity(eps, sp.diameter, sp.density, s.gas.reference_density(),
                                                   s.gas.viscosity, s.effects.g())
            << " m/s";
        sep = ", ";
      }
      out << "\n";
    }
  }
  out.precision(precision);
}

void print_particles(std::ostream& out, const Simulation& sim, const Ledger& last) {
  out << "  energy: kinetic " << last.kinetic << " J, potential " << last.potential << " J, rotational "
      << last.rotational << " J, elastic " << last.elastic << " J, dissipated " << last.dissipated << " J, total "
      << last.total << " J\n";
  out << "  contacts: " << last.pair_contacts << " particle, " << last.wall_contacts << " wall; max overlap "
      << 100 * last.max_overlap << " % of D; " << last.list_rebuilds << " list rebuilds; memory "
      << human_bytes(static_cast<double>(sim.bytes())) << "\n";
}

// Feeds and outlets: the counts, the removed mass and momentum, and the
// steady state (core/app/flow_balance.hpp).
void print_open(std::ostream& out, const Scene& s, const Ledger& l, const RunTimes& t) {
  const OpenFlowCounts& o = l.open;
  out << "  open boundaries: " << l.particles << " particles in the domain = " << s.particle_count() << " initial + "
      << o.fed << " fed - " << o.removed << " removed; " << o.carried << " carried over to the next step ("
      << o.carried_total << " step-particles carried in all); fed " << o.fed_mass << " kg, removed " << o.removed_mass
      << " kg with momentum (" << o.removed_momentum[0] << ", " << o.removed_momentum[1];
  if (s.dimension == 3) out << ", " << o.removed_momentum[2];
  out << ") kg m/s\n";
  if (!s.particles.feeds.empty()) {
    out << "  steady state (outlet mass within " << 100 * FlowBalance::kTolerance << " % of the fed mass over "
        << FlowBalance::kWindow << " s): ";
    if (t.steady_from >= 0) out << "reached at t = " << t.steady_from << " s";
    else out << "not reached";
    out << "; last " << FlowBalance::kWindow << " s: fed " << t.window_fed << " kg, removed " << t.window_removed
        << " kg\n";
  }
}

}  // namespace

void print_summary(std::ostream& out, const Scene& s, const Simulation& sim, const Ledger& last, const RunTimes& t,
                   const BubbleReports& reports, const OutputFile& file) {
  out << "summary: " << s.name << ", " << sim.particle_count() << " particles, t = " << sim.time() << " s in "
      << human_time(t.wall) << " (" << sim.step() << " steps, " << sim.substeps_done() << " contact sub-steps)\n";
  if (t.start_time > 0)
    out << "  resumed from the checkpoint at t = " << t.start_time << " s: the wall time and the throughput are "
        << "those of the resumed part\n";
  print_throughput(out, s, sim, last, t);
  if (s.hard_sphere_model()) {
    print_collision_spread(out, sim);
    print_event_processor(out, s, sim, last);
  }
  out << "  stages:";
  for (auto& [name, st] : sim.stages())
    out << " " << name << " " << std::fixed << std::setprecision(3) << st.seconds << " s (" << st.calls << " calls);";
  out << std::defaultfloat << " output " << std::setprecision(3) << t.output << " s\n";
  if (const GasSolver* gas = sim.gas()) print_gas(out, s, *gas);
  print_minimum_fluidisation(out, s, sim.gas());
  if (s.has_particles()) print_particles(out, sim, last);
  if (s.particles.open()) print_open(out, s, last, t);
  reports.print(out);
  out << "  output: " << file.path() << " (" << file.snapshots_written() << " snapshots), " << file.xdmf_path() << "\n";
  if (t.checkpoints > 0)
    out << "  checkpoint: " << t.checkpoint_path << " (" << human_bytes(t.checkpoint_bytes) << "; " << t.checkpoints
        << " written in " << std::setprecision(3) << t.checkpoint << " s)\n";
}

}  // namespace dpm
