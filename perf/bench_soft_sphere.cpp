// Soft-sphere throughput benchmark (docs/performance.md).
//
// Builds a dense settled bed of ~45,000 glass particles (850 um, 2930 kg/m^3)
// in a 0.195 m wide box (2-D: discs; 3-D: a flat bed 10 diameters deep),
// k_n = 100 N/m, mu = 0.15, e = 0.96, beta0 = 0, DT_contact = 1e-5 s, and
// times a fixed number of contact sub-steps (default 5,000) on the thread
// count it was started with. Reports particle-substeps per second and bytes
// per particle, and appends one JSON line to perf/results/soft_sphere.jsonl.
//
// Preparation (not timed): the particles start on a close-packed lattice
// (hexagonal rows in 2-D, hcp layers in 3-D) pre-compressed to its static
// overlaps, with a tiny random jitter, and settle under gravity with strongly
// damped contacts (e = 0.05) until the kinetic energy is below 1e-4 m g d per
// particle (at least 0.05 s, at most --settle-max, default 0.2 s, simulated). The settled bed is cached in
// perf/results/ and reused. --write-lammps writes it as a LAMMPS data file
// (atom_style sphere) so that LAMMPS runs the identical bed
// (perf/lammps/in.soft_sphere_{2d,3d}).
//
// Threads: see main() (OMP_PROC_BIND / OMP_NUM_THREADS handling).
//
// Exit codes: 0 ok, 2 bad arguments, 3 the run became numerically invalid.
#include <malloc.h>
#include <Kokkos_Core.hpp>
#if defined(KOKKOS_ENABLE_OPENMP)
#include <omp.h>
#endif
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/placement/particles.hpp"
#include "core/scene/scene.hpp"
#include "core/steppers/simulation.hpp"

#ifndef DPM_SOURCE_DIR
#define DPM_SOURCE_DIR "."
#endif

namespace {

// ---- the bed ---------------------------------------------------------------
constexpr double kDiameter = 850e-6;        // m
constexpr double kDensity = 2930.0;         // kg/m^3 (glass)
constexpr double kWidth = 0.195;            // m
constexpr double kDepth3 = 10 * kDiameter;  // m, 3-D bed depth (z)
constexpr double kHeight2 = 0.25;           // m, box height (the 2-D bed is ~0.145 m high)
constexpr double kHeight3 = 0.03;           // m, box height (the 3-D bed is ~0.014 m high)
constexpr double kStiffness = 100.0;        // N/m
constexpr double kFriction = 0.15;
constexpr double kRestitution = 0.96;        // timed run
constexpr double kSettleRestitution = 0.05;  // preparation only: damps the settling
constexpr double kContactDt = 1e-5;          // s
constexpr double kLatticeGap = 0.001;        // horizontal lattice pitch = (1 + gap) d
constexpr double kJitter = 1e-4;             // random lattice displacement, fraction of d
constexpr long kCount = 45000;

struct Options {
  int dim = 2;
  int threads = 0;
  long substeps = 5000;
  long warmup = 100;
  long count = kCount;
  double settle_max = 0.2;  // s of simulated settling at most
  std::string write_lammps;
  std::string json = std::string(DPM_SOURCE_DIR) + "/perf/results/soft_sphere.jsonl";
  std::string cache_dir = std::string(DPM_SOURCE_DIR) + "/perf/results";
  bool use_cache = true;
  std::string label;
  double skin = 0.0;  // soft_sphere.neighbor_skin; 0: the scene default
};

[[noreturn]] void usage(const char* msg) {
  if (msg) std::cerr << "bench_soft_sphere: " << msg << "\n";
  std::cerr << "usage: bench_soft_sphere [--dim 2|3] [--threads N] [--substeps N] [--warmup N]\n"
               "                         [--count N] [--write-lammps FILE] [--json FILE] [--no-cache]\n"
               "                         [--label TEXT] [--skin F (soft_sphere.neighbor_skin)]\n";
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto val = [&]() -> std::string {
      if (i + 1 >= argc) usage(("missing value after " + a).c_str());
      return argv[++i];
    };
    try {
      if (a == "--dim") o.dim = std::stoi(val());
      else if (a == "--threads") o.threads = std::stoi(val());
      else if (a == "--substeps") o.substeps = std::stol(val());
      else if (a == "--warmup") o.warmup = std::stol(val());
      else if (a == "--count") o.count = std::stol(val());
      else if (a == "--settle-max") o.settle_max = std::stod(val());
      else if (a == "--write-lammps") o.write_lammps = val();
      else if (a == "--json") o.json = val();
      else if (a == "--no-cache") o.use_cache = false;
      else if (a == "--label") o.label = val();
      else if (a == "--skin") o.skin = std::stod(val());
      else if (a == "-h" || a == "--help") usage(nullptr);
      else usage(("unknown option " + a).c_str());
    } catch (const std::logic_error&) {
      usage(("bad value for " + a).c_str());
    }
  }
  if (o.dim != 2 && o.dim != 3) usage("--dim must be 2 or 3");
  if (o.substeps < 1 || o.warmup < 0 || o.count < 1 || o.threads < 0) usage("counts must be positive");
  return o;
}

// The box height: the reference one up to kCount particles; for more, taller
// in proportion (the bed keeps the reference width and grows in height).
double box_height(int dim, long count) {
  const double base = dim == 2 ? kHeight2 : kHeight3;
  return count > kCount ? base * static_cast<double>(count) / kCount : base;
}

// Scene text for the bed; `dt`/`substeps` give DT = substeps * DT_contact.
std::string scene_text(const Options& o, double restitution, int substeps, double duration) {
  std::ostringstream s;
  s.precision(17);
  s << "[scene]\nname = \"bench_soft_sphere_" << o.dim << "d\"\ndimension = " << o.dim << "\nduration = " << duration
    << "\nseed = 1\n\n[domain]\nwidth = " << kWidth << "\nheight = " << box_height(o.dim, o.count) << "\n";
  if (o.dim == 3) s << "depth = " << kDepth3 << "\n";
  s << "\n[time]\ndt = " << kContactDt * substeps << "\ncontact_substeps = " << substeps
    << "\nintegrator = \"verlet\"\n\n[particles]\nmodel = \"soft-sphere\"\n\n[[particles.species]]\n"
    << "name = \"glass\"\ndensity = " << kDensity << "\ndiameter = " << kDiameter << "\ncount = " << o.count
    << "\nplacement = { kind = \"random\", region = [0.0, " << kWidth << ", 0.0, " << box_height(o.dim, o.count);
  if (o.dim == 3) s << ", 0.0, " << kDepth3;
  s << "] }\n\n[collisions]\nrestitution = " << restitution << "\nfriction = " << kFriction
    << "\ntangential_restitution = 0.0\nwall = { restitution = " << restitution << ", friction = " << kFriction
    << " }\n\n[soft_sphere]\nnormal_stiffness = " << kStiffness << "\n";
  if (o.skin > 0.0) s << "neighbor_skin = " << o.skin << "\n";
  s << "\n[effects]\ngravity = true\n";
  return s.str();
}

// Close-packed lattice (hexagonal rows in 2-D, hcp layers in 3-D) with the
// horizontal pitch (1 + gap) d and the vertical spacing pre-compressed to the
// overlaps of static equilibrium under the weight above (each particle rests
// on 2 (2-D) or 3 (3-D) below), plus a tiny jitter that breaks the symmetry.
// Settling from here only has to damp a small oscillation.
dpm::HostParticles lattice_bed(const Options& o) {
  const int D = o.dim;
  const double d = kDiameter, r = 0.5 * d, p = (1.0 + kLatticeGap) * d;
  const double jitter = kJitter * d;
  const double margin = 0.5 * kLatticeGap * d;  // keeps the lattice off the walls
  const double mass = kDensity * M_PI / 6.0 * d * d * d;
  const double wgt = mass * 9.81;
  // in-plane distance from a particle to the ones it rests on, and their number
  const double h = D == 2 ? 0.5 * p : p / std::sqrt(3.0);
  const int below = D == 2 ? 2 : 3;
  // the lattice sites of one layer (2-D: a row), at height 0
  std::vector<std::array<double, 2>> layer[2];  // (x, z) for even / odd layers
  const double x0 = r + margin, xmax = kWidth - r - margin;
  for (int b = 0; b < 2; ++b) {
    if (D == 2) {
      for (double x = x0 + (b ? 0.5 * p : 0.0); x <= xmax; x += p) layer[b].push_back({x, 0.0});
    } else {
      const double dz = p * std::sqrt(3.0) / 2.0, zmax = kDepth3 - r - margin;
      for (long row = 0;; ++row) {
        const double z = r + margin + (b ? p / (2.0 * std::sqrt(3.0)) : 0.0) + row * dz;
        if (z > zmax) break;
        const double xs = x0 + ((row % 2) != b ? 0.5 * p : 0.0);
        for (double x = xs; x <= xmax; x += p) layer[b].push_back({x, z});
      }
    }
  }
  const double per_layer = 0.5 * (layer[0].size() + layer[1].size());
  const long layers = static_cast<long>(std::ceil(o.count / per_layer));
  dpm::Rng rng(12345);
  dpm::HostParticles hp;
  hp.dimension = D;
  double y = 0.0;
  for (long l = 0; l < layers && hp.size() < o.count; ++l) {
    const double load = (layers - l) * wgt;  // carried by each particle of layer l
    if (l == 0) {
      y = r - load / kStiffness;  // on the floor
    } else {
      const double s = std::sqrt(std::max(d * d - h * h, 0.0)) / d;  // sin of the contact angle
      const double dist = d - load / (below * s * kStiffness);
      y += std::sqrt(dist * dist - h * h);
    }
    if (y > box_height(D, o.count) - r) break;
    for (const auto& q : layer[l % 2]) {
      if (hp.size() >= o.count) break;
      const double pos[3] = {q[0], y, q[1]};
      for (int k = 0; k < D; ++k) hp.position.push_back(pos[k] + jitter * (2.0 * rng.uniform() - 1.0));
      for (int k = 0; k < D; ++k) hp.velocity.push_back(0.0);
      for (int k = 0; k < hp.spin_dim(); ++k) hp.angular_velocity.push_back(0.0);
      hp.radius.push_back(r);
      hp.mass.push_back(mass);
      hp.species.push_back(0);
      hp.id.push_back(static_cast<int>(hp.radius.size()) - 1);
    }
  }
  if (hp.size() < o.count) {
    std::cerr << "bench_soft_sphere: only " << hp.size() << " particles fit the box\n";
    std::exit(2);
  }
  return hp;
}

// ---- cache of the settled bed --------------------------------------------
std::string cache_path(const Options& o) {
  std::ostringstream s;
  s << o.cache_dir << "/bed_" << o.dim << "d_" << o.count << ".bin";
  return s.str();
}
constexpr std::uint64_t kCacheMagic = 0x64706d6265640003ull;  // bump when the bed recipe changes

bool load_bed(const Options& o, dpm::HostParticles& hp) {
  std::ifstream f(cache_path(o), std::ios::binary);
  if (!f) return false;
  std::uint64_t magic = 0;
  long n = 0;
  int dim = 0;
  f.read(reinterpret_cast<char*>(&magic), sizeof magic);
  f.read(reinterpret_cast<char*>(&dim), sizeof dim);
  f.read(reinterpret_cast<char*>(&n), sizeof n);
  if (!f || magic != kCacheMagic || dim != o.dim || n != o.count) return false;
  hp = dpm::HostParticles{};
  hp.dimension = dim;
  const int R = hp.spin_dim();
  auto rd = [&](auto& v, std::size_t len) {
    v.resize(len);
    f.read(reinterpret_cast<char*>(v.data()), len * sizeof(v[0]));
  };
  rd(hp.position, n * dim);
  rd(hp.velocity, n * dim);
  rd(hp.angular_velocity, n * R);
  rd(hp.radius, n);
  rd(hp.mass, n);
  rd(hp.species, n);
  rd(hp.id, n);
  return static_cast<bool>(f);
}

void save_bed(const Options& o, const dpm::HostParticles& hp) {
  std::ofstream f(cache_path(o), std::ios::binary);
  if (!f) return;
  const long n = hp.size();
  const int dim = hp.dimension;
  f.write(reinterpret_cast<const char*>(&kCacheMagic), sizeof kCacheMagic);
  f.write(reinterpret_cast<const char*>(&dim), sizeof dim);
  f.write(reinterpret_cast<const char*>(&n), sizeof n);
  auto wr = [&](const auto& v) { f.write(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(v[0])); };
  wr(hp.position);
  wr(hp.velocity);
  wr(hp.angular_velocity);
  wr(hp.radius);
  wr(hp.mass);
  wr(hp.species);
  wr(hp.id);
}

// ---- LAMMPS data file (atom_style sphere) ---------------------------------
void write_lammps(const std::string& path, const dpm::HostParticles& hp) {
  std::ofstream f(path);
  if (!f) {
    std::cerr << "bench_soft_sphere: cannot write " << path << "\n";
    std::exit(2);
  }
  const int D = hp.dimension, R = hp.spin_dim();
  const long n = hp.size();
  f.precision(17);
  f << "LAMMPS data file written by dpm bench_soft_sphere (settled bed, " << D << "-D, SI units)\n\n"
    << n << " atoms\n1 atom types\n\n"
    << 0.0 << " " << kWidth << " xlo xhi\n"
    << 0.0 << " " << box_height(D, n) << " ylo yhi\n";
  if (D == 3) f << 0.0 << " " << kDepth3 << " zlo zhi\n\n";
  else f << -kDiameter << " " << kDiameter << " zlo zhi\n\n";
  // Atoms (sphere): id type diameter density x y z. The density is chosen so
  // that LAMMPS' sphere mass 4/3 pi r^3 rho equals dpm's mass (dpm: spheres in
  // 2-D too); the input script re-sets the mass explicitly anyway.
  f << "Atoms # sphere\n\n";
  for (long i = 0; i < n; ++i) {
    const double rr = hp.radius[i];
    const double rho = hp.mass[i] / (4.0 / 3.0 * M_PI * rr * rr * rr);
    f << (i + 1) << " 1 " << 2.0 * rr << " " << rho;
    for (int k = 0; k < 3; ++k) f << " " << (k < D ? hp.position[i * D + k] : 0.0);
    f << "\n";
  }
  f << "\nVelocities\n\n";
  for (long i = 0; i < n; ++i) {
    f << (i + 1);
    for (int k = 0; k < 3; ++k) f << " " << (k < D ? hp.velocity[i * D + k] : 0.0);
    if (R == 1) f << " 0 0 " << hp.angular_velocity[i];
    else
      for (int k = 0; k < 3; ++k) f << " " << hp.angular_velocity[i * 3 + k];
    f << "\n";
  }
}

// ---- machine / process -----------------------------------------------------
long rss_kib(const char* key) {  // VmRSS / VmHWM from /proc/self/status, KiB
  std::ifstream f("/proc/self/status");
  std::string line;
  const std::size_t kl = std::strlen(key);
  while (std::getline(f, line))
    if (line.compare(0, kl, key) == 0) return std::atol(line.c_str() + kl + 1);
  return -1;
}

std::string cpu_model() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("model name", 0) == 0) {
      auto p = line.find(':');
      return p == std::string::npos ? line : line.substr(p + 2);
    }
  return "unknown";
}

std::string loadavg() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

std::string json_escape(const std::string& s) {
  std::string r;
  for (char c : s) {
    if (c == '"' || c == '\\') r += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) r += c;
  }
  return r;
}

double kinetic_per_particle(dpm::Simulation& sim) {
  const dpm::Ledger l = sim.ledger();
  return (l.kinetic + l.rotational) / sim.particle_count();
}

// Settles the lattice bed; returns the snapshot.
dpm::HostParticles settle(const Options& o, double& settle_seconds, double& settle_time, double& ke_ratio) {
  const int cs = 100;  // DT = 1 ms
  const dpm::Scene scene = dpm::parse_scene_text(scene_text(o, kSettleRestitution, cs, 10.0), "bench-settle");
  dpm::HostParticles hp = lattice_bed(o);
  // (no check_initial_state: the pre-compressed lattice overlaps by design)
  const auto t0 = std::chrono::steady_clock::now();
  auto sim = dpm::make_simulation(scene, hp, "default");
  // reference: kinetic energy of a particle falling through one diameter
  const double e_ref = hp.mass[0] * 9.81 * kDiameter;
  double ke = 0.0;
  std::cout << "settling " << sim->particle_count() << " particles (e = " << kSettleRestitution
            << " while settling):" << std::flush;
  while (sim->time() < o.settle_max - 1e-12) {
    for (int k = 0; k < 10; ++k) sim->advance();  // 10 ms
    ke = kinetic_per_particle(*sim);
    std::cout << " " << std::lround(sim->time() * 1000) << "ms:" << ke / e_ref << std::flush;
    if (sim->time() > 0.05 - 1e-12 && ke < 1e-4 * e_ref) break;
  }
  std::cout << "\n";
  settle_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  settle_time = sim->time();
  ke_ratio = ke / e_ref;
  return sim->snapshot();
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  // a fixed mmap threshold: large blocks freed by the settling run go back to
  // the system, so that the RSS delta of the timed run is its own memory
  mallopt(M_MMAP_THRESHOLD, 64 << 10);
  // The OpenMP runtime reads OMP_PROC_BIND / OMP_PLACES when it is loaded,
  // before main(): without them the benchmark re-executes itself once with
  // OMP_PROC_BIND=spread, OMP_PLACES=threads (and OMP_NUM_THREADS) set. With
  // them already set it must not re-execute: the runtime has then pinned this
  // thread to one CPU, and the new image would inherit that one-CPU mask.
  if (!getenv("DPM_BENCH_REEXEC") && !getenv("OMP_PROC_BIND")) {
    if (o.threads > 0) setenv("OMP_NUM_THREADS", std::to_string(o.threads).c_str(), 1);
    setenv("OMP_PROC_BIND", "spread", 1);
    setenv("OMP_PLACES", "threads", 0);
    setenv("DPM_BENCH_REEXEC", "1", 1);
    execv("/proc/self/exe", argv);
    std::perror("bench_soft_sphere: re-exec failed");
  }
  if (o.threads > 0) setenv("OMP_NUM_THREADS", std::to_string(o.threads).c_str(), 1);
#if defined(KOKKOS_ENABLE_OPENMP)
  if (o.threads > 0) omp_set_num_threads(o.threads);
#endif
  int kargc = 1;
  Kokkos::initialize(kargc, argv);
  int code = 0;
  try {
    std::error_code ec;
    std::filesystem::create_directories(o.cache_dir, ec);
    if (auto parent = std::filesystem::path(o.json).parent_path(); !parent.empty())
      std::filesystem::create_directories(parent, ec);
    const std::string backend = dpm::backend_description("default");
    const int threads = dpm::backend_concurrency("default");
    const std::string load0 = loadavg();
    if (o.threads > 0 && threads != o.threads)
      std::cerr << "bench_soft_sphere: warning: asked for " << o.threads << " threads, Kokkos runs " << threads << "\n";
    std::cout << "machine: " << std::thread::hardware_concurrency() << " cores (" << cpu_model() << "), " << threads
              << " threads, Kokkos " << backend << ", OMP_PROC_BIND=" << getenv("OMP_PROC_BIND") << ", load average "
              << load0 << "\n";

    // 1. the settled bed (cached)
    dpm::HostParticles bed;
    double settle_seconds = 0, settle_time = 0, ke_ratio = -1;
    bool cached = o.use_cache && load_bed(o, bed);
    if (cached) {
      std::cout << "bed: " << bed.size() << " particles from " << cache_path(o) << "\n";
    } else {
      bed = settle(o, settle_seconds, settle_time, ke_ratio);
      std::cout << "bed: " << bed.size() << " particles settled for " << settle_time << " s simulated in "
                << settle_seconds << " s wall; kinetic energy " << ke_ratio << " m g d per particle\n";
      if (o.use_cache) save_bed(o, bed);
    }
    double top = 0;
    for (long i = 0; i < bed.size(); ++i) top = std::max(top, bed.position[i * o.dim + 1] + bed.radius[i]);
    std::cout << "bed height: " << top << " m\n";
    if (!o.write_lammps.empty()) {
      write_lammps(o.write_lammps, bed);
      std::cout << "wrote LAMMPS data file " << o.write_lammps << "\n";
    }

    // 2. the timed run: DT = cs * DT_contact; advance() * calls = substeps
    int cs = 1;
    for (int c = 100; c >= 1; --c)
      if (o.substeps % c == 0 && (o.warmup == 0 || o.warmup % c == 0)) {
        cs = c;
        break;
      }
    const dpm::Scene scene = dpm::parse_scene_text(scene_text(o, kRestitution, cs, 1e3), "bench-timed");
    const long rss0 = rss_kib("VmRSS:");
    auto sim = dpm::make_simulation(scene, bed, "default");
    for (long s = 0; s < o.warmup / cs; ++s) sim->advance();
    const dpm::Ledger l0 = sim->ledger();
    const auto stages0 = sim->stages();
    const long sub0 = sim->substeps_done();
    const auto t0 = std::chrono::steady_clock::now();
    for (long s = 0; s < o.substeps / cs; ++s) sim->advance();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const long done = sim->substeps_done() - sub0;
    const long rss1 = rss_kib("VmRSS:");
    dpm::Ledger l1;
    bool valid = true;
    std::string error;
    try {
      l1 = sim->ledger();
    } catch (const dpm::NumericalError& e) {
      valid = false;
      error = e.what();
    }
    const long n = sim->particle_count();
    const double rate = static_cast<double>(n) * done / wall;
    const double bpp = static_cast<double>(sim->bytes()) / n;
    const double rss_bpp = (rss1 - rss0) * 1024.0 / n;
    const long rebuilds = valid ? l1.list_rebuilds - l0.list_rebuilds : -1;

    std::cout.precision(4);
    std::cout << "particles: " << n << " (" << o.dim << "-D), contact sub-steps timed: " << done
              << " (DT_contact = " << scene.time.contact_dt() << " s, " << cs << " per advance), warm-up " << o.warmup
              << "\n";
    std::cout << "wall time: " << wall << " s\n";
    std::cout << "particle-substeps/s: " << rate << "\n";
    std::cout << "bytes/particle: " << bpp << " (Simulation::bytes), RSS delta " << rss_bpp << "\n";
    std::cout << "list rebuilds (timed part): " << rebuilds << "\n";
    if (valid)
      std::cout << "contacts: " << l1.pair_contacts << " pair, " << l1.wall_contacts << " wall; max overlap "
                << 100.0 * l1.max_overlap << " % of d\n";
    std::ostringstream st;
    st.precision(4);
    std::cout << "stages (timed part):";
    bool first = true;
    for (const auto& [name, s1] : sim->stages()) {
      auto it = stages0.find(name);
      const double sec = s1.seconds - (it == stages0.end() ? 0.0 : it->second.seconds);
      const long calls = s1.calls - (it == stages0.end() ? 0 : it->second.calls);
      if (calls == 0) continue;
      std::cout << " " << name << " " << sec << " s (" << 100.0 * sec / wall << " %, " << calls << " calls)";
      st << (first ? "" : ", ") << "\"" << name << "\": " << sec;
      first = false;
    }
    std::cout << "\n";
    if (!valid) {
      std::cerr << "bench_soft_sphere: the timed run became invalid: " << error << "\n";
      code = 3;
    }

    std::ofstream js(o.json, std::ios::app);
    if (js) {
      js.precision(6);
      js << "{\"bench\": \"soft_sphere\", \"dim\": " << o.dim << ", \"label\": \"" << json_escape(o.label)
         << "\", \"cores\": " << std::thread::hardware_concurrency() << ", \"cpu\": \"" << json_escape(cpu_model())
         << "\", \"threads\": " << threads << ", \"backend\": \"" << backend << "\", \"load_average\": \"" << load0
         << "\", \"particles\": " << n << ", \"substeps\": " << done << ", \"dt_contact\": " << scene.time.contact_dt()
         << ", \"wall_s\": " << wall << ", \"particle_substeps_per_s\": " << rate << ", \"bytes_per_particle\": " << bpp
         << ", \"rss_delta_bytes_per_particle\": " << rss_bpp << ", \"list_rebuilds\": " << rebuilds
         << ", \"bed_cached\": " << (cached ? "true" : "false") << ", \"valid\": " << (valid ? "true" : "false")
         << ", \"stages_s\": {" << st.str() << "}, \"time\": "
         << std::chrono::duration_cast<std::chrono::seconds>(std::chrono::system_clock::now().time_since_epoch())
                .count()
         << "}\n";
    } else {
      std::cerr << "bench_soft_sphere: cannot append to " << o.json << "\n";
    }
  } catch (const dpm::SceneError& e) {
    std::cerr << "bench_soft_sphere: " << e.what() << "\n";
    code = 2;
  } catch (const dpm::NumericalError& e) {
    std::cerr << "bench_soft_sphere: " << e.what() << "\n";
    code = 3;
  }
  Kokkos::finalize();
  return code;
}
