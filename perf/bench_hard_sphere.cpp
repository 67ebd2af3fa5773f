// Hard-sphere throughput benchmark (docs/performance.md): collisions per
// second of the serial event processor, for its event searches
// (hard_sphere.event_search = "calendar", "tree", "heap"), and of the cell-parallel
// processor (hard_sphere.processor = "parallel"), on two systems:
//
//  gas_2d  a dense elastic hard-disc gas of N discs of 850 um (default
//          40,000) on a jittered hexagonal lattice at area fraction 0.6 in
//          a square box with walls, no gravity, random velocities of
//          0.5 m/s rms per component.
//  bed_3d  the 3-D flat bed of thesis ch. 4 §6: 14,000 aluminium spheres
//          of 4 mm (2700 kg/m^3) in a box 0.15 m wide, 0.5 m high and
//          22 mm deep with walls on all six sides, gravity on, and the
//          thesis' ideal collision parameters (e = e_w = 1, mu = mu_w = 0,
//          the "ideal particles" case it ran in 2-D and 3-D). There is no
//          gas, so the bed is given a fluidised-looking state instead: a
//          jittered simple cubic lattice of pitch 4.4 mm (5 layers across
//          the depth, 34 across the width, 83 rows: an expanded bed 0.365 m
//          high at solids fraction 0.39) with random velocities of 0.5 m/s
//          rms per component. Over the benchmark (10 + 100 steps of 1e-4 s
//          = 11 ms) gravity adds only 0.11 m/s downwards and moves a
//          particle at rest by 0.6 mm, so the bed does not settle, and
//          elastic collisions cannot cool it: no lasting contacts, no
//          collision-limit failure, and a collision rate (0.14 per particle
//          and step) that stays constant over hundreds of steps, so that the
//          figure does not depend on the step count. (With the non-ideal
//          e = 0.9, mu = 0.3 and no gas to feed it the bed cools: the rate
//          falls from 0.15 to 0.04 per particle and step within 100 steps.)
//
// The same bits come out of every search (tests/physics/test_hard_sphere.cpp);
// this reports their speed, the stage timers of the timed part, and
// appends JSON lines to perf/results/hard_sphere.jsonl.
//
// usage: bench_hard_sphere [N] [steps] [backend] [systems] [configs] [regions]
//        (defaults 40000 200 serial all both 2; N is the 2-D disc count, the
//        3-D bed always has 14,000 spheres; systems: all, 2d or 3d;
//        configs: both (tree and heap), tree, heap, calendar, parallel
//        (the cell-parallel processor with `regions` slabs) or all)
#include <sys/resource.h>
#include <Kokkos_Core.hpp>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/placement/particles.hpp"
#include "core/scene/scene.hpp"
#include "core/steppers/simulation.hpp"

#ifndef DPM_SOURCE_DIR
#define DPM_SOURCE_DIR "."
#endif

namespace {

struct System {
  std::string name;  // JSON "bench"
  dpm::Scene scene;
  dpm::HostParticles particles;
  double phi;
};

int g_regions = 2;  // hard_sphere.regions of the "parallel" configuration
// "tree", "heap", "calendar": the serial reference with that search; "parallel": the
// cell-parallel processor (kernels/hard_sphere/region_processor.hpp).
std::string search_toml(const char* search) {
  if (std::string(search) == "parallel")
    return "[hard_sphere]\nprocessor = \"parallel\"\nregions = " + std::to_string(g_regions) + "\n";
  return std::string("[hard_sphere]\nprocessor = \"serial\"\nevent_search = \"") + search + "\"\n";
}

System gas_2d(long n_req, const char* search) {
  const double d = 850e-6, phi = 0.6, rho = 2930.0;
  const double a = d * std::sqrt(M_PI / (2.0 * std::sqrt(3.0) * phi));  // hexagonal pitch
  const long nx = static_cast<long>(std::ceil(std::sqrt(n_req * std::sqrt(3.0) / 2.0)));
  const long ny = (n_req + nx - 1) / nx;
  const double width = (nx + 0.5) * a, height = ny * a * std::sqrt(3.0) / 2.0 + a;
  std::ostringstream t;
  t.precision(17);
  t << "[scene]\nname = \"bench_hs\"\ndimension = 2\nduration = 1.0\n[domain]\nwidth = " << width
    << "\nheight = " << height << "\n[time]\ndt = 1.0e-4\n[particles]\nmodel = \"hard-sphere\"\n"
    << "[[particles.species]]\nname = \"glass\"\ndensity = " << rho << "\ndiameter = " << d
    << "\ncount = 1\nplacement = { kind = \"lattice\", region = [0.0, " << width << ", 0.0, " << height
    << "] }\n[collisions]\nrestitution = 1.0\n[effects]\ngravity = false\n"
    << search_toml(search);
  System sys{"hard_sphere_gas_2d", dpm::parse_scene_text(t.str(), "bench_hard_sphere"), {}, phi};
  dpm::HostParticles& p = sys.particles;
  p.dimension = 2;
  dpm::Rng rng(1);
  const double jitter = 0.2 * (a - d);  // two neighbours close by at most 2 sqrt(2) jitter < a - d
  for (long j = 0; j < ny; ++j)
    for (long i = 0; i < nx && p.size() < n_req; ++i) {
      p.position.push_back((i + 0.5 + 0.5 * (j % 2)) * a + jitter * (2 * rng.uniform() - 1));
      p.position.push_back((j + 1) * a * std::sqrt(3.0) / 2.0 + jitter * (2 * rng.uniform() - 1));
      p.velocity.push_back(0.5 * rng.normal());
      p.velocity.push_back(0.5 * rng.normal());
      p.angular_velocity.push_back(0.0);
      p.radius.push_back(0.5 * d);
      p.mass.push_back(rho * M_PI / 6 * d * d * d);
      p.species.push_back(0);
      p.id.push_back(static_cast<int>(p.size()));
    }
  return sys;
}

System bed_3d(const char* search) {
  const long n_req = 14000;
  const double d = 4e-3, rho = 2700.0, width = 0.15, height = 0.5, depth = 0.022;
  const long nz = 5;
  const double a = depth / nz;  // 4.4 mm
  const long nx = static_cast<long>(width / a);
  const long ny = (n_req + nx * nz - 1) / (nx * nz);
  const double phi = n_req * (M_PI / 6 * d * d * d) / (width * depth * ny * a);
  std::ostringstream t;
  t.precision(17);
  t << "[scene]\nname = \"bench_hs3\"\ndimension = 3\nduration = 1.0\n[domain]\nwidth = " << width
    << "\nheight = " << height << "\ndepth = " << depth << "\n[time]\ndt = 1.0e-4\n[particles]\n"
    << "model = \"hard-sphere\"\n[[particles.species]]\nname = \"aluminium\"\ndensity = " << rho << "\ndiameter = " << d
    << "\ncount = 1\nplacement = { kind = \"lattice\", region = [0.0, " << width << ", 0.0, " << height << ", 0.0, "
    << depth << "] }\n"
    << "[collisions]\nrestitution = 1.0\nfriction = 0.0\ntangential_restitution = 0.0\n"
    << "wall = { restitution = 1.0, friction = 0.0, tangential_restitution = 0.0 }\n"
    << "[effects]\ngravity = true\n"
    << search_toml(search);
  System sys{"hard_sphere_flat_bed_3d", dpm::parse_scene_text(t.str(), "bench_hard_sphere"), {}, phi};
  dpm::HostParticles& p = sys.particles;
  p.dimension = 3;
  dpm::Rng rng(2);
  const double jitter = 0.2 * (a - d);  // on each axis: neighbours stay more than a - 2 jitter > d apart
  for (long j = 0; j < ny; ++j)
    for (long l = 0; l < nz; ++l)
      for (long i = 0; i < nx && p.size() < n_req; ++i) {
        p.position.push_back((i + 0.5) * a + jitter * (2 * rng.uniform() - 1));
        p.position.push_back((j + 0.5) * a + jitter * (2 * rng.uniform() - 1));
        p.position.push_back((l + 0.5) * a + jitter * (2 * rng.uniform() - 1));
        for (int k = 0; k < 3; ++k) p.velocity.push_back(0.5 * rng.normal());
        for (int k = 0; k < 3; ++k) p.angular_velocity.push_back(0.0);
        p.radius.push_back(0.5 * d);
        p.mass.push_back(rho * M_PI / 6 * d * d * d);
        p.species.push_back(0);
        p.id.push_back(static_cast<int>(p.size()));
      }
  return sys;
}

// User + system time of the process (all its threads).
double process_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + 1e-6 * u.ru_utime.tv_usec + u.ru_stime.tv_sec + 1e-6 * u.ru_stime.tv_usec;
}

// FNV-1a over the bits of the final state: equal hashes, equal trajectories
// (to compare builds and searches).
std::uint64_t state_hash(const dpm::HostParticles& p) {
  std::uint64_t h = 1469598103934665603ull;
  for (const std::vector<double>* v : {&p.position, &p.velocity, &p.angular_velocity})
    for (double x : *v) {
      std::uint64_t b;
      std::memcpy(&b, &x, sizeof b);
      for (int k = 0; k < 8; ++k) h = (h ^ ((b >> (8 * k)) & 0xff)) * 1099511628211ull;
    }
  return h;
}

void run(const System& sys, const char* search, long steps, const std::string& backend) {
  auto sim = dpm::make_simulation(sys.scene, sys.particles, backend);
  for (int k = 0; k < 10; ++k) sim->advance();  // warm-up
  const dpm::Ledger l0 = sim->ledger();
  const std::map<std::string, dpm::StageStat> st0 = sim->stages();
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = process_cpu_seconds();
  for (long k = 0; k < steps; ++k) sim->advance();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu = process_cpu_seconds() - cpu0;
  const dpm::Ledger l1 = sim->ledger();
  const double coll = static_cast<double>(l1.collisions + l1.wall_collisions - l0.collisions - l0.wall_collisions);
  const long n = sys.particles.size();
  const int threads = dpm::backend_concurrency(backend);
  std::printf(
      "%-24s search %-4s  N %ld  steps %ld  collisions %.0f  wall %.3f s  %.3e collisions/s  backend %s "
      "threads %d\n    process CPU time %.3f s (%.3e collisions per CPU second: less sensitive to a shared "
      "machine's load with one thread)\n",
      sys.name.c_str(), search, n, steps, coll, wall, coll / wall, backend.c_str(), threads, cpu, coll / cpu);
  if (std::string(search) == "parallel")
    std::printf(
        "    parallel: %d slabs on %d threads, %ld border events (%.2f %% of the events, serial), %ld segments, "
        "%ld events undone\n",
        l1.regions, l1.threads, l1.border_events - l0.border_events,
        100.0 * (l1.border_events - l0.border_events) / coll, l1.segments - l0.segments, l1.undone - l0.undone);
  std::printf(
      "    collisions per particle and step: %.3f over the timed part, %.3f in its last step; list rebuilds "
      "%ld\n    stages (s, share of the timed wall time):",
      coll / (n * static_cast<double>(steps)), l1.step_collisions / static_cast<double>(n),
      l1.list_rebuilds - l0.list_rebuilds);
  std::ostringstream js;
  for (const auto& [name, s1] : sim->stages()) {
    const auto it = st0.find(name);
    const double sec = s1.seconds - (it == st0.end() ? 0.0 : it->second.seconds);
    std::printf(" %s %.3f (%.0f %%)", name.c_str(), sec, 100.0 * sec / wall);
    js << (js.tellp() > 0 ? "," : "") << "\"" << name << "\":" << sec;
  }
  std::printf("\n    state hash %016llx (positions, velocities and spins at the end, bit for bit)\n",
              static_cast<unsigned long long>(state_hash(sim->snapshot())));
  std::filesystem::create_directories(std::string(DPM_SOURCE_DIR) + "/perf/results");
  std::ofstream(std::string(DPM_SOURCE_DIR) + "/perf/results/hard_sphere.jsonl", std::ios::app)
      << "{\"bench\":\"" << sys.name << "\",\"search\":\"" << search << "\",\"n\":" << n << ",\"phi\":" << sys.phi
      << ",\"steps\":" << steps << ",\"collisions\":" << coll << ",\"wall_s\":" << wall
      << ",\"collisions_per_s\":" << coll / wall << ",\"cpu_s\":" << cpu << ",\"backend\":\"" << backend
      << "\",\"threads\":" << threads << ",\"stages_s\":{" << js.str() << "}}\n";
}

}  // namespace

int main(int argc, char** argv) {
  const long n_req = argc > 1 ? std::atol(argv[1]) : 40000;
  const long steps = argc > 2 ? std::atol(argv[2]) : 200;
  const std::string backend = argc > 3 ? argv[3] : "serial";
  const std::string systems = argc > 4 ? argv[4] : "all";
  const std::string searches = argc > 5 ? argv[5] : "both";
  if (argc > 6) g_regions = std::atoi(argv[6]);
  if ((systems != "all" && systems != "2d" && systems != "3d") ||
      (searches != "both" && searches != "all" && searches != "tree" && searches != "heap" && searches != "calendar" &&
       searches != "parallel") ||
      g_regions < 1) {
    std::fprintf(stderr,
                 "usage: bench_hard_sphere [N] [steps] [backend] [all|2d|3d] [both|all|tree|heap|calendar|parallel] "
                 "[regions]\n");
    return 2;
  }
  Kokkos::initialize(argc, argv);
  {
    for (const char* search : {"tree", "heap", "calendar", "parallel"}) {
      const std::string sr = search;
      const bool on = searches == "all" || searches == sr || (searches == "both" && sr != "parallel");
      if (!on) continue;
      if (systems != "3d") run(gas_2d(n_req, search), search, steps, backend);
      if (systems != "2d") run(bed_3d(search), search, steps, backend);
    }
  }
  Kokkos::finalize();
  return 0;
}
