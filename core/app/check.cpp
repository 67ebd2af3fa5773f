// dpm check: validates a scene and prints the derived quantities a user
// needs to trust it (README, docs/scenes.md).
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <ostream>

#include "core/app/commands.hpp"
#include "core/common/format.hpp"
#include "core/placement/particles.hpp"
#include "core/scene/scene.hpp"
#include "core/steppers/simulation.hpp"
#include "kernels/laws/drag.hpp"
#include "kernels/laws/void_fraction.hpp"

namespace dpm {

namespace {

// The [gas] table: grid, gas, solver, boundaries.
void print_gas(const Scene& s, std::ostream& out) {
  const GasSpec& g = s.gas;
  const double dx = s.domain.width / g.nx, dy = s.domain.height / g.ny;
  out << "gas: " << g.nx << " x " << g.ny << " cells of " << dx * 1e3 << " x " << dy * 1e3
      << " mm; M = " << g.molar_mass << " kg/mol, T = " << g.temperature << " K, rho = " << g.reference_density()
      << " kg/m^3 at the reference " << g.pressure << " Pa (eq 3.3), mu = " << g.viscosity << " Pa s\n";
  out << "  convection " << (g.convection == GasConvection::Upwind ? "upwind" : "van Leer (TVD)")
      << ", pressure correction to a relative mass residual of " << g.tolerance << " (at most " << g.max_iterations
      << " corrections per step), "
      << (g.linear_solver == GasLinearSolver::Direct ? "sparse direct linear solver"
                                                     : "iterative linear solver (CG / BiCGSTAB)")
      << "\n  DT = " << s.time.dt << " s is " << s.time.dt / gas_viscous_dt_limit(g, s.domain.width, s.domain.height)
      << " of the explicit viscous limit (needs <= 1)\n";
  out << "  boundaries (parts of a side without a segment are no-slip walls):\n";
  double fastest = 0.0;
  for (const GasBoundarySpec& b : g.boundaries) {
    const bool horizontal = b.side == GasSide::Bottom || b.side == GasSide::Top;
    const double h = horizontal ? dx : dy;
    out << "    " << b.key << ": " << name_of(b.side) << " " << (horizontal ? "x" : "y") << " = [" << b.lo << ", "
        << b.hi << "] m (" << std::lround((b.hi - b.lo) / h) << " cells), " << name_of(b.kind);
    if (b.kind == CellFlag::Influx) {
      out << " at " << b.velocity << " m/s superficial (" << b.velocity / b.void_fraction
          << " m/s through the void fraction " << b.void_fraction << ")";
      if (b.from > 0.0 || std::isfinite(b.until))
        out << " for " << b.from << " <= t < " << b.until << " s, " << b.inactive_velocity << " m/s otherwise";
      fastest = std::max(fastest, std::max(b.velocity, b.inactive_velocity) / b.void_fraction / h);
    } else if (b.kind == CellFlag::Pressure) {
      out << " at " << b.pressure << " Pa";
    }
    out << "\n";
  }
  if (fastest > 0.0)
    out << "  Courant number of the fastest influx: " << fastest * s.time.dt << " (the run stops above 1)\n";
}

// The [[probes]] (coupled and gas-only scenes).
void print_probes(const Scene& s, std::ostream& out) {
  for (const ProbeSpec& pr : s.probes) {
    if (pr.kind == ProbeKind::Bubble && pr.at == BubbleTarget::Largest)
      out << "  probe " << pr.name << ": equivalent diameter of the largest bubble in the bed (void fraction > "
          << pr.threshold << "; the cells connected to the top row are the freeboard, not a bubble), series column "
          << pr.column() << "\n";
    else if (pr.kind == ProbeKind::Bubble)
      out << "  probe " << pr.name << ": equivalent diameter of the bubble (void fraction > " << pr.threshold
          << ") holding (" << pr.x << ", " << pr.y << ") m, series column " << pr.column() << "\n";
    else
      out << "  probe " << pr.name << ": gas pressure at (" << pr.x << ", " << pr.y << ") m, series column "
          << pr.column() << "\n";
  }
}

// Particles per species, their mass and u_mf, and the bed weight.
void print_particles(const Scene& s, const HostParticles& p, std::ostream& out) {
  const int S = s.species_count();
  double total_mass = 0.0;
  std::vector<double> mass(S, 0.0);
  std::vector<long> count(S, 0);
  for (long i = 0; i < p.size(); ++i) {
    mass[p.species[i]] += p.mass[i];
    count[p.species[i]] += 1;
    total_mass += p.mass[i];
  }
  const double g = s.effects.g();
  out << "particles: " << p.size() << ", mass " << total_mass << " kg\n";
  for (int a = 0; a < S; ++a) {
    const auto& sp = s.particles.species[a];
    out << "  " << sp.name << ": " << count[a] << " particles, " << mass[a] << " kg, D = " << sp.diameter * 1e3
        << " mm";
    if (sp.size_kind == SizeKind::Lognormal)
      out << " (log-normal, sigma " << sp.geometric_std * 1e3 << " mm, sieved to [" << sp.min_diameter() * 1e3 << ", "
          << sp.max_diameter() * 1e3 << "] mm)";
    out << ", rho = " << sp.density << " kg/m^3";
    if (g > 0)
      out << ", u_mf (Wen-Yu, " << (s.gas.enabled ? "the scene's gas" : "air") << ") = " << std::setprecision(3)
          << wen_yu_minimum_fluidisation_velocity(sp.diameter, sp.density, s.gas.reference_density(), s.gas.viscosity,
                                                  g)
          << std::setprecision(6) << " m/s";
    out << "\n";
  }
  if (s.dimension == 3) {
    out << "bed weight per area: " << total_mass * g / (s.domain.width * s.domain.depth) << " Pa\n";
  } else {
    out << "bed weight per width: " << total_mass * g / s.domain.width << " N/m";
    out << "; per area of a one-diameter-deep layer: " << total_mass * g / (s.domain.width * s.max_diameter())
        << " Pa\n";
  }
}

// The gas, the coupling and the probes of a scene with particles and gas.
void print_coupling(const Scene& s, const HostParticles& p, std::ostream& out) {
  print_gas(s, out);
  out << "coupling: "
      << (s.gas.coupling == CouplingMode::TwoWay ? "two-way" : "one-way (the particles do not act on the gas)")
      << ", drag " << name_of(s.gas.drag) << ", equation of motion "
      << (s.effects.forces == ForceSet::Riser ? "eq 7.1 (riser)" : "eq 2.66 (bubbling)")
      << ", forces on the particles:" << (s.effects.drag ? " drag" : "")
      << (s.effects.pressure_gradient ? " pressure-gradient" : "")
      << (s.effects.lift_saffman
              ? (s.effects.lift_shear == LiftShear::Thesis ? " Saffman-lift (eq 7.5 as printed)" : " Saffman-lift")
              : "")
      << (s.effects.lift_magnus ? " Magnus-lift" : "") << (s.effects.rotational_drag ? " rotational-drag" : "")
      << (!s.effects.drag && !s.effects.pressure_gradient && !s.effects.lift_saffman && !s.effects.lift_magnus &&
                  !s.effects.rotational_drag
              ? " none"
              : "")
      << (s.effects.lift_reaction ? "; the lift's reaction on the gas" : "") << "; void-fraction floor "
      << s.gas.void_fraction_floor << "\n";
  if (s.dimension == 2) {
    // eq 3.12: a particle's reaction acts on a cell of virtual depth 2 3^-3/4 D_p
    double w = 0.0;
    for (long i = 0; i < p.size(); ++i) w += p.mass[i] * s.effects.g() / virtual_depth(2.0 * p.radius[i]);
    out << "  bed weight per cross-section with the virtual depth of eq 3.12: " << w / s.domain.width
        << " Pa (the pressure drop of a fluidised bed)\n";
  }
  print_probes(s, out);
}

// Soft sphere: the contact time of every pair kind against DT_contact.
void print_contact_times(const Scene& s, std::ostream& out) {
  out << "contact times (eq 2.55; B2 = 1/m_a + 1/m_b, 1/m_a against a wall), smallest particles:\n";
  double worst = std::numeric_limits<double>::infinity();
  for (const PairContactTime& c : contact_times(s)) {
    worst = std::min(worst, c.shortest());
    out << "  " << c.pair << ": normal " << c.normal << " s (" << c.normal / s.time.contact_dt()
        << " contact steps), tangential " << c.tangential << " s (" << c.tangential / s.time.contact_dt() << ")\n";
  }
  out << "  smallest contact time / DT_contact = " << worst / s.time.contact_dt() << " (needs > 3, thesis §5.3)\n";
}

// Hard sphere: the neighbour square (thesis §2.4, Fig 6.1) and what it
// tolerates, the limits, the event processor, the bed depth.
void print_hard_sphere(const Scene& s, long n, std::ostream& out) {
  const HardSphereSpec& h = s.hard_sphere;
  const std::vector<SpeciesSpec>& sp = s.particles.species;
  const int S = s.species_count();
  const double L = h.neighbor_list_size, dmin = s.min_diameter();
  out << "hard-sphere neighbour list: square (cube) of side " << L << " (R_a + R_b) per pair";
  for (int a = 0; a < S; ++a)
    for (int b = a; b < S; ++b)
      out << (a + b ? ", " : ": ") << sp[a].name << "-" << sp[b].name << " "
          << L * 0.5 * (sp[a].diameter + sp[b].diameter) * 1e3 << " mm";
  const double margin = (0.5 * L - 1.0) * dmin;
  out << "\n  list margin (D_nblist/2 - 1) D_min = " << margin * 1e3 << " mm; rebuilt ";
  if (h.neighbor_list_interval > 0)
    out << "every " << h.neighbor_list_interval << " steps (" << h.neighbor_list_interval * s.time.dt << " s) and ";
  out << "when a particle has moved " << 0.125 * margin * 1e3 << " mm; a relative speed above about "
      << std::setprecision(3) << 0.75 * margin / s.time.dt << std::setprecision(6)
      << " m/s within one step can miss a collision (then exit 3)\n";
  out << "  elastic below (MINCO) " << h.elastic_below << " m/s; at most " << h.max_collisions_per_particle
      << " collisions per particle per step; overlap tolerance " << h.overlap_tolerance
      << " of the smaller diameter; event search " << name_of(h.event_search) << "\n";
  out << "  event processor " << name_of(h.processor);
  if (h.processor == EventProcessor::Auto)
    out << " (the parallel one from " << kAutoParallelParticles
        << " particles on 2 or more threads: " << (n >= kAutoParallelParticles ? "parallel" : "serial")
        << " here with 2 or more threads)";
  if (h.parallel(n, 2))
    out << "; parallel: " << h.regions << " slabs along x, borders " << name_of(h.region_cuts)
        << (h.region_cuts == RegionCuts::Balanced ? " by the last step's collisions" : " widths");
  out << "\n";
  if (s.dimension == 3) {
    double d = 0.0;
    for (const auto& x : sp) d = std::max(d, x.diameter);
    out << "  bed depth " << s.domain.depth / d << " particle diameters"
        << (s.domain.depth < 5.0 * d ? " (below 5: the run stops with exit code 3, thesis ch. 4 §6)"
                                     : " (>= 5, thesis ch. 4 §6)")
        << "\n";
  }
}

// A scene without particles: the gas and its probes.
void print_gas_only(const Scene& s, std::ostream& out) {
  out << " m, duration " << s.duration << " s, DT = " << s.time.dt << " s: a single-phase gas flow (no particles)\n";
  print_gas(s, out);
  print_probes(s, out);
  const double snaps = std::floor(s.duration / s.time.output_interval + 1e-9) + 2;
  out << "expected memory: " << human_bytes(static_cast<double>(estimate_bytes(s))) << "; output file about "
      << human_bytes(snaps * (s.gas.nx + 1.0) * (s.gas.ny + 1.0) * 8.0 * 6.0) << " for " << static_cast<long>(snaps)
      << " snapshots\n";
}

void print_with_particles(const Scene& s, const HostParticles& p, std::ostream& out) {
  out << " m, duration " << s.duration << " s, model " << name_of(s.particles.model) << "\n";
  if (s.hard_sphere_model())
    out << "  DT = " << s.time.dt << " s (external forces; collisions event-driven inside it)\n";
  else
    out << "  DT = " << s.time.dt << " s, DT_contact = " << s.time.contact_dt() << " s (" << s.time.contact_substeps
        << " sub-steps), integrator " << name_of(s.time.integrator) << "\n";
  print_particles(s, p, out);
  if (s.coupled()) print_coupling(s, p, out);
  if (s.particles.model == ParticleModel::SoftSphere) print_contact_times(s, out);
  if (s.hard_sphere_model()) print_hard_sphere(s, p.size(), out);
  const double snaps = std::floor(s.duration / s.time.output_interval + 1e-9) + 2;
  const double file_bytes = snaps * p.size() * (8.0 * (2 * s.dimension + (s.dimension == 2 ? 1 : 3) + 1) + 8.0);
  out << "expected memory: " << human_bytes(static_cast<double>(estimate_bytes(s))) << " ("
      << estimate_bytes(s) / std::max<long>(1, p.size()) << " bytes per particle); output file about "
      << human_bytes(file_bytes) << " for " << static_cast<long>(snaps) << " snapshots\n";
}

}  // namespace

void print_check(const Scene& s, const HostParticles& p, std::ostream& out) {
  out << "scene \"" << s.name << "\" (" << s.path << "): valid\n";
  out << "  " << s.dimension << "-D, domain " << s.domain.width << " x " << s.domain.height;
  if (s.dimension == 3) out << " x " << s.domain.depth;
  if (!s.has_particles()) print_gas_only(s, out);
  else print_with_particles(s, p, out);
}

int check_command(const RunOptions& o, bool name_only, std::ostream& out, std::ostream& err) {
  try {
    Scene s = parse_scene(o.scene_file, o.overrides);
    if (name_only) {
      out << s.name << "\n";
      return 0;
    }
    print_check(s, place_particles(s), out);
    return 0;
  } catch (const SceneError& e) {
    err << "error: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace dpm
