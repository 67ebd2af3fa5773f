// dpm run: reads a scene, places the particles, runs the steps, writes the
// snapshots and the time series, and prints progress and a summary
// (README, docs/output.md).
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <memory>
#include <ostream>
#include <sstream>

#include "core/app/bubble_reports.hpp"
#include "core/app/commands.hpp"
#include "core/app/flow_balance.hpp"
#include "core/app/summary.hpp"
#include "core/common/format.hpp"
#include "core/gas/gas_solver.hpp"
#include "core/output/output_file.hpp"
#include "core/output/series.hpp"
#include "core/output/state_file.hpp"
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
  std::string checkpoint_path;           // OUT/<name>.checkpoint.h5
  std::unique_ptr<StateReader> resumed;  // the checkpoint this run continues, else null
};

// ---- checkpoints (docs/output.md) ---------------------------------------

constexpr const char* kCheckpointFormat = "dpm-checkpoint-1";

std::string checkpoint_file(const std::string& dir, const std::string& name) {
  return (std::filesystem::path(dir) / (name + ".checkpoint.h5")).string();
}

// The checkpoint named by --resume: a file, or the one checkpoint in a folder.
std::string find_checkpoint(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(path, ec)) {
    if (!fs::exists(path, ec)) throw SceneError("--resume " + path + ": no such file or folder");
    return path;
  }
  std::vector<std::string> found;
  for (const auto& e : fs::directory_iterator(path, ec)) {
    const std::string n = e.path().filename().string();
    const std::string tail = ".checkpoint.h5";
    if (n.size() > tail.size() && n.compare(n.size() - tail.size(), tail.size(), tail) == 0)
      found.push_back(e.path().string());
  }
  if (found.empty()) throw SceneError("--resume " + path + ": the folder holds no checkpoint (<name>.checkpoint.h5)");
  if (found.size() > 1) {
    std::string list;
    for (const auto& f : found) list += "\n  " + f;
    throw SceneError("--resume " + path + ": the folder holds " + std::to_string(found.size()) +
                     " checkpoints; name one:" + list);
  }
  return found[0];
}

// The first line where two scene texts differ, for the refusal message.
std::string first_difference(const std::string& a, const std::string& b) {
  std::istringstream sa(a), sb(b);
  std::string la, lb;
  for (int line = 1;; ++line) {
    const bool ha = static_cast<bool>(std::getline(sa, la)), hb = static_cast<bool>(std::getline(sb, lb));
    if (!ha && !hb) return "";
    if (!ha) la = "(end)";
    if (!hb) lb = "(end)";
    if (!ha || !hb || la != lb)
      return "line " + std::to_string(line) + " of the validated scene: the checkpoint's reads `" + la +
             "`, this one `" + lb + "`";
  }
}

// The scene and particles of a resumed run, checked against the checkpoint.
void open_resumed(const RunOptions& o, Run& r) {
  const std::string path = find_checkpoint(o.resume);
  try {
    r.resumed = std::make_unique<StateReader>(path);
  } catch (const std::exception& e) {
    throw SceneError("--resume: " + std::string(e.what()));
  }
  const StateReader& c = *r.resumed;
  if (!c.has("run/format") || c.text("run/format") != kCheckpointFormat)
    throw SceneError("--resume " + path + ": not a dpm checkpoint (format " + std::string(kCheckpointFormat) + ")");
  const std::string build = c.text("run/build");
  if (build != dpm_build_id())
    throw SceneError("--resume " + path + ": the checkpoint was written by another build, whose bits may differ:\n  " +
                     build + "\nthis build:\n  " + dpm_build_id() +
                     "\nresume it with the build that wrote it, or start a new run from its state "
                     "(placement.kind = \"file\" with a snapshot)");
  const std::string text = c.text("run/scene_text"), label = c.text("run/scene_path");
  r.scene = o.scene_file.empty() ? parse_scene_text(text, label, o.overrides) : parse_scene(o.scene_file, o.overrides);
  if (r.scene.text != text)
    throw SceneError("--resume " + path + ": the scene differs from the checkpoint's (" +
                     first_difference(text, r.scene.text) +
                     "); a run resumes only with the scene it was started with (give no scene to use the "
                     "checkpoint's)");
  // the particles as the checkpoint holds them (the stepper restores the rest)
  HostParticles& hp = r.particles;
  hp.dimension = r.scene.dimension;
  if (c.has("particles/x")) {
    hp.position = c.vec<double>("particles/x");
    hp.velocity = c.vec<double>("particles/v");
    hp.angular_velocity = c.vec<double>("particles/w");
    hp.radius = c.vec<double>("particles/radius");
    hp.mass = c.vec<double>("particles/mass");
    hp.species = c.vec<int>("particles/species");
    hp.id = c.vec<int>("particles/id");
  }
  r.checkpoint_path = path;
}

// Every id of the scene's [tracers] names a particle (its row of the
// tracer state is not NaN); throws SceneError naming those that do not.
void check_tracer_ids(const Scene& s, const std::vector<double>& state) {
  const std::vector<long>& ids = s.tracers.ids;
  if (ids.empty()) return;
  const size_t w = 2 * static_cast<size_t>(s.dimension);
  std::string missing;
  long count = 0;
  for (size_t k = 0; k < ids.size(); ++k)
    if (std::isnan(state[k * w])) {
      if (++count <= 5) missing += (missing.empty() ? "" : ", ") + std::to_string(ids[k]);
    }
  if (count > 0)
    throw SceneError("[tracers] ids: " + std::to_string(count) + " name no particle of the scene (" + missing +
                     (count > 5 ? ", ..." : "") +
                     "); ids are /particles/id (docs/output.md): 0 .. N - 1 for a fresh placement of N particles");
}

// The scene, the particles, the stepper and the output file; the exit code
// of a failure (2 invalid input, 3 numerically invalid, 1 output), else 0.
int open_run(const RunOptions& o, Run& r, std::ostream& out, std::ostream& err) {
  if (!o.threads_note.empty() && !o.quiet) out << o.threads_note << std::endl;
  try {
    if (!o.resume.empty()) {
      open_resumed(o, r);
    } else {
      r.scene = parse_scene(o.scene_file, o.overrides);
      r.particles = place_particles(r.scene);
      const SeparationStats& sep = r.particles.separated;
      if (sep.sweeps > 0 && !o.quiet)
        out << "placement.separate: " << sep.moved << " particles pushed apart in " << sep.sweeps
            << " sweeps (largest overlap before " << sep.max_overlap_before << " m, largest move "
            << sep.max_displacement << " m)" << std::endl;
    }
    r.sim = make_simulation(r.scene, r.particles, o.backend);
    if (r.resumed) r.sim->restore_state(*r.resumed);
    check_tracer_ids(r.scene, r.sim->tracer_state());
  } catch (const SceneError& e) {
    err << "error: " << e.what() << "\n";
    return 2;
  } catch (const NumericalError& e) {
    err << "error: " << e.what() << "\n";
    return 3;
  } catch (const std::runtime_error& e) {  // a checkpoint that does not fit the scene
    err << "error: --resume: " << e.what() << "\n";
    return 2;
  }
  std::string dir = o.out_dir;
  if (dir.empty()) dir = r.resumed ? std::filesystem::path(r.checkpoint_path).parent_path().string() : "out";
  if (dir.empty()) dir = ".";
  RunInfo info;
  info.version = dpm_version();
  info.git_hash = dpm_git_hash();
  info.backend = backend_description(o.backend);
  info.threads = backend_concurrency(o.backend);
  // the output's particle datasets hold the most particles of any snapshot
  // (the initial count, or the feeds' bound: Scene::particle_capacity)
  // (a resumed run: the capacity its output file was made with)
  const long capacity =
      r.resumed ? r.resumed->integer("run/particle_capacity") : r.scene.particle_capacity(r.particles.size());
  try {
    if (r.resumed) {
      OutputResume at;
      at.snapshots = r.resumed->integer("run/snapshots");
      at.series_rows = r.resumed->integer("run/series_rows");
      at.tracer_rows = r.resumed->integer("run/tracer_rows");
      r.file = std::make_unique<OutputFile>(dir, r.scene, capacity, series_columns(r.scene), at);
    } else {
      r.file = std::make_unique<OutputFile>(dir, r.scene, info, capacity, series_columns(r.scene));
    }
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    // a resume into a missing output file or one of another layout is
    // invalid input; a new file that cannot be written is an output error
    return r.resumed ? 2 : 1;
  }
  r.checkpoint_path = checkpoint_file(dir, r.scene.name);
  return 0;
}

// SIGINT and SIGTERM: the step in progress ends, a checkpoint is written and
// the run exits with 128 + the signal (docs/output.md). A second signal
// ends the process at once (the handler is restored to the default).
volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void on_stop_signal(int sig) {
  g_stop_signal = sig;
  std::signal(sig, SIG_DFL);
}

// Installs the handlers for the run and puts the old ones back after it.
class StopSignals {
 public:
  StopSignals() {
    g_stop_signal = 0;
    int_ = std::signal(SIGINT, on_stop_signal);
    term_ = std::signal(SIGTERM, on_stop_signal);
    // a file-size limit (ulimit -f) then fails the write with EFBIG, which
    // the run reports, instead of killing the process
    xfsz_ = std::signal(SIGXFSZ, SIG_IGN);
  }
  ~StopSignals() {
    std::signal(SIGINT, int_);
    std::signal(SIGTERM, term_);
    std::signal(SIGXFSZ, xfsz_);
  }

 private:
  void (*int_)(int), (*term_)(int), (*xfsz_)(int);
};

// Fault injection for the resume tests (docs/output.md): with
// DPM_FAULT_SIGNAL_AT_STEP=N the run sends itself SIGINT after step N, as
// a Ctrl-C in that step would. Unset in normal use.
long fault_signal_step() {
  const char* v = std::getenv("DPM_FAULT_SIGNAL_AT_STEP");
  return v && *v ? std::strtol(v, nullptr, 10) : -1;
}

// The progress line: a bar on a terminal (stderr), else a status line.
// A resumed run's rates and ETA count this process's work only: from the
// checkpoint's step (`first_step`) and counters (`times.start_*`).
void print_progress(std::ostream& out, std::ostream& err, bool tty, const Run& r, long step, long first_step,
                    long nsteps, const RunTimes& times, double wall) {
  const Simulation& sim = *r.sim;
  const double frac = static_cast<double>(step) / nsteps;
  const double eta = wall * static_cast<double>(nsteps - step) / static_cast<double>(step - first_step);
  const GasSolver* gas = sim.gas();
  const bool hs = r.scene.hard_sphere_model() && sim.particle_count() > 0;
  const bool gas_only = gas && sim.particle_count() == 0;
  const double thr =
      gas_only ? static_cast<double>(gas->nx()) * gas->ny() * (step - first_step) / wall
      : hs     ? static_cast<double>(sim.events_done() - times.start_events) / wall
               : static_cast<double>(sim.substeps_done() - times.start_substeps) * sim.particle_count() / wall;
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

// The steps of a run with their series rows, snapshots, checkpoints and
// progress lines. Throws NumericalError when the run becomes invalid, and
// std::runtime_error when the output or a checkpoint cannot be written;
// `last` holds the latest ledger. Returns the signal that stopped the run
// (0: it ran to its end).
class StepLoop {
 public:
  StepLoop(const RunOptions& o, Run& r, BubbleReports& reports, std::ostream& out, std::ostream& err, bool tty)
      : o_(o), r_(r), reports_(reports), out_(out), err_(err), tty_(tty), eps_(1e-9 * r.scene.time.dt) {}

  int run(Ledger& last, RunTimes& times, Clock::time_point t0) {
    const Scene& s = r_.scene;
    Simulation& sim = *r_.sim;
    const long nsteps = static_cast<long>(std::llround(s.duration / s.time.dt));
    const long signal_step = fault_signal_step();
    auto last_status = t0;
    last_checkpoint_ = t0;
    long first = 1;
    if (r_.resumed) {
      const StateReader& c = *r_.resumed;
      next_snap_ = c.integer("run/next_snapshot");
      next_series_ = c.integer("run/next_series");
      next_checkpoint_ = c.integer("run/next_checkpoint");
      next_tracer_ = c.integer("run/next_tracer");
      reports_.restore(c);
      if (s.particles.open()) flow_.restore(c);
      first = sim.step() + 1;
      times.start_time = sim.time();
      times.start_substeps = sim.substeps_done();
      times.start_events = sim.events_done();
      last = sim.ledger();
      r_.resumed.reset();  // (the checkpoint may be overwritten from here on)
    } else {
      reports_.take(sim);
      last = sim.ledger();
      append_row(last, times);
      sample_tracers(times);
      write_snapshot(times);
    }
    for (long step = first; step <= nsteps; ++step) {
      sim.advance();
      reports_.take(sim);
      record(step == nsteps, last, times);
      if (step == signal_step) std::raise(SIGINT);
      const auto now = Clock::now();
      if (g_stop_signal != 0) {
        write_checkpoint(times);
        return g_stop_signal;
      }
      if (step == nsteps || checkpoint_due(now)) write_checkpoint(times);
      const double wall = std::chrono::duration<double>(now - t0).count();
      const double since = std::chrono::duration<double>(now - last_status).count();
      if (!o_.quiet && ((tty_ && since > 0.2) || (!tty_ && since > o_.status_interval)) && step != nsteps) {
        last_status = now;
        print_progress(out_, err_, tty_, r_, step, first - 1, nsteps, times, wall);
      }
    }
    return 0;
  }

 private:
  // The series row and the snapshot of a step, when they are due.
  void record(bool final, Ledger& last, RunTimes& times) {
    const Scene& s = r_.scene;
    Simulation& sim = *r_.sim;
    const double t = sim.time();
    const bool series_due = t >= next_series_ * s.time.series_interval - eps_;
    const bool snap_due = t >= next_snap_ * s.time.output_interval - eps_;
    sample_tracers(times);
    if (!(series_due || snap_due || final)) return;
    last = sim.ledger();
    if (series_due || final) {
      append_row(last, times);
      while (next_series_ * s.time.series_interval <= t + eps_) ++next_series_;
    }
    if (snap_due || final) {
      write_snapshot(times);
      while (next_snap_ * s.time.output_interval <= t + eps_) ++next_snap_;
    }
  }
  // The [tracers] sample of a step (or of t = 0), when it is due.
  void sample_tracers(RunTimes& times) {
    const TracerSpec& tr = r_.scene.tracers;
    if (!tr.enabled()) return;
    const Simulation& sim = *r_.sim;
    const double t = sim.time();
    if (t < tr.start + next_tracer_ * tr.interval - eps_) return;
    const auto a = Clock::now();
    r_.file->append_tracers(t, sim.tracer_state());
    while (tr.start + next_tracer_ * tr.interval <= t + eps_) ++next_tracer_;
    times.output += std::chrono::duration<double>(Clock::now() - a).count();
  }
  void append_row(const Ledger& l, RunTimes& times) {
    const Scene& s = r_.scene;
    r_.file->append_series(series_row({s, l, r_.sim->substeps_done(), r_.sim->gas(), flow_.previous()}));
    if (s.particles.open()) {
      flow_.add(l);
      times.steady_from = flow_.steady_from();
      times.window_fed = flow_.window_fed();
      times.window_removed = flow_.window_removed();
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
  // time.checkpoint_interval of simulated time or --checkpoint-every of
  // wall time since the last one
  bool checkpoint_due(Clock::time_point now) {
    const double every = r_.scene.time.checkpoint_interval;
    const bool by_time = every > 0 && r_.sim->time() >= next_checkpoint_ * every - eps_;
    const bool by_wall =
        o_.checkpoint_every > 0 && std::chrono::duration<double>(now - last_checkpoint_).count() >= o_.checkpoint_every;
    return by_time || by_wall;
  }
  // Everything the rest of the run depends on, after the series rows of the
  // step are on disk (docs/output.md).
  void write_checkpoint(RunTimes& times) {
    const Simulation& sim = *r_.sim;
    const auto a = Clock::now();
    const double every = r_.scene.time.checkpoint_interval;
    if (every > 0)
      while (next_checkpoint_ * every <= sim.time() + eps_) ++next_checkpoint_;
    r_.file->flush_series();
    StateWriter w(r_.checkpoint_path);
    w.put("run/format", kCheckpointFormat);
    w.put("run/build", dpm_build_id());
    w.put("run/scene_text", r_.scene.text);
    w.put("run/scene_path", r_.scene.path);
    w.put("run/time", sim.time());
    w.put("run/step", sim.step());
    w.put("run/snapshots", r_.file->snapshots_written());
    w.put("run/series_rows", r_.file->series_rows_written());
    w.put("run/particle_capacity", r_.file->particle_capacity());
    w.put("run/next_snapshot", next_snap_);
    w.put("run/next_series", next_series_);
    w.put("run/next_checkpoint", next_checkpoint_);
    w.put("run/tracer_rows", r_.file->tracer_rows_written());
    w.put("run/next_tracer", next_tracer_);
    reports_.save(w);
    if (r_.scene.particles.open()) flow_.save(w);
    sim.save_state(w);
    w.commit();
    last_checkpoint_ = Clock::now();
    times.checkpoint += std::chrono::duration<double>(last_checkpoint_ - a).count();
    times.checkpoint_bytes = static_cast<double>(w.bytes());
    times.checkpoint_path = r_.checkpoint_path;
    ++times.checkpoints;
    if (!o_.quiet && !tty_) out_ << "checkpoint written at t = " << sim.time() << " s" << std::endl;
  }

  const RunOptions& o_;
  Run& r_;
  BubbleReports& reports_;
  std::ostream &out_, &err_;
  const bool tty_;
  const double eps_;
  long next_snap_ = 1, next_series_ = 1, next_checkpoint_ = 1;
  long next_tracer_ = 0;  // the next [tracers] sample is at start + next interval
  Clock::time_point last_checkpoint_;
  FlowBalance flow_;  // open particle boundaries: the previous row and the steady state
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
  const StopSignals signals;
  const auto t0 = Clock::now();
  try {
    const int sig = StepLoop(o, r, reports, out, err, tty).run(last, times, t0);
    if (sig != 0) {
      if (tty) err << "\n";
      err << "stopped by "
          << (sig == SIGINT    ? "SIGINT"
              : sig == SIGTERM ? "SIGTERM"
                               : "a signal")
          << " at t = " << r.sim->time() << " s; the checkpoint is " << r.checkpoint_path
          << "; continue with\n  dpm run --resume " << r.checkpoint_path << "\n";
      code = 128 + sig;
    }
  } catch (const NumericalError& e) {
    if (tty) err << "\n";
    r.file->flush_series();
    err << "error: " << e.what() << "\n"
        << "the run stopped at t = " << r.sim->time() << " s; " << r.file->snapshots_written()
        << " snapshots before it are in " << r.file->path() << "\n";
    code = 3;
  } catch (const std::runtime_error& e) {  // the output or a checkpoint could not be written
    if (tty) err << "\n";
    err << "error: " << e.what() << "\n"
        << "the run stopped at t = " << r.sim->time() << " s; " << r.file->snapshots_written()
        << " snapshots before it are in " << r.file->path();
    std::error_code ec;
    if (std::filesystem::exists(r.checkpoint_path, ec))
      err << "; the last checkpoint, " << r.checkpoint_path << ", is intact (dpm run --resume " << r.checkpoint_path
          << ")";
    err << "\n";
    code = 1;
  }
  try {
    r.file->flush_series();
    r.file->write_statistics(r.sim->statistics());
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    if (code == 0) code = 1;
  }
  if (tty) err << "\n";
  times.wall = std::chrono::duration<double>(Clock::now() - t0).count();
  if (!o.quiet) print_summary(out, r.scene, *r.sim, last, times, reports, *r.file);
  return code;
}

bool parse_wall_time(const std::string& text, double& seconds) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    return false;
  }
  const std::string unit = text.substr(used);
  double scale = 0.0;
  if (unit.empty() || unit == "s") scale = 1.0;
  else if (unit == "min" || unit == "m") scale = 60.0;
  else if (unit == "h") scale = 3600.0;
  if (!(scale > 0.0) || !(v >= 0.0) || !std::isfinite(v)) return false;
  seconds = v * scale;
  return true;
}

}  // namespace dpm
