// dpm run: reads a scene, places the particles, runs the steps, writes the
// snapshots and the time series, and prints progress and a summary
// (README, docs/output.md).
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <memory>
#include <ostream>
#include <sstream>

#include "core/app/bubble_reports.hpp"
#include "core/app/commands.hpp"
#include "core/app/summary.hpp"
#include "core/common/format.hpp"
#include "core/gas/gas_solver.hpp"
#include "core/output/output_file.hpp"
#include "core/output/series.hpp"
#include "core/placement/particles.hpp"
#include "core/scene/scene.hpp"
#include "core/steppers/simulation.hpp"

namespace dpm {

namespace {

using Clock = std::chrono::steady_clock;

// Everything a run holds.
struct Run {
  Scene scene;
  HostParticles particles;
  std::unique_ptr<Simulation> sim;
  std::unique_ptr<OutputFile> file;
};

// The scene, the particles, the stepper and the output file; the exit code
// of a failure (2 invalid input, 3 numerically invalid, 1 output), else 0.
int open_run(const RunOptions& o, Run& r, std::ostream& out, std::ostream& err) {
  if (!o.threads_note.empty() && !o.quiet) out << o.threads_note << std::endl;
  try {
    r.scene = parse_scene(o.scene_file, o.overrides);
    r.particles = place_particles(r.scene);
    const SeparationStats& sep = r.particles.separated;
    if (sep.sweeps > 0 && !o.quiet)
      out << "placement.separate: " << sep.moved << " particles pushed apart in " << sep.sweeps
          << " sweeps (largest overlap before " << sep.max_overlap_before << " m, largest move " << sep.max_displacement
          << " m)" << std::endl;
    r.sim = make_simulation(r.scene, r.particles, o.backend);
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
  try {
    r.file = std::make_unique<OutputFile>(o.out_dir, r.scene, info, r.particles.size(), series_columns(r.scene));
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

// The progress line: a bar on a terminal (stderr), else a status line.
void print_progress(std::ostream& out, std::ostream& err, bool tty, const Run& r, long step, long nsteps, double wall) {
  const Simulation& sim = *r.sim;
  const double frac = static_cast<double>(step) / nsteps;
  const double eta = wall / frac - wall;
  const GasSolver* gas = sim.gas();
  const bool hs = r.scene.hard_sphere_model() && sim.particle_count() > 0;
  const bool gas_only = gas && sim.particle_count() == 0;
  const double thr = gas_only ? static_cast<double>(gas->nx()) * gas->ny() * sim.step() / wall
                     : hs     ? static_cast<double>(sim.events_done()) / wall
                              : static_cast<double>(sim.substeps_done()) * sim.particle_count() / wall;
  std::ostringstream line;
  line << "t = " << std::fixed << std::setprecision(4) << sim.time() << " / " << r.scene.duration << " s, wall "
       << human_time(wall) << ", ETA " << human_time(eta) << ", " << std::scientific << std::setprecision(2) << thr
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

// The steps of a run with their series rows, snapshots and progress lines.
// Throws NumericalError when the run becomes invalid; `last` holds the
// latest ledger.
class StepLoop {
 public:
  StepLoop(const RunOptions& o, Run& r, BubbleReports& reports, std::ostream& out, std::ostream& err, bool tty)
      : o_(o), r_(r), reports_(reports), out_(out), err_(err), tty_(tty), eps_(1e-9 * r.scene.time.dt) {}

  void run(Ledger& last, RunTimes& times, Clock::time_point t0) {
    const Scene& s = r_.scene;
    Simulation& sim = *r_.sim;
    const long nsteps = static_cast<long>(std::llround(s.duration / s.time.dt));
    auto last_status = t0;
    reports_.take(sim);
    last = sim.ledger();
    r_.file->append_series(series_row({s, last, 0, sim.gas()}));
    write_snapshot(times);
    for (long step = 1; step <= nsteps; ++step) {
      sim.advance();
      reports_.take(sim);
      record(step == nsteps, last, times);
      const auto now = Clock::now();
      const double wall = std::chrono::duration<double>(now - t0).count();
      const double since = std::chrono::duration<double>(now - last_status).count();
      if (!o_.quiet && ((tty_ && since > 0.2) || (!tty_ && since > o_.status_interval)) && step != nsteps) {
        last_status = now;
        print_progress(out_, err_, tty_, r_, step, nsteps, wall);
      }
    }
  }

 private:
  // The series row and the snapshot of a step, when they are due.
  void record(bool final, Ledger& last, RunTimes& times) {
    const Scene& s = r_.scene;
    Simulation& sim = *r_.sim;
    const double t = sim.time();
    const bool series_due = t >= next_series_ * s.time.series_interval - eps_;
    const bool snap_due = t >= next_snap_ * s.time.output_interval - eps_;
    if (!(series_due || snap_due || final)) return;
    last = sim.ledger();
    if (series_due || final) {
      r_.file->append_series(series_row({s, last, sim.substeps_done(), sim.gas()}));
      while (next_series_ * s.time.series_interval <= t + eps_) ++next_series_;
    }
    if (snap_due || final) {
      write_snapshot(times);
      while (next_snap_ * s.time.output_interval <= t + eps_) ++next_snap_;
    }
  }
  void write_snapshot(RunTimes& times) {
    const Simulation& sim = *r_.sim;
    const auto a = Clock::now();
    r_.file->write_snapshot(sim.time(), sim.step(), sim.snapshot(), sim.gas());
    times.output += std::chrono::duration<double>(Clock::now() - a).count();
    if (!o_.quiet && !tty_)
      out_ << "snapshot " << r_.file->snapshots_written() - 1 << " written at t = " << sim.time() << " s" << std::endl;
  }

  const RunOptions& o_;
  Run& r_;
  BubbleReports& reports_;
  std::ostream &out_, &err_;
  const bool tty_;
  const double eps_;
  long next_snap_ = 1, next_series_ = 1;
};

}  // namespace

int run_command(const RunOptions& o, std::ostream& out, std::ostream& err) {
  Run r;
  if (const int code = open_run(o, r, out, err)) return code;
  const bool tty = isatty(fileno(stderr)) && !o.quiet;
  BubbleReports reports(r.scene);
  RunTimes times;
  Ledger last;
  int code = 0;
  const auto t0 = Clock::now();
  try {
    StepLoop(o, r, reports, out, err, tty).run(last, times, t0);
  } catch (const NumericalError& e) {
    if (tty) err << "\n";
    r.file->flush_series();
    err << "error: " << e.what() << "\n"
        << "the run stopped at t = " << r.sim->time() << " s; " << r.file->snapshots_written()
        << " snapshots before it are in " << r.file->path() << "\n";
    code = 3;
  }
  r.file->flush_series();
  if (tty) err << "\n";
  times.wall = std::chrono::duration<double>(Clock::now() - t0).count();
  if (!o.quiet) print_summary(out, r.scene, *r.sim, last, times, reports, *r.file);
  return code;
}

}  // namespace dpm
