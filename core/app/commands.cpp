#include "core/app/commands.hpp"

#include <unistd.h>

#include <Kokkos_Core.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>

#include "core/gas/bubbles.hpp"
#include "core/gas/gas_solver.hpp"
#include "core/output/output_file.hpp"
#include "core/placement/particles.hpp"
#include "core/scene/scene.hpp"
#include "core/steppers/simulation.hpp"
#include "kernels/laws/void_fraction.hpp"

#include "dpm_git_hash.hpp"
#ifndef DPM_VERSION
#define DPM_VERSION "0.0.0"
#endif

namespace dpm {

std::string dpm_version() { return DPM_VERSION; }
std::string dpm_git_hash() { return DPM_GIT_HASH; }

namespace {

using Clock = std::chrono::steady_clock;

std::string human_time(double s) {
  std::ostringstream o;
  if (s < 60) o << std::fixed << std::setprecision(1) << s << " s";
  else if (s < 3600) o << static_cast<int>(s / 60) << " min " << static_cast<int>(std::fmod(s, 60)) << " s";
  else o << static_cast<int>(s / 3600) << " h " << static_cast<int>(std::fmod(s, 3600) / 60) << " min";
  return o.str();
}
std::string human_bytes(double b) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(1);
  if (b < 1024 * 1024) o << b / 1024 << " KiB";
  else if (b < 1024.0 * 1024 * 1024) o << b / (1024 * 1024) << " MiB";
  else o << b / (1024.0 * 1024 * 1024) << " GiB";
  return o.str();
}

const std::vector<std::string> kSeries = {"time",
                                          "kinetic",
                                          "rotational",
                                          "potential",
                                          "elastic",
                                          "dissipated",
                                          "total",
                                          "pair_contacts",
                                          "wall_contacts",
                                          "max_overlap",
                                          "list_rebuilds",
                                          "substeps",
                                          "iterations",
                                          "collisions",
                                          "wall_collisions",
                                          "sliding_collisions",
                                          "sticking_collisions",
                                          "elastic_collisions",
                                          "dissipated_normal",
                                          "dissipated_tangential",
                                          "step_collisions",
                                          "step_max_per_particle"};
// the parallel processor's work, written when the scene asks for that
// processor (with "auto" it depends on the thread count)
const std::vector<std::string> kParallelSeries = {"step_segments", "step_border_events"};
bool parallel_series(const Scene& s) { return s.hard_sphere() && s.hs_processor == "parallel"; }

// columns of a scene with an enabled [gas] (docs/output.md)
const std::vector<std::string> kGasSeries = {
    "gas_mass", "gas_inflow", "gas_outflow", "gas_corrections", "gas_linear_iterations", "gas_residual", "gas_courant"};

// columns of a coupled scene (particles and gas)
const std::vector<std::string> kCouplingSeries = {"from_gas", "clipped_cells", "min_void_fraction"};

std::vector<std::string> series_columns(const Scene& s) {
  std::vector<std::string> c = kSeries;
  if (parallel_series(s)) c.insert(c.end(), kParallelSeries.begin(), kParallelSeries.end());
  if (s.gas.enabled) c.insert(c.end(), kGasSeries.begin(), kGasSeries.end());
  if (s.coupled()) c.insert(c.end(), kCouplingSeries.begin(), kCouplingSeries.end());
  for (const ProbeSpec& p : s.probes) c.push_back(p.column());
  return c;
}

std::vector<double> series_row(const Scene& s, const Ledger& l, long substeps, const GasSolver* gas) {
  auto d = [](long v) { return static_cast<double>(v); };
  std::vector<double> row = {l.time,
                             l.kinetic,
                             l.rotational,
                             l.potential,
                             l.elastic,
                             l.dissipated,
                             l.total,
                             l.pair_contacts,
                             l.wall_contacts,
                             l.max_overlap,
                             d(l.list_rebuilds),
                             d(substeps),
                             d(l.iterations),
                             d(l.collisions),
                             d(l.wall_collisions),
                             d(l.sliding_collisions),
                             d(l.sticking_collisions),
                             d(l.elastic_collisions),
                             l.dissipated_normal,
                             l.dissipated_tangential,
                             d(l.step_collisions),
                             d(l.step_max_per_particle)};
  if (parallel_series(s)) row.insert(row.end(), {d(l.step_segments), d(l.step_border_events)});
  if (gas) {
    const GasTotals& t = gas->totals();
    const GasStepStats& st = gas->last_step();
    row.insert(row.end(), {gas->gas_mass(), t.inflow_mass, t.outflow_mass, d(t.iterations), d(t.linear_iterations),
                           st.residual, st.courant});
  }
  if (s.coupled()) row.insert(row.end(), {l.from_gas, d(l.clipped_cells), l.min_void_fraction});
  for (std::size_t k = 0; k < s.probes.size(); ++k) row.push_back(k < l.probe_values.size() ? l.probe_values[k] : 0.0);
  return row;
}

// air at the thesis' conditions (chapter 3): ideal gas, M = 28.8e-3 kg/mol
constexpr double kGasViscosity = 1.8e-5;
double gas_density() { return 101325.0 * 28.8e-3 / (8.314 * 293.0); }

// Wen & Yu minimum fluidisation velocity for spheres of diameter d.
double wen_yu_umf(double d, double rho_p, double g) {
  const double rho_g = gas_density();
  const double ar = rho_g * (rho_p - rho_g) * g * d * d * d / (kGasViscosity * kGasViscosity);
  const double re = std::sqrt(33.7 * 33.7 + 0.0408 * ar) - 33.7;
  return re * kGasViscosity / (rho_g * d);
}

// The [gas] part of `dpm check`.
void print_gas(const Scene& s, std::ostream& out) {
  const GasSpec& g = s.gas;
  const double dx = s.width / g.nx, dy = s.height / g.ny;
  const double rho = ideal_gas_density(g.pressure, g.molar_mass, g.temperature);
  out << "gas: " << g.nx << " x " << g.ny << " cells of " << dx * 1e3 << " x " << dy * 1e3
      << " mm; M = " << g.molar_mass << " kg/mol, T = " << g.temperature << " K, rho = " << rho
      << " kg/m^3 at the reference " << g.pressure << " Pa (eq 3.3), mu = " << g.viscosity << " Pa s\n";
  out << "  convection " << (g.convection == GasConvection::Upwind ? "upwind" : "van Leer (TVD)")
      << ", pressure correction to a relative mass residual of " << g.tolerance << " (at most " << g.max_iterations
      << " corrections per step), "
      << (g.linear_solver == GasLinearSolver::Direct ? "sparse direct linear solver"
                                                     : "iterative linear solver (CG / BiCGSTAB)")
      << "\n  DT = " << s.dt << " s is " << s.dt / gas_viscous_dt_limit(g, s.width, s.height)
      << " of the explicit viscous limit (needs <= 1)\n";
  out << "  boundaries (parts of a side without a segment are no-slip walls):\n";
  double fastest = 0.0;
  for (const GasBoundarySpec& b : g.boundaries) {
    const bool horizontal = b.side == GasSide::Bottom || b.side == GasSide::Top;
    const double h = horizontal ? dx : dy;
    out << "    " << b.key << ": " << gas_side_name(b.side) << " " << (horizontal ? "x" : "y") << " = [" << b.lo << ", "
        << b.hi << "] m (" << std::lround((b.hi - b.lo) / h) << " cells), " << cell_flag_name(b.kind);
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
    out << "  Courant number of the fastest influx: " << fastest * s.dt << " (the run stops above 1)\n";
}

}  // namespace

// The [[probes]] of a scene, as `dpm check` lists them (coupled and
// gas-only scenes).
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

int check_command(const RunOptions& o, bool name_only, std::ostream& out, std::ostream& err) {
  try {
    Scene s = parse_scene(o.scene_file, o.overrides);
    if (name_only) {
      out << s.name << "\n";
      return 0;
    }
    HostParticles p = place_particles(s);
    const int S = s.species_count();
    out << "scene \"" << s.name << "\" (" << s.path << "): valid\n";
    out << "  " << s.dimension << "-D, domain " << s.width << " x " << s.height;
    if (s.dimension == 3) out << " x " << s.depth;
    if (!s.has_particles()) {
      out << " m, duration " << s.duration << " s, DT = " << s.dt << " s: a single-phase gas flow (no particles)\n";
      print_gas(s, out);
      print_probes(s, out);
      const double snaps = std::floor(s.duration / s.output_interval + 1e-9) + 2;
      out << "expected memory: " << human_bytes(static_cast<double>(estimate_bytes(s))) << "; output file about "
          << human_bytes(snaps * (s.gas.nx + 1.0) * (s.gas.ny + 1.0) * 8.0 * 6.0) << " for " << static_cast<long>(snaps)
          << " snapshots\n";
      return 0;
    }
    out << " m, duration " << s.duration << " s, model " << s.model << "\n";
    if (s.hard_sphere()) out << "  DT = " << s.dt << " s (external forces; collisions event-driven inside it)\n";
    else
      out << "  DT = " << s.dt << " s, DT_contact = " << s.contact_dt() << " s (" << s.contact_substeps
          << " sub-steps), integrator " << integrator_name(s.integrator) << "\n";
    double total_mass = 0.0;
    std::vector<double> mass(S, 0.0);
    std::vector<long> count(S, 0);
    for (long i = 0; i < p.size(); ++i) {
      mass[p.species[i]] += p.mass[i];
      count[p.species[i]] += 1;
      total_mass += p.mass[i];
    }
    const double g = s.gravity ? s.gravity_acceleration : 0.0;
    out << "particles: " << p.size() << ", mass " << total_mass << " kg\n";
    for (int a = 0; a < S; ++a) {
      const auto& sp = s.species[a];
      out << "  " << sp.name << ": " << count[a] << " particles, " << mass[a] << " kg, D = " << sp.diameter * 1e3
          << " mm";
      if (sp.size_kind == SizeKind::Lognormal)
        out << " (log-normal, sigma " << sp.geometric_std * 1e3 << " mm, sieved to [" << sp.min_diameter() * 1e3 << ", "
            << sp.max_diameter() * 1e3 << "] mm)";
      out << ", rho = " << sp.density << " kg/m^3";
      if (g > 0)
        out << ", u_mf (Wen-Yu, air) = " << std::setprecision(3) << wen_yu_umf(sp.diameter, sp.density, g)
            << std::setprecision(6) << " m/s";
      out << "\n";
    }
    if (s.dimension == 3) {
      out << "bed weight per area: " << total_mass * g / (s.width * s.depth) << " Pa\n";
    } else {
      out << "bed weight per width: " << total_mass * g / s.width << " N/m";
      out << "; per area of a one-diameter-deep layer: " << total_mass * g / (s.width * s.max_diameter()) << " Pa\n";
    }
    if (s.coupled()) {
      print_gas(s, out);
      out << "coupling: " << (s.gas.two_way ? "two-way" : "one-way (the particles do not act on the gas)") << ", drag "
          << s.gas.drag << ", forces on the particles:" << (s.drag ? " drag" : "")
          << (s.pressure_gradient ? " pressure-gradient" : "") << (!s.drag && !s.pressure_gradient ? " none" : "")
          << "; void-fraction floor " << s.gas.void_fraction_floor << "\n";
      if (s.dimension == 2) {
        // eq 3.12: a particle's reaction acts on a cell of virtual depth 2 3^-3/4 D_p
        double w = 0.0;
        for (long i = 0; i < p.size(); ++i) w += p.mass[i] * g / virtual_depth(2.0 * p.radius[i]);
        out << "  bed weight per cross-section with the virtual depth of eq 3.12: " << w / s.width
            << " Pa (the pressure drop of a fluidised bed)\n";
      }
      print_probes(s, out);
    }
    if (s.model == "soft-sphere") {
      out << "contact times (eq 2.55; B2 = 1/m_a + 1/m_b, 1/m_a against a wall), smallest particles:\n";
      double worst = std::numeric_limits<double>::infinity();
      for (const PairContactTime& c : contact_times(s)) {
        worst = std::min(worst, c.shortest());
        out << "  " << c.pair << ": normal " << c.normal << " s (" << c.normal / s.contact_dt()
            << " contact steps), tangential " << c.tangential << " s (" << c.tangential / s.contact_dt() << ")\n";
      }
      out << "  smallest contact time / DT_contact = " << worst / s.contact_dt() << " (needs > 3, thesis §5.3)\n";
    }
    if (s.hard_sphere()) {
      // neighbour square (thesis §2.4, Fig 6.1) and what it tolerates
      const double L = s.hs_neighbor_list_size, dmin = s.min_diameter();
      out << "hard-sphere neighbour list: square (cube) of side " << L << " (R_a + R_b) per pair";
      for (int a = 0; a < S; ++a)
        for (int b = a; b < S; ++b)
          out << (a + b ? ", " : ": ") << s.species[a].name << "-" << s.species[b].name << " "
              << L * 0.5 * (s.species[a].diameter + s.species[b].diameter) * 1e3 << " mm";
      const double margin = (0.5 * L - 1.0) * dmin;
      out << "\n  list margin (D_nblist/2 - 1) D_min = " << margin * 1e3 << " mm; rebuilt ";
      if (s.hs_neighbor_list_interval > 0)
        out << "every " << s.hs_neighbor_list_interval << " steps (" << s.hs_neighbor_list_interval * s.dt
            << " s) and ";
      out << "when a particle has moved " << 0.125 * margin * 1e3 << " mm; a relative speed above about "
          << std::setprecision(3) << 0.75 * margin / s.dt << std::setprecision(6)
          << " m/s within one step can miss a collision (then exit 3)\n";
      out << "  elastic below (MINCO) " << s.hs_elastic_below << " m/s; at most " << s.hs_max_collisions_per_particle
          << " collisions per particle per step; overlap tolerance " << s.hs_overlap_tolerance
          << " of the smaller diameter; event search " << s.hs_event_search << "\n";
      out << "  event processor " << s.hs_processor;
      if (s.hs_processor == "auto")
        out << " (the parallel one from " << kAutoParallelParticles
            << " particles on 2 or more threads: " << (p.size() >= kAutoParallelParticles ? "parallel" : "serial")
            << " here with 2 or more threads)";
      if (s.hs_processor == "parallel" || (s.hs_processor == "auto" && p.size() >= kAutoParallelParticles))
        out << "; parallel: " << s.hs_regions << " slabs along x, borders " << s.hs_region_cuts
            << (s.hs_region_cuts == "balanced" ? " by the last step's collisions" : " widths");
      out << "\n";
      if (s.dimension == 3) {
        double d = 0.0;
        for (const auto& sp : s.species) d = std::max(d, sp.diameter);
        out << "  bed depth " << s.depth / d << " particle diameters"
            << (s.depth < 5.0 * d ? " (below 5: the run stops with exit code 3, thesis ch. 4 §6)"
                                  : " (>= 5, thesis ch. 4 §6)")
            << "\n";
      }
    }
    const double snaps = std::floor(s.duration / s.output_interval + 1e-9) + 2;
    const double file_bytes = snaps * p.size() * (8.0 * (2 * s.dimension + (s.dimension == 2 ? 1 : 3) + 1) + 8.0);
    out << "expected memory: " << human_bytes(static_cast<double>(estimate_bytes(s))) << " ("
        << estimate_bytes(s) / std::max<long>(1, p.size()) << " bytes per particle); output file about "
        << human_bytes(file_bytes) << " for " << static_cast<long>(snaps) << " snapshots\n";
    return 0;
  } catch (const SceneError& e) {
    err << "error: " << e.what() << "\n";
    return 2;
  }
}

int info_command(std::ostream& out, const std::string& default_backend) {
  out << "dpm " << dpm_version() << " (git " << dpm_git_hash() << ")\n";
  out << "Kokkos " << KOKKOS_VERSION / 10000 << "." << (KOKKOS_VERSION / 100) % 100 << "." << KOKKOS_VERSION % 100
      << "\n";
  out << "backends:";
  for (auto& b : available_backends())
    out << " " << b << " (" << backend_description(b) << ", " << backend_concurrency(b) << " threads)";
  out << "\nbackend used by run and check unless --backend says otherwise: " << default_backend << "\n";
  out << "precision: double (64-bit) everywhere\n";
  return 0;
}

int run_command(const RunOptions& o, std::ostream& out, std::ostream& err) {
  Scene s;
  HostParticles p;
  std::unique_ptr<Simulation> sim;
  try {
    s = parse_scene(o.scene_file, o.overrides);
    p = place_particles(s);
    if (p.separated.sweeps > 0 && !o.quiet)
      out << "placement.separate: " << p.separated.moved << " particles pushed apart in " << p.separated.sweeps
          << " sweeps (largest overlap before " << p.separated.max_overlap_before << " m, largest move "
          << p.separated.max_displacement << " m)" << std::endl;
    sim = make_simulation(s, p, o.backend);
  } catch (const SceneError& e) {
    err << "error: " << e.what() << "\n";
    return 2;
  } catch (const NumericalError& e) {
    err << "error: " << e.what() << "\n";
    return 3;
  }
  RunInfo info;
  info.version = dpm_version();
  info.git_hash = dpm_git_hash();
  info.backend = backend_description(o.backend);
  info.threads = backend_concurrency(o.backend);
  std::unique_ptr<OutputFile> file;
  try {
    file = std::make_unique<OutputFile>(o.out_dir, s, info, p.size(), series_columns(s));
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    return 1;
  }
  const bool tty = isatty(fileno(stderr)) && !o.quiet;
  const long nsteps = static_cast<long>(std::llround(s.duration / s.dt));
  const auto t0 = Clock::now();
  auto last_status = t0;
  double output_s = 0.0;
  long next_snap = 1, next_series = 1;
  const double eps = 1e-9 * s.dt;
  auto write_snapshot = [&](const Ledger&) {
    const auto a = Clock::now();
    file->write_snapshot(sim->time(), sim->step(), sim->snapshot(), sim->gas());
    output_s += std::chrono::duration<double>(Clock::now() - a).count();
    if (!o.quiet && !tty)
      out << "snapshot " << file->snapshots_written() - 1 << " written at t = " << sim->time() << " s" << std::endl;
  };
  // bubble probes' report_times: the diameter (with at = "largest" the
  // whole bubble) when the run first reaches each time (at the end of the
  // step that ends at or after it)
  struct Report {
    std::size_t probe;
    double want, at = 0.0, diameter = 0.0;
    BubbleRegion bubble{};  // at = "largest"
    bool done = false;
  };
  std::vector<Report> reports;
  for (std::size_t k = 0; k < s.probes.size(); ++k)
    for (double tr : s.probes[k].report_times) reports.push_back({k, tr});
  auto take_reports = [&] {
    for (Report& r : reports)
      if (!r.done && sim->time() >= r.want - eps) {
        const ProbeSpec& pr = s.probes[r.probe];
        if (pr.at == BubbleTarget::Largest) {
          r.bubble = largest_bubble(*sim->gas(), pr.threshold);
          r.diameter = r.bubble.equivalent_diameter;
        } else {
          r.diameter = bubble_equivalent_diameter(*sim->gas(), pr.x, pr.y, pr.threshold);
        }
        r.at = sim->time();
        r.done = true;
      }
  };
  int code = 0;
  Ledger last;
  try {
    take_reports();
    last = sim->ledger();
    file->append_series(series_row(s, last, 0, sim->gas()));
    write_snapshot(last);
    for (long step = 1; step <= nsteps; ++step) {
      sim->advance();
      take_reports();
      const double t = sim->time();
      const bool final = step == nsteps;
      const bool series_due = t >= next_series * s.series_interval - eps;
      const bool snap_due = t >= next_snap * s.output_interval - eps;
      if (series_due || snap_due || final) {
        last = sim->ledger();
        if (series_due || final) {
          file->append_series(series_row(s, last, sim->substeps_done(), sim->gas()));
          while (next_series * s.series_interval <= t + eps) ++next_series;
        }
        if (snap_due || final) {
          write_snapshot(last);
          while (next_snap * s.output_interval <= t + eps) ++next_snap;
        }
      }
      const auto now = Clock::now();
      const double wall = std::chrono::duration<double>(now - t0).count();
      const double since = std::chrono::duration<double>(now - last_status).count();
      if (!o.quiet && ((tty && since > 0.2) || (!tty && since > o.status_interval)) && !final) {
        last_status = now;
        const double frac = static_cast<double>(step) / nsteps;
        const double eta = wall / frac - wall;
        const GasSolver* gas = sim->gas();
        const bool hs = s.hard_sphere() && sim->particle_count() > 0;
        const bool gas_only = gas && sim->particle_count() == 0;
        const double thr = gas_only ? static_cast<double>(gas->nx()) * gas->ny() * sim->step() / wall
                           : hs     ? static_cast<double>(sim->events_done()) / wall
                                    : static_cast<double>(sim->substeps_done()) * sim->particle_count() / wall;
        std::ostringstream line;
        line << "t = " << std::fixed << std::setprecision(4) << t << " / " << s.duration << " s, wall "
             << human_time(wall) << ", ETA " << human_time(eta) << ", " << std::scientific << std::setprecision(2)
             << thr
             << (gas_only ? " cell-updates/s"
                 : hs     ? " collisions/s"
                          : " particle-substeps/s");
        if (tty) {
          const int width = 30;
          const int filled = static_cast<int>(frac * width);
          err << "\r[" << std::string(filled, '#') << std::string(width - filled, '.') << "] " << std::setw(3)
              << static_cast<int>(100 * frac) << "% " << line.str() << "   " << std::flush;
        } else {
          out << line.str() << std::endl;
        }
      }
    }
  } catch (const NumericalError& e) {
    if (tty) err << "\n";
    file->flush_series();
    err << "error: " << e.what() << "\n"
        << "the run stopped at t = " << sim->time() << " s; " << file->snapshots_written()
        << " snapshots before it are in " << file->path() << "\n";
    code = 3;
  }
  file->flush_series();
  if (tty) err << "\n";
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  if (!o.quiet) {
    out << "summary: " << s.name << ", " << sim->particle_count() << " particles, t = " << sim->time() << " s in "
        << human_time(wall) << " (" << sim->step() << " steps, " << sim->substeps_done() << " contact sub-steps)\n";
    const GasSolver* gas = sim->gas();
    if (!s.has_particles()) {
      // single-phase gas flow: no particle lines
    } else if (wall > 0 && s.hard_sphere())
      out << "  throughput " << std::scientific << std::setprecision(3)
          << static_cast<double>(last.collisions + last.wall_collisions) / wall << " collisions/s ("
          << std::defaultfloat << last.collisions << " pair, " << last.wall_collisions << " wall), " << std::scientific
          << wall / std::max(sim->time(), 1e-300) << " wall s per simulated s\n"
          << std::defaultfloat;
    else if (wall > 0)
      out << "  throughput " << std::scientific << std::setprecision(3)
          << static_cast<double>(sim->substeps_done()) * sim->particle_count() / wall << " particle-substeps/s, "
          << wall / std::max(sim->time(), 1e-300) << " wall s per simulated s\n"
          << std::defaultfloat;
    if (s.hard_sphere()) {
      const CollisionSpread c = sim->collision_spread();
      if (c.total > 0) {
        const double per_step = static_cast<double>(c.busiest) / std::max<long>(1, sim->step());
        out << "  collisions by particle: " << c.collided << " of " << c.particles
            << " particles collided; the busiest " << c.top << " (1 %) had " << std::setprecision(3)
            << 100.0 * c.top_share << " % of the particle collisions; the busiest, id " << c.busiest_id << ", "
            << c.busiest << " (" << per_step << " per step), now at (";
        for (size_t k = 0; k < c.busiest_position.size(); ++k) out << (k ? ", " : "") << c.busiest_position[k];
        out << ") m" << std::setprecision(6);
        if (per_step > 10.0)
          out << "; particles that collide this often rest on each other (a static zone, thesis ch. 4 §1): the "
                 "hard-sphere model's events there cost the most time, the soft-sphere model's contacts do not";
        out << "\n";
      }
    }
    if (s.hard_sphere() && s.hs_processor == "auto")
      out << "  event processor: " << sim->event_processor() << " (hard_sphere.processor = \"auto\": the parallel one "
          << "from " << kAutoParallelParticles << " particles on 2 or more threads)\n";
    if (s.hard_sphere() && sim->event_processor() == "parallel") {
      // the parallel processor's work; the undone events depend on thread
      // timing and are not in the series
      const long ev = last.collisions + last.wall_collisions;
      out << "  parallel events: " << last.regions << " slabs on " << last.threads << " threads";
      if (!last.region_cuts.empty()) {
        out << " (borders at x =";
        for (size_t k = 0; k < last.region_cuts.size() && k < 8; ++k) out << (k ? ", " : " ") << last.region_cuts[k];
        out << (last.region_cuts.size() > 8 ? ", ..." : "") << " m in the last step, balanced by its collisions)";
      }
      out << ", " << last.border_events << " border events processed serially ("
          << (ev > 0 ? 100.0 * last.border_events / ev : 0.0) << " %), " << last.segments << " segments, "
          << last.undone << " events undone, " << last.rollbacks << " steps redone serially (collision limit)\n";
    }
    out << "  stages:";
    for (auto& [name, st] : sim->stages())
      out << " " << name << " " << std::fixed << std::setprecision(3) << st.seconds << " s (" << st.calls << " calls);";
    out << std::defaultfloat << " output " << std::setprecision(3) << output_s << " s\n";
    if (gas) {
      const GasTotals& gt = gas->totals();
      const double st = std::max<long>(1, gt.steps);
      out << "  gas: " << gas->nx() << " x " << gas->ny() << " cells, " << std::setprecision(3)
          << static_cast<double>(gt.iterations) / st << " pressure corrections per step";
      if (s.gas.linear_solver == GasLinearSolver::Iterative)
        out << ", " << static_cast<double>(gt.linear_iterations) / st << " linear iterations per step";
      out << ", " << gt.factorizations << " factorisations";
      if (gt.reversals > 0)
        out << ", " << static_cast<double>(gt.reversals) / st << " face flow reversals per step (upwind side held on "
            << gt.held_faces << " faces in " << gt.held_steps << " steps)";
      out << "; " << std::scientific
          << (gt.seconds > 0 ? static_cast<double>(gas->nx()) * gas->ny() * gt.steps / gt.seconds : 0.0)
          << " cell-updates/s, linear solver " << std::defaultfloat << std::setprecision(3)
          << (gt.seconds > 0 ? 100.0 * gt.linear_seconds / gt.seconds : 0.0) << " % of the gas time\n";
      out << "  gas mass " << gas->gas_mass() << " kg/m; in " << gt.inflow_mass << " kg/m, out " << gt.outflow_mass
          << " kg/m since t = 0; last step: residual " << gas->last_step().residual << ", Courant number "
          << gas->last_step().courant << "; memory " << human_bytes(static_cast<double>(gas->bytes())) << "\n";
    }
    if (s.has_particles()) {
      out << "  energy: kinetic " << last.kinetic << " J, potential " << last.potential << " J, rotational "
          << last.rotational << " J, elastic " << last.elastic << " J, dissipated " << last.dissipated << " J, total "
          << last.total << " J\n";
      out << "  contacts: " << last.pair_contacts << " particle, " << last.wall_contacts << " wall; max overlap "
          << 100 * last.max_overlap << " % of D; " << last.list_rebuilds << " list rebuilds; memory "
          << human_bytes(static_cast<double>(sim->bytes())) << "\n";
    }
    for (std::size_t k = 0; k < s.probes.size(); ++k) {
      const ProbeSpec& pr = s.probes[k];
      if (pr.report_times.empty()) continue;
      out << std::defaultfloat << std::setprecision(6);
      const bool largest = pr.at == BubbleTarget::Largest;
      if (largest)  // the bubble may have risen: its centre height and vertical extent too
        out << "  bubble " << pr.name << " (largest in the bed, void fraction > " << pr.threshold
            << "), equivalent diameter:";
      else
        out << "  bubble " << pr.name << " (void fraction > " << pr.threshold << " at (" << pr.x << ", " << pr.y
            << ") m), equivalent diameter:";
      const char* sep = " ";
      for (const Report& r : reports) {
        if (r.probe != k) continue;
        out << sep;
        sep = largest ? "; " : ", ";
        if (!r.done) out << "t = " << r.want << " s not reached";
        else if (!largest) out << r.diameter << " m at t = " << r.at << " s";
        else if (r.bubble.cells == 0) out << "0 m (no bubble in the bed) at t = " << r.at << " s";
        else
          out << r.bubble.equivalent_diameter << " m, centre at y = " << r.bubble.y << " m (x = " << r.bubble.x
              << " m), from y = " << r.bubble.bottom << " to " << r.bubble.top << " m, at t = " << r.at << " s";
      }
      out << "\n";
    }
    out << "  output: " << file->path() << " (" << file->snapshots_written() << " snapshots), " << file->xdmf_path()
        << "\n";
  }
  return code;
}

}  // namespace dpm
