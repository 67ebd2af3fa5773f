// dpm command-line interface: thin layer over core/app/commands.hpp.
#include <CLI/CLI.hpp>
#include <Kokkos_Core.hpp>
#if defined(KOKKOS_ENABLE_OPENMP)
#include <omp.h>
#endif
#include <cstdlib>
#include <iostream>

#include "core/app/commands.hpp"
#include "core/app/thread_count.hpp"

#ifndef DPM_DEFAULT_BACKEND
#define DPM_DEFAULT_BACKEND "default"
#endif

int main(int argc, char** argv) {
  CLI::App app{"dpm: discrete particle model of gas-fluidised beds (CFD-DEM)"};
  app.require_subcommand(1);
  dpm::RunOptions o;
  o.backend = DPM_DEFAULT_BACKEND;
  int threads = 0;
  bool name_only = false;
  auto add_common = [&](CLI::App* c, bool required) {
    auto* scene = c->add_option("scene", o.scene_file, "scene file (TOML, see docs/scenes.md)");
    if (required) scene->required();
    c->add_option("--set", o.overrides, "override a scene key: key.path=value (repeatable)")->take_all();
    c->add_option("--backend", o.backend, "Kokkos backend: default or serial");
    c->add_option("--threads", threads,
                  "OpenMP threads (default: OMP_NUM_THREADS, else for `run` the cores that are idle at its start)");
  };
  CLI::App* run = app.add_subcommand("run", "run a scene and write OUT/<name>.h5 and .xdmf");
  add_common(run, false);
  run->add_option("--out", o.out_dir, "output folder (default: out; with --resume the checkpoint's folder)");
  run->add_option("--resume", o.resume,
                  "continue the run of a checkpoint file or of the one checkpoint in an output folder "
                  "(docs/output.md); the scene, if given, must be the checkpoint's");
  std::string every;
  run->add_option("--checkpoint-every", every,
                  "wall time between checkpoints, e.g. 30min, 90s, 2h; 0: none by wall time (default 30min)");
  run->add_flag("--quiet,-q", o.quiet, "no progress output and no summary");
  CLI::App* check = app.add_subcommand("check", "validate a scene and print its derived quantities");
  add_common(check, true);
  check->add_flag("--name-only", name_only, "print only the scene name");
  CLI::App* info = app.add_subcommand("info", "print version, backends, threads and precision");
  info->add_option("--threads", threads, "OpenMP threads");
  bool series_columns = false;
  info->add_flag("--series-columns", series_columns,
                 "print the time-series columns as docs/output.md lists them (core/output/series.hpp)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  if (*run && o.scene_file.empty() && o.resume.empty()) {
    std::cerr << "run: a scene file is required (or --resume a checkpoint)\n";
    return 2;
  }
  if (*run && !every.empty() && !dpm::parse_wall_time(every, o.checkpoint_every)) {
    std::cerr << "run: --checkpoint-every " << every << ": expected a wall time such as 30min, 90s or 2h\n";
    return 2;
  }
  // The serial backend runs its kernels on one thread; Kokkos still uses
  // its default host space (OpenMP) for host allocations and copies, whose
  // idle threads would then spin on the other cores: one thread for those
  // too, unless --threads says otherwise.
  if (o.backend == "serial" && threads == 0) threads = 1;
  // `run` without --threads or OMP_NUM_THREADS: the cores idle at its start
  // (core/app/thread_count.hpp), so that a run beside a CPU-bound process
  // does not stall on a descheduled thread at every parallel pass.
  if (*run && threads == 0 && !getenv("OMP_NUM_THREADS")) {
    const dpm::ThreadChoice c = dpm::choose_thread_count();
    if (c.threads > 0) threads = c.threads;
    o.threads_note = c.note;
  }
  // The OpenMP runtime has read OMP_NUM_THREADS when the program was loaded:
  // set the count through the API before Kokkos starts its threads.
  if (threads > 0) {
    setenv("OMP_NUM_THREADS", std::to_string(threads).c_str(), 1);
#if defined(KOKKOS_ENABLE_OPENMP)
    omp_set_num_threads(threads);
#endif
  }
  if (!getenv("OMP_PROC_BIND")) setenv("OMP_PROC_BIND", "false", 0);
  int kargc = 1;
  Kokkos::initialize(kargc, argv);
  int code = 0;
  {
    if (*run) code = dpm::run_command(o, std::cout, std::cerr);
    else if (*check) code = dpm::check_command(o, name_only, std::cout, std::cerr);
    else code = dpm::info_command(std::cout, o.backend, series_columns);
  }
  Kokkos::finalize();
  return code;
}
