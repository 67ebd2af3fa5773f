// Gas-phase step cost (docs/performance.md): wall time per step DT,
// cell-updates per second and the share of the time spent in the linear
// solver, for the 39 x 60 grid of the bubble-injection scene (thesis ch. 5,
// table 5.1: 0.195 x 0.30 m, background influx 0.5 m/s, the three central
// cells at 2.5 m/s, no-slip side walls, atmosphere at the top) and for a
// 200 x 400 grid of the same 5 mm cells (1.0 x 2.0 m, a 15 mm jet in the
// middle). Gas only (eps = 1 inside, 0.4 in the influx cells), DT = 1e-4 s.
// The state is first advanced by `warm` steps (the jet develops), then
// `steps` steps are timed.
//
// usage: bench_gas [--threads N] [--steps S] [--warm W] [--grid small|large|both]
//                  [--solver direct|iterative] [--scheme upwind|van-leer]   (defaults: direct, upwind)
// Without --threads it runs itself once with 1 and once with 2 threads.
// Appends JSON lines to perf/results/gas.jsonl.
#include <Kokkos_Core.hpp>
#if defined(KOKKOS_ENABLE_OPENMP)
#include <omp.h>
#endif
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/gas/gas_solver.hpp"

#ifndef DPM_SOURCE_DIR
#define DPM_SOURCE_DIR "."
#endif

namespace {

dpm::GasBoundarySpec segment(dpm::GasSide side, dpm::CellFlag kind, double lo, double hi) {
  dpm::GasBoundarySpec b;
  b.side = side;
  b.kind = kind;
  b.lo = lo;
  b.hi = hi;
  b.pressure = 101325.0;
  return b;
}

dpm::GasBoundarySpec influx(double lo, double hi, double velocity) {
  dpm::GasBoundarySpec b = segment(dpm::GasSide::Bottom, dpm::CellFlag::Influx, lo, hi);
  b.velocity = velocity;
  b.void_fraction = 0.4;
  return b;
}

struct Case {
  const char* name;
  int nx, ny;
};

}  // namespace

int main(int argc, char** argv) {
  int threads = 0, steps = 200, warm = 300;
  std::string grid = "both", solver = "direct", scheme = "upwind";
  for (int a = 1; a + 1 < argc; a += 2) {
    const std::string k = argv[a], v = argv[a + 1];
    if (k == "--threads") threads = std::atoi(v.c_str());
    else if (k == "--steps") steps = std::atoi(v.c_str());
    else if (k == "--warm") warm = std::atoi(v.c_str());
    else if (k == "--grid") grid = v;
    else if (k == "--solver") solver = v;
    else if (k == "--scheme") scheme = v;
    else {
      std::fprintf(stderr, "unknown option %s\n", k.c_str());
      return 2;
    }
  }
  if (threads == 0) {  // one process per thread count: OpenMP fixes its team at start-up
    int code = 0;
    for (int t : {1, 2}) {
      std::ostringstream cmd;
      cmd << "'" << argv[0] << "' --threads " << t << " --steps " << steps << " --warm " << warm << " --grid " << grid
          << " --solver " << solver << " --scheme " << scheme;
      code |= std::system(cmd.str().c_str());
    }
    return code == 0 ? 0 : 1;
  }
  setenv("OMP_NUM_THREADS", std::to_string(threads).c_str(), 1);
#if defined(KOKKOS_ENABLE_OPENMP)
  omp_set_num_threads(threads);
#endif
  if (!getenv("OMP_PROC_BIND")) setenv("OMP_PROC_BIND", "spread", 0);
  int kargc = 1;
  Kokkos::initialize(kargc, argv);
  {
    std::vector<Case> cases;
    if (grid != "large") cases.push_back({"bubble_injection_39x60", 39, 60});
    if (grid != "small") cases.push_back({"large_200x400", 200, 400});
    char host[256] = "?";
    gethostname(host, sizeof host);
    const std::filesystem::path dir = std::filesystem::path(DPM_SOURCE_DIR) / "perf" / "results";
    std::filesystem::create_directories(dir);
    std::ofstream json(dir / "gas.jsonl", std::ios::app);
    for (const Case& c : cases) {
      const double h = 0.005, W = c.nx * h, H = c.ny * h;
      dpm::GasSpec s;
      s.enabled = true;
      s.nx = c.nx;
      s.ny = c.ny;
      s.linear_solver = solver == "direct" ? dpm::GasLinearSolver::Direct : dpm::GasLinearSolver::Iterative;
      s.convection = scheme == "van-leer" ? dpm::GasConvection::VanLeer : dpm::GasConvection::Upwind;
      const int mid = c.nx / 2;  // the jet: three cells around the middle
      const double j0 = (mid - 1) * h, j1 = (mid + 2) * h;
      s.boundaries = {influx(0.0, j0, 0.5), influx(j0, j1, 2.5), influx(j1, W, 0.5),
                      segment(dpm::GasSide::Top, dpm::CellFlag::Pressure, 0.0, W)};
      dpm::GasSolver gas(s, W, H, 1e-4, 9.81);
      for (int n = 0; n < warm; ++n) gas.step();
      const dpm::GasTotals t0 = gas.totals();
      const auto a = std::chrono::steady_clock::now();
      double r0_max = 0.0;
      for (int n = 0; n < steps; ++n) {
        gas.step();
        r0_max = std::max(r0_max, gas.last_step().initial_residual);
      }
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
      const dpm::GasTotals t1 = gas.totals();
      const double per_step = wall / steps;
      const double cells = static_cast<double>(c.nx) * c.ny;
      const double lin_share = (t1.linear_seconds - t0.linear_seconds) / (t1.seconds - t0.seconds);
      const double its = static_cast<double>(t1.iterations - t0.iterations) / steps;
      const double lits = static_cast<double>(t1.linear_iterations - t0.linear_iterations) / steps;
      const long facts = t1.factorizations - t0.factorizations;
      std::printf(
          "%-24s %dx%d  threads %d  %s %s: %.3f ms/step, %.3e cell-updates/s, linear solve %.1f %% of the step, "
          "%.2f corrections/step, %.1f linear iterations/step, %ld factorisations, initial residual <= %.1e, "
          "memory %.1f MiB\n",
          c.name, c.nx, c.ny, threads, solver.c_str(), scheme.c_str(), 1e3 * per_step, cells / per_step,
          100.0 * lin_share, its, lits, facts, r0_max, gas.bytes() / 1048576.0);
      json << "{\"bench\":\"gas\",\"case\":\"" << c.name << "\",\"nx\":" << c.nx << ",\"ny\":" << c.ny
           << ",\"threads\":" << threads << ",\"backend\":\"" << Kokkos::DefaultHostExecutionSpace::name()
           << "\",\"host\":\"" << host << "\",\"solver\":\"" << solver << "\",\"scheme\":\"" << scheme
           << "\",\"steps\":" << steps << ",\"seconds_per_step\":" << per_step
           << ",\"cell_updates_per_second\":" << cells / per_step << ",\"linear_share\":" << lin_share
           << ",\"corrections_per_step\":" << its << ",\"linear_iterations_per_step\":" << lits
           << ",\"factorizations\":" << facts << ",\"bytes\":" << gas.bytes() << "}\n";
    }
  }
  Kokkos::finalize();
  return 0;
}
