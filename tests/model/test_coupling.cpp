// Particle-gas coupling (thesis ch. 2 §6, ch. 3 §6): the void
// fraction deposit against a brute-force sum over all particles and cells
// and against the particles' total area or volume; a hexagonal packing of
// discs maps to the close packing of spheres through eq 3.8; the reaction
// the gas receives equals the drag the particles receive (Newton's third law
// on the discrete grids, walls included); a single particle reaches the
// terminal velocity of the drag law in still gas and the law's slip velocity
// in a rising gas; coupled scenes give the same bits on 1 and 2 threads and
// on Serial with both particle models; a stage that is off is never run.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/gas/gas_solver.hpp"
#include "core/placement/particles.hpp"
#include "core/scene/scene.hpp"
#include "core/steppers/coupling_stage.hpp"
#include "core/steppers/particle_transfer.hpp"
#include "core/steppers/simulation.hpp"
#include "kernels/laws/drag.hpp"
#include "kernels/laws/void_fraction.hpp"
#include "tests/support/determinism.hpp"
#include "tests/support/helpers.hpp"
#include "tests/support/made_up_gas.hpp"

using namespace dpm;
using Space = Kokkos::DefaultExecutionSpace;

namespace {

struct Disc {
  double x, y, z, r;
};

template <int D>
ParticleViews<Space, D> views_of(const std::vector<Disc>& ds, double density = 2500.0) {
  ParticleViews<Space, D> p;
  p.allocate(static_cast<long>(ds.size()));
  auto x = Kokkos::create_mirror_view(p.x);
  auto r = Kokkos::create_mirror_view(p.radius);
  auto m = Kokkos::create_mirror_view(p.mass);
  for (size_t i = 0; i < ds.size(); ++i) {
    x(i, 0) = ds[i].x;
    x(i, 1) = ds[i].y;
    if (D == 3) x(i, D - 1) = ds[i].z;
    r(i) = ds[i].r;
    m(i) = density * 4.0 / 3.0 * kPi * std::pow(ds[i].r, 3);
  }
  Kokkos::deep_copy(p.x, x);
  Kokkos::deep_copy(p.radius, r);
  Kokkos::deep_copy(p.mass, m);
  return p;
}

CouplingGrid grid_of(int nx, int ny, double w, double h, double depth, double) {
  CouplingGrid g;
  g.nx = nx;
  g.ny = ny;
  g.dx = w / nx;
  g.dy = h / ny;
  g.inv_dx = 1.0 / g.dx;
  g.inv_dy = 1.0 / g.dy;
  g.depth = depth;
  return g;
}

// bin_and_deposit on the default space; returns the solid per cell
template <int D>
std::vector<double> deposit(const std::vector<Disc>& ds, const CouplingGrid& g, std::vector<double>* eps = nullptr,
                            double floor = 0.0, int* clipped = nullptr) {
  auto p = views_of<D>(ds);
  GasFields<Space> f;
  f.allocate(g);
  CellList<Space> cl;
  const long clip = bin_and_deposit<Space, D>(p, g, floor, f, cl);
  auto hs = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), f.solid);
  auto he = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), f.eps);
  if (eps) eps->assign(he.data(), he.data() + g.cells());
  if (clipped) *clipped = static_cast<int>(clip);
  return std::vector<double>(hs.data(), hs.data() + g.cells());
}

std::vector<Disc> random_discs(int n, double w, double h, double rmin, double rmax, unsigned seed, double depth = 0) {
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Disc> ds;
  for (int i = 0; i < n; ++i) {
    const double r = rmin + (rmax - rmin) * u(gen);
    ds.push_back(
        {r + (w - 2 * r) * u(gen), r + (h - 2 * r) * u(gen), depth > 0 ? r + (depth - 2 * r) * u(gen) : 0.0, r});
  }
  return ds;
}

}  // namespace

TEST_CASE("void fraction: the gather over gas cells equals the sum over all particles and cells", "[coupling]") {
  // particles smaller than, as large as, and larger than the 5 x 4 mm cells
  const double W = 0.06, H = 0.048;
  for (const auto& [rmin, rmax] : std::vector<std::pair<double, double>>{{2e-4, 8e-4}, {1e-3, 2.6e-3}, {3e-3, 7e-3}}) {
    for (int D : {2, 3}) {
      const double depth = D == 3 ? 0.02 : 0.0;
      const auto ds = random_discs(300, W, H, rmin, rmax, 7 + D, depth);
      const CouplingGrid g = grid_of(12, 12, W, H, depth, rmax);
      std::vector<double> eps;
      const auto solid = D == 2 ? deposit<2>(ds, g, &eps) : deposit<3>(ds, g, &eps);
      double total = 0.0, particles = 0.0, worst = 0.0;
      for (int j = 1; j <= g.ny; ++j)
        for (int i = 1; i <= g.nx; ++i) {
          const double x0 = (i - 1) * g.dx, x1 = i * g.dx, y0 = (j - 1) * g.dy, y1 = j * g.dy;
          double brute = 0.0;
          for (const Disc& d : ds)
            brute += D == 2 ? disc_rectangle_area(d.r, d.x, d.y, x0, x1, y0, y1)
                            : sphere_cell_volume(d.r, d.x, d.y, x0, x1, y0, y1);
          const double s = solid[g.cell(i, j)];
          worst = std::max(worst, std::fabs(s - brute) / (g.dx * g.dy * (D == 2 ? 1.0 : depth)));
          total += s;
          // eps of the cell from its own definition (eq 3.8 in 2-D)
          const double frac = s / (g.dx * g.dy * (D == 2 ? 1.0 : depth));
          const double e = std::max(0.0, D == 2 ? 1.0 - 2.0 / std::sqrt(kPi * std::sqrt(3.0)) * std::pow(frac, 1.5)
                                                : 1.0 - frac);  // floor 0 (the random discs overlap each other)
          CHECK(eps[g.cell(i, j)] == Approx(e).epsilon(1e-13));
        }
      for (const Disc& d : ds) particles += D == 2 ? kPi * d.r * d.r : 4.0 / 3.0 * kPi * d.r * d.r * d.r;
      INFO("D = " << D << ", radii " << rmin << " - " << rmax);
      CHECK(worst < 1e-13);
      // the deposited solid is the particles' area (2-D) or volume (3-D) to round-off
      CHECK(std::fabs(total - particles) / particles < 1e-12);
    }
  }
}

TEST_CASE("void fraction: a hexagonal packing of discs maps to the close packing of spheres (eq 3.8)", "[coupling]") {
  // touching discs on a triangular lattice cover pi / (2 sqrt 3) of the plane;
  // cells of 6 x 4 lattice periods (a x a sqrt 3 / 2 rows) hold whole periods
  const double r = 5e-4, a = 2.0 * r, row = a * std::sqrt(3.0) / 2.0;
  const int px = 6, py = 4, nx = 5, ny = 5;
  const double W = nx * px * a, H = ny * py * 2.0 * row;
  std::vector<Disc> ds;
  for (int j = 0; j < ny * py * 2; ++j)
    for (int i = 0; i < nx * px; ++i) ds.push_back({(i + 0.25 + 0.5 * (j % 2)) * a, (j + 0.5) * row, 0.0, r});
  const CouplingGrid g = grid_of(nx, ny, W, H, 0.0, r);
  std::vector<double> eps;
  deposit<2>(ds, g, &eps);
  // interior cells: the cell boundaries cut discs, but each cell holds the
  // same lattice pattern (periodic shifts), so every interior cell has the
  // packing fraction of the lattice, to round-off
  const double fcc = 1.0 - kPi / (3.0 * std::sqrt(2.0));
  for (int j = 2; j < ny; ++j)
    for (int i = 2; i < nx; ++i) CHECK(eps[g.cell(i, j)] == Approx(fcc).epsilon(1e-12));
}

TEST_CASE("void fraction: a floor clips and counts the cells below it", "[coupling]") {
  // discs of 4 mm packed in 5 mm cells: a solid fraction of 0.5 per disc
  std::vector<Disc> ds;
  for (int i = 0; i < 4; ++i) ds.push_back({(i + 0.5) * 5e-3, 2.5e-3, 0.0, 2e-3});
  const CouplingGrid g = grid_of(4, 2, 0.02, 0.01, 0.0, 2e-3);
  std::vector<double> eps;
  int clipped = -1;
  deposit<2>(ds, g, &eps, 0.7, &clipped);
  CHECK(clipped == 4);
  for (int i = 1; i <= 4; ++i) {
    CHECK(eps[g.cell(i, 1)] == 0.7);
    CHECK(eps[g.cell(i, 2)] == 1.0);
  }
}

TEST_CASE("void fraction: repeated deposits with one cell list and one set of fields equal fresh ones", "[coupling]") {
  // bin_and_deposit leaves its counters and sums at 0 for the next step;
  // the cell list is the brute-force binning (cell of the centre, ascending)
  const double W = 0.06, H = 0.048;
  for (int D : {2, 3}) {
    const double depth = D == 3 ? 0.02 : 0.0;
    const CouplingGrid g = grid_of(12, 12, W, H, depth, 2.6e-3);
    GasFields<Space> f;
    f.allocate(g);
    CellList<Space> cl;
    for (unsigned round = 0; round < 3; ++round) {
      const auto ds = random_discs(400, W, H, 4e-4, 2.6e-3, 100 + round, depth);
      auto p = views_of<2>(ds);
      auto p3 = views_of<3>(ds);
      if (D == 2) bin_and_deposit<Space, 2>(p, g, 0.0, f, cl);
      else bin_and_deposit<Space, 3>(p3, g, 0.0, f, cl);
      auto got = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), f.solid);
      const auto fresh = D == 2 ? deposit<2>(ds, g) : deposit<3>(ds, g);
      for (int c = 0; c < g.cells(); ++c) CHECK(got(c) == fresh[c]);
      auto start = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), cl.cell_start);
      auto sorted = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), cl.sorted);
      std::vector<std::vector<int>> want(g.cells());
      for (size_t i = 0; i < ds.size(); ++i)
        want[g.cell(g.cell_i(ds[i].x), g.cell_j(ds[i].y))].push_back(static_cast<int>(i));
      for (int c = 0; c < g.cells(); ++c) {
        const std::vector<int> have(&sorted(start(c)), &sorted(start(c)) + (start(c + 1) - start(c)));
        INFO("D = " << D << ", round " << round << ", cell " << c);
        CHECK(have == want[c]);
      }
    }
  }
}

// ---- scenes --------------------------------------------------------------

namespace {

// A coupled 2-D scene: `gas` is the [gas] body after `cells`.
std::string coupled_scene(const std::string& name, const std::string& model, double width, double height,
                          const std::string& cells, const std::string& gas, const std::string& species, double duration,
                          const std::string& extra = "", double depth = 0.0) {
  std::ostringstream o;
  o << "[scene]\nname = \"" << name << "\"\ndimension = " << (depth > 0 ? 3 : 2) << "\nduration = " << duration << "\n"
    << "[domain]\nwidth = " << width << "\nheight = " << height << "\n"
    << (depth > 0 ? "depth = " + std::to_string(depth) + "\n" : std::string())
    << "[time]\ndt = 1.0e-4\noutput_interval = " << duration / 4 << "\nintegrator = \"euler\"\n"
    << "[particles]\nmodel = \"" << model << "\"\n"
    << species << "[collisions]\nrestitution = 0.9\nfriction = 0.3\n"
    << "[soft_sphere]\nnormal_stiffness = 1000.0\n"
    << "[gas]\ncells = " << cells << "\n"
    << gas << extra;
  return o.str();
}

std::string one_particle(double diameter, double density, double x, double y) {
  std::ostringstream o;
  o.precision(17);
  o << "[[particles.species]]\nname = \"p\"\ndensity = " << density << "\ndiameter = " << diameter
    << "\ncount = 1\nplacement = { kind = \"lattice\", region = [" << x - diameter << ", " << x + diameter << ", "
    << y - diameter << ", " << y + diameter << "] }\n";
  return o.str();
}

// Area weights on the gas grids, written out here from eqs 2.71-2.72 (the
// test's own interpolation of the solver's fields to a point).
double bilinear(double s, double origin, double h, int lo, int hi, const std::function<double(int)>& q) {
  double t = (s - origin) / h;
  if (t <= lo) return q(lo);
  if (t >= hi) return q(hi);
  const int k = static_cast<int>(std::floor(t));
  const double f = t - k;
  return (1 - f) * q(k) + f * q(k + 1);
}
double at(const GasSolver& g, double x, double y, int which) {  // 0: eps, 1: rho, 2: u, 3: v
  const double dx = g.dx(), dy = g.dy();
  const int nx = g.nx(), ny = g.ny();
  auto cell = [&](auto&& f) {
    return bilinear(y, -0.5 * dy, dy, 1, ny,
                    [&](int j) { return bilinear(x, -0.5 * dx, dx, 1, nx, [&](int i) { return f(i, j); }); });
  };
  if (which == 0) return cell([&](int i, int j) { return g.void_fraction_at(i, j); });
  if (which == 1) return cell([&](int i, int j) { return g.density(i, j); });
  if (which == 2)
    return bilinear(y, -0.5 * dy, dy, 1, ny,
                    [&](int j) { return bilinear(x, 0.0, dx, 1, nx - 1, [&](int i) { return g.u(i, j); }); });
  return bilinear(y, 0.0, dy, 1, ny - 1,
                  [&](int j) { return bilinear(x, -0.5 * dx, dx, 1, nx, [&](int i) { return g.v(i, j); }); });
}

// The slip |u - v| at which the drag of eq 2.66 carries the particle's
// weight less its buoyancy: (rho_p - rho_g) g = beta/(1-eps) slip (bisection).
double terminal_slip(double d, double rho_p, double rho_g, double eps, double mu, double g, bool riser = false) {
  double lo = 0.0, hi = 100.0;
  for (int it = 0; it < 200; ++it) {
    const double s = 0.5 * (lo + hi);
    const double k = riser ? riser_drag_factor(eps, s, d, rho_g, mu) : ergun_wen_yu_drag_factor(eps, s, d, rho_g, mu);
    if (k * s > (rho_p - rho_g) * g) hi = s;
    else lo = s;
  }
  return 0.5 * (lo + hi);
}

// A scene with one particle run for `steps` steps: its velocity and the
// gas's void fraction, density and vertical velocity at its centre.
struct LoneParticle {
  double vx, vy, eps, rho, gas_v;
};
LoneParticle run_lone_particle(const std::string& text, const std::string& label, int steps) {
  const Scene s = parse_scene_text(text, label);
  auto sim = make_simulation(s, place_particles(s));
  for (int k = 0; k < steps; ++k) sim->advance();
  const HostParticles hp = sim->snapshot();
  const double x = hp.position[0], y = hp.position[1];
  const GasSolver& gas = *sim->gas();
  return {hp.velocity[0], hp.velocity[1], at(gas, x, y, 0), at(gas, x, y, 1), at(gas, x, y, 3)};
}

// The force of the particles on the gas in the last step, per unit depth:
// the gas feels -B (u - ubar) per volume on each face (the implicit and the
// explicit part of the reaction, spread_reaction), summed over the faces.
std::array<double, 2> face_force(const GasCoupling<Space, 2>& c) {
  const GasSolver& gas = c.solver();
  const CouplingGrid& g = c.grid();
  auto bu = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), c.fields().bu);
  auto su = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), c.fields().su);
  auto bv = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), c.fields().bv);
  auto sv = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), c.fields().sv);
  double gx = 0.0, gy = 0.0;
  for (int j = 1; j <= g.ny; ++j)
    for (int i = 0; i <= g.nx; ++i) gx += (su(g.uface(i, j)) - bu(g.uface(i, j)) * gas.u(i, j)) * g.dx * g.dy;
  for (int j = 0; j <= g.ny; ++j)
    for (int i = 1; i <= g.nx; ++i) gy += (sv(g.vface(i, j)) - bv(g.vface(i, j)) * gas.v(i, j)) * g.dx * g.dy;
  return {gx, gy};
}

}  // namespace

TEST_CASE("coupling: the reaction on the gas faces equals the drag on the particles (Newton's third law)",
          "[coupling]") {
  // a random bed of discs, touching the walls and the distributor, with
  // random velocities in a gas that flows; the pressure term off, so that
  // the particles' force is the drag alone
  const std::string text =
      coupled_scene("third_law", "soft-sphere", 0.05, 0.08, "[10, 16]",
                    "boundaries = [ { side = \"bottom\", kind = \"influx\", velocity = 0.6 }, { side = \"top\", kind = "
                    "\"pressure\" } ]\n",
                    "[[particles.species]]\nname = \"p\"\ndensity = 2500.0\ndiameter = 1.5e-3\n"
                    "size_distribution = { kind = \"lognormal\", geometric_std = 3e-4 }\n"
                    "count = 400\nplacement = { kind = \"random\", region = [0.0, 0.05, 0.0, 0.04] }\n"
                    "initial_velocity = [0.1, -0.2]\n",
                    0.01, "[effects]\npressure_gradient = false\n");
  const Scene s = parse_scene_text(text, "third_law.toml");
  const HostParticles hp = place_particles(s);
  ParticleViews<Space, 2> p;
  upload_particles<Space, 2>(hp, p);
  GasCoupling<Space, 2> c(s, p, true);
  auto timed = [](const char*, auto&& f) { f(); };
  for (int step = 0; step < 3; ++step) {  // a few steps, so that the gas moves and the faces differ
    c.step(p, timed);
    gas_kick<Space, 2>(p, c.force(), s.time.dt, 9.81, c.gas_work());
  }
  c.step(p, timed);  // the force and the face inputs of one and the same step
  auto F = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), c.force());
  // the force on the gas, minus the particles' drag over their virtual depth
  const auto [gx, gy] = face_force(c);
  double px = 0.0, py = 0.0, scale = 0.0;
  for (long a = 0; a < p.size(); ++a) {
    const double depth = virtual_depth(2.0 * hp.radius[a]);
    px += F(a, 0) / depth;
    py += F(a, 1) / depth;
    scale += (std::fabs(F(a, 0)) + std::fabs(F(a, 1))) / depth;
  }
  INFO("gas " << gx << ", " << gy << "; particles " << px << ", " << py);
  REQUIRE(scale > 0.0);
  CHECK(std::fabs(gx + px) < 1e-12 * scale);
  CHECK(std::fabs(gy + py) < 1e-12 * scale);
}

TEST_CASE("coupling: the block scatter of the reaction gives the face gather's bits and the brute-force sums",
          "[coupling]") {
  // discs of 0.4 to 1.6 cell widths (some larger than a cell), some touching
  // the walls and some pressed beyond them, with random velocities, in a
  // made-up gas
  const CouplingGrid g = grid_of(7, 9, 0.07, 0.09, 0.0, 0.0);
  std::vector<Disc> ds = random_discs(900, 0.07, 0.09, 0.002, 0.008, 11);
  for (int k = 0; k < 40; ++k) ds[k].x = k % 2 ? 0.07 - 0.5 * ds[k].r : 0.5 * ds[k].r;
  for (int k = 40; k < 60; ++k) {  // centres pressed beyond a wall, the distributor or the top
    if (k % 4 == 0) ds[k].x = -0.2 * ds[k].r;
    if (k % 4 == 1) ds[k].x = 0.07 + 0.2 * ds[k].r;
    if (k % 4 == 2) ds[k].y = -0.2 * ds[k].r;
    if (k % 4 == 3) ds[k].y = 0.09 + 0.2 * ds[k].r;
  }
  auto p = views_of<2>(ds);
  {
    auto v = Kokkos::create_mirror_view(p.v);
    for (size_t i = 0; i < ds.size(); ++i) v(i, 0) = 0.3 * std::sin(1.3 * i), v(i, 1) = 0.5 * std::cos(0.7 * i);
    Kokkos::deep_copy(p.v, v);
  }
  GasFields<Space> f;
  f.allocate(g);
  test::made_up_gas(f);
  CellList<Space> cl;
  bin_and_deposit<Space, 2>(p, g, 0.05, f, cl);
  FaceWeights<Space> fw;
  fw.allocate(p.size());
  Kokkos::View<double*, Space::memory_space> K("K", p.size());
  drag_coefficients<Space, 2>(p, cl, g, GasLaws{}, f, K, fw);
  auto faces = [&](auto run) {
    for (const auto& v : {f.bu, f.su, f.bv, f.sv})
      test::fill_wave(v, 7.0, 1.0);  // stale values each pass must overwrite
    run();
    std::vector<double> out;
    for (const auto& v : {f.bu, f.su, f.bv, f.sv}) {
      auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
      out.insert(out.end(), h.data(), h.data() + h.extent(0));
    }
    return out;
  };
  const std::vector<double> by_faces = faces([&] { spread_reaction_faces<Space>(cl, g, fw, f); });
  const std::vector<double> by_rows = faces([&] { spread_reaction_blocks<Space>(cl, g, fw, f); });
  REQUIRE(by_rows == by_faces);  // bitwise
  // brute force: every particle's weights on every inner face, from its
  // position (grid_weights), K_a / V_a and v_a, in double
  auto hx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.x);
  auto hv = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.v);
  auto hr = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.radius);
  auto hK = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), K);
  std::vector<double> bu(g.ufaces()), su(g.ufaces()), bv(g.vfaces()), sv(g.vfaces());
  double total = 0.0;
  for (long a = 0; a < p.size(); ++a) {
    const double kv = hK(a) / reaction_volume(g, hr(a));
    total += kv;
    const GridWeights wu = g.u_weights(hx(a, 0), hx(a, 1)), wv = g.v_weights(hx(a, 0), hx(a, 1));
    for (int da = 0; da < 2; ++da)
      for (int db = 0; db < 2; ++db) {
        bu[g.uface(wu.i + da, wu.j + db)] += wu.w[da][db] * kv;
        su[g.uface(wu.i + da, wu.j + db)] += wu.w[da][db] * kv * hv(a, 0);
        bv[g.vface(wv.i + da, wv.j + db)] += wv.w[da][db] * kv;
        sv[g.vface(wv.i + da, wv.j + db)] += wv.w[da][db] * kv * hv(a, 1);
      }
  }
  const size_t nu = g.ufaces(), nv = g.vfaces();
  double sum_u = 0.0, sum_v = 0.0;
  for (int j = 1; j <= g.ny; ++j)
    for (int i = 0; i <= g.nx; ++i) {
      const int c = g.uface(i, j);
      CHECK(by_rows[c] == Approx(bu[c]).epsilon(1e-12).margin(1e-9 * total));
      CHECK(by_rows[nu + c] == Approx(su[c]).epsilon(1e-12).margin(1e-9 * total));
      sum_u += by_rows[c];
    }
  for (int j = 0; j <= g.ny; ++j)
    for (int i = 1; i <= g.nx; ++i) {
      const int c = g.vface(i, j);
      CHECK(by_rows[2 * nu + c] == Approx(bv[c]).epsilon(1e-12).margin(1e-9 * total));
      CHECK(by_rows[2 * nu + nv + c] == Approx(sv[c]).epsilon(1e-12).margin(1e-9 * total));
      sum_v += by_rows[2 * nu + c];
    }
  // every particle's weights sum to 1 on each grid
  CHECK(sum_u == Approx(total).epsilon(1e-12));
  CHECK(sum_v == Approx(total).epsilon(1e-12));
}

TEST_CASE("coupling: a single particle reaches the terminal velocity of the drag law", "[coupling]") {
  const double d = 1e-4, rho_p = 2500.0, mu = 1.8e-5, g = 9.81;
  for (const bool riser : {false, true}) {
    DYNAMIC_SECTION("in still gas (one-way coupling: the gas stays at rest), drag "
                    << (riser ? "eq 7.2" : "Ergun/Wen-Yu")) {
      const std::string law = riser ? "drag = \"richardson-zaki\"\n" : "";
      const std::string text =
          coupled_scene("still", "hard-sphere", 0.02, 0.3, "[4, 30]",
                        law + "coupling = \"one-way\"\nboundaries = [ { side = \"top\", kind = \"pressure\" } ]\n",
                        one_particle(d, rho_p, 0.0101, 0.28), 0.4);
      const LoneParticle p = run_lone_particle(text, "still.toml", 4000);
      const double vt = terminal_slip(d, rho_p, p.rho, p.eps, mu, g, riser);
      INFO("v = " << p.vy << " m/s, terminal " << -vt << " m/s at eps " << p.eps << ", gas v " << p.gas_v);
      CHECK(std::fabs(p.gas_v) < 1e-4 * vt);  // still gas
      CHECK(p.vy == Approx(-vt).epsilon(0.01));
      CHECK(std::fabs(p.vx) < 1e-6 * vt);
    }
  }
  SECTION("in a rising gas (two-way coupling): the slip velocity") {
    const std::string text =
        coupled_scene("rising", "hard-sphere", 0.02, 0.15, "[4, 15]",
                      "boundaries = [ { side = \"bottom\", kind = \"influx\", velocity = 0.8, void_fraction = 1.0 }, "
                      "{ side = \"top\", kind = \"pressure\" }, { side = \"left\", kind = \"free-slip\" }, "
                      "{ side = \"right\", kind = \"free-slip\" } ]\n",
                      one_particle(d, rho_p, 0.0101, 0.02), 0.3);
    const LoneParticle p = run_lone_particle(text, "rising.toml", 3000);
    const double slip = p.gas_v - p.vy;
    const double vt = terminal_slip(d, rho_p, p.rho, p.eps, mu, g);
    INFO("particle v " << p.vy << ", gas " << p.gas_v << ", slip " << slip << ", law " << vt);
    CHECK(p.vy > 0.0);  // carried up
    CHECK(slip == Approx(vt).epsilon(0.01));
  }
}

TEST_CASE("coupled scenes: same bits on 1 and 2 threads and on Serial, both particle models",
          "[coupling][determinism]") {
  for (const std::string model : {"hard-sphere", "soft-sphere"}) {
    const std::string name = model == "hard-sphere" ? "cpl_hs" : "cpl_ss";
    const std::string text =
        coupled_scene(name, model, 0.06, 0.12, "[12, 24]",
                      "boundaries = [ { side = \"bottom\", kind = \"influx\", x = [0.0, 0.025], velocity = 0.8 },\n"
                      "  { side = \"bottom\", kind = \"influx\", x = [0.025, 0.035], velocity = 4.0 },\n"
                      "  { side = \"bottom\", kind = \"influx\", x = [0.035, 0.06], velocity = 0.8 },\n"
                      "  { side = \"top\", kind = \"pressure\" } ]\n",
                      "[[particles.species]]\nname = \"glass\"\ndensity = 2500.0\ndiameter = 1.5e-3\n"
                      "count = 600\nplacement = { kind = \"lattice\", region = [0.0, 0.06, 0.0, 0.05] }\n",
                      0.02, "[[probes]]\nkind = \"pressure\"\nposition = [0.03, 0.02]\n");
    dpm::test::ScratchDir dir("cpl-det");
    const std::string h5 =
        dpm::test::check_determinism(dir, text, name,
                                     {"particles/position", "particles/velocity", "gas/pressure", "gas/void_fraction",
                                      "gas/u", "gas/v", "series/from_gas", "series/total", "series/p_probe1"});
    // the jet has lifted the particles: the gas did work on them
    const auto from_gas = dpm::test::read_doubles(h5, "series/from_gas");
    double last = std::nan("");
    for (double v : from_gas)
      if (!std::isnan(v)) last = v;
    CHECK(last > 0.0);
  }
}

TEST_CASE("coupled 3-D flat bed: same bits on 1 and 2 threads and on Serial, both particle models",
          "[coupling][determinism]") {
  // spheres on the 2-D gas grid (ch. 4 §6): the void fraction from sphere
  // caps and the product approximation over cells of the bed depth
  for (const std::string model : {"hard-sphere", "soft-sphere"}) {
    const std::string name = model == "hard-sphere" ? "cpl3_hs" : "cpl3_ss";
    const std::string text =
        coupled_scene(name, model, 0.04, 0.08, "[8, 16]",
                      "boundaries = [ { side = \"bottom\", kind = \"influx\", velocity = 1.2 }, { side = \"top\", kind "
                      "= \"pressure\" } ]\n",
                      "[[particles.species]]\nname = \"glass\"\ndensity = 2500.0\ndiameter = 2e-3\n"
                      "count = 500\nplacement = { kind = \"lattice\", region = [0.0, 0.04, 0.0, 0.05, 0.0, 0.011] }\n",
                      0.01, "", 0.011);
    dpm::test::ScratchDir dir("cpl3-det");
    const std::string h5 = dpm::test::check_determinism(dir, text, name,
                                                        {"particles/position", "particles/velocity", "gas/pressure",
                                                         "gas/void_fraction", "series/from_gas", "series/total"});
    // the void fraction holds the spheres' volume: Σ (1 - eps) V_cell = Σ V_p in the first snapshot
    const auto eps = dpm::test::read_doubles(h5, "gas/void_fraction");
    double solid = 0.0;
    for (int c = 0; c < 8 * 16; ++c) solid += (1.0 - eps[c]) * (0.04 / 8) * (0.08 / 16) * 0.011;
    const double spheres = 500 * kPi / 6.0 * 8e-9;
    CHECK(solid == Approx(spheres).epsilon(1e-12));
  }
}

TEST_CASE("lift effects: the Magnus force and the rotational-drag torque follow their laws", "[coupling][lift]") {
  // a spinning 2 mm particle held in a uniform rising gas (free-slip walls),
  // drag and pressure force off so that the gas force is the lift alone
  const std::string text =
      coupled_scene("lift", "hard-sphere", 0.03, 0.06, "[6, 12]",
                    "boundaries = [ { side = \"bottom\", kind = \"influx\", velocity = 1.0, void_fraction = 1.0 }, "
                    "{ side = \"top\", kind = \"pressure\" }, { side = \"left\", kind = \"free-slip\" }, "
                    "{ side = \"right\", kind = \"free-slip\" } ]\n",
                    one_particle(2e-3, 2500.0, 0.0151, 0.03), 0.01,
                    "[effects]\ndrag = false\npressure_gradient = false\nlift_magnus = true\nrotational_drag = "
                    "true\ngravity = false\n");
  const Scene s = parse_scene_text(text, "lift.toml");
  HostParticles hp = place_particles(s);
  hp.angular_velocity[0] = 300.0;  // 1/s, about z
  hp.velocity[0] = 0.05;
  ParticleViews<Space, 2> p;
  upload_particles<Space, 2>(hp, p);
  GasCoupling<Space, 2> c(s, p, true);
  auto timed = [](const char*, auto&& f) { f(); };
  for (int k = 0; k < 50; ++k) c.step(p, timed);  // the flow settles; the particle is not moved
  const GasSolver& gas = c.solver();
  const double x = hp.position[0], y = hp.position[1], d = 2e-3;
  const double rho = at(gas, x, y, 1);
  Vec<2> slip;
  slip[0] = at(gas, x, y, 2) - hp.velocity[0];
  slip[1] = at(gas, x, y, 3) - hp.velocity[1];
  Spin<2> w;
  w[0] = 300.0;  // the vorticity of the uniform flow is ~0: relative spin = spin (checked below)
  const Vec<2> F = magnus_lift_force<2>(slip, w, d, rho, 1.8e-5);
  auto f = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), c.force());
  INFO("slip " << slip[0] << ", " << slip[1] << "; force " << f(0, 0) << ", " << f(0, 1) << "; law " << F[0] << ", "
               << F[1]);
  REQUIRE(slip[1] > 0.9);
  // V x w with V ~ (0, 1), w along z: the force points along +x
  CHECK(f(0, 0) > 0.0);
  CHECK(f(0, 0) == Approx(F[0]).epsilon(1e-3));
  CHECK(f(0, 1) == Approx(F[1]).margin(1e-3 * std::fabs(F[0])));
  // the torque: one kick of DT changes the spin by T / I DT
  const Spin<2> T = rotational_drag_torque(w, d, rho, 1.8e-5);
  const double I = 0.4 * hp.mass[0] * 1e-6;
  gas_kick<Space, 2>(p, c.force(), s.time.dt, 0.0, c.gas_work(), c.torque());
  auto wp = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.w);
  CHECK(T[0] < 0.0);  // it opposes the spin
  CHECK(wp(0, 0) - 300.0 == Approx(T[0] / I * s.time.dt).epsilon(1e-3));
}

TEST_CASE("riser forces (eq 7.1): the lift's reaction on the gas is the particles' lift of the step before",
          "[coupling][lift]") {
  // the bed of the third-law test with spins, the riser's equation of motion
  // (forces = "riser": no -V_p grad p) and both lift forces; the gas faces
  // then feel the drag of this step and minus the lift of the last one
  const std::string body =
      "[[particles.species]]\nname = \"p\"\ndensity = 2500.0\ndiameter = 1.5e-3\n"
      "size_distribution = { kind = \"lognormal\", geometric_std = 3e-4 }\n"
      "count = 400\nplacement = { kind = \"random\", region = [0.0, 0.05, 0.0, 0.04] }\n"
      "initial_velocity = [0.1, -0.2]\n";
  const std::string gas =
      "boundaries = [ { side = \"bottom\", kind = \"influx\", velocity = 0.6 }, { side = \"top\", kind = "
      "\"pressure\" } ]\n";
  for (const bool reaction : {true, false}) {
    INFO((reaction ? "forces = riser" : "forces = bubbling, pressure_gradient = false: no lift reaction"));
    const std::string effects = reaction ? "[effects]\nforces = \"riser\"\nlift_saffman = true\nlift_magnus = true\n"
                                         : "[effects]\npressure_gradient = false\nlift_saffman = true\nlift_magnus = "
                                           "true\n";
    const std::string text =
        coupled_scene("riser_third_law", "soft-sphere", 0.05, 0.08, "[10, 16]", gas, body, 0.01, effects);
    const Scene s = parse_scene_text(text, "riser_third_law.toml");
    CHECK(s.effects.pressure_gradient == false);
    CHECK(s.effects.lift_reaction == reaction);
    CHECK((s.effects.lift_shear == LiftShear::Thesis) == reaction);
    HostParticles hp = place_particles(s);
    for (long a = 0; a < hp.size(); ++a) hp.angular_velocity[a] = 200.0 * std::sin(1.0 + a);  // 1/s
    ParticleViews<Space, 2> p;
    upload_particles<Space, 2>(hp, p);
    GasCoupling<Space, 2> c(s, p, true);
    auto timed = [](const char*, auto&& f) { f(); };
    for (int step = 0; step < 3; ++step) {
      c.step(p, timed);
      gas_kick<Space, 2>(p, c.force(), s.time.dt, 9.81, c.gas_work());
    }
    // the lift of the last step, whose reaction the faces hold in this one
    // (none without the reaction)
    std::vector<double> before;
    if (reaction) {
      auto l = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), c.lift());
      before.assign(l.data(), l.data() + 2 * p.size());
    }
    c.step(p, timed);
    auto F = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), c.force());
    // the drag alone: the gas force less this step's lift, from the kernel on
    // the same state into a zeroed force
    Kokkos::View<double* [2], Space::memory_space> lift_now("lift_now", p.size());
    Kokkos::View<double* [1], Space::memory_space> no_torque;
    LiftLaws laws;
    laws.saffman = laws.magnus = true;
    laws.thesis_shear = reaction;
    gas_lift<Space, 2>(p, c.grid(), laws, c.fields(), lift_now, no_torque);
    auto L = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), lift_now);
    const auto [gx, gy] = face_force(c);
    double px = 0.0, py = 0.0, scale = 0.0, lift_scale = 0.0;
    for (long a = 0; a < p.size(); ++a) {
      const double depth = virtual_depth(2.0 * hp.radius[a]);
      const double lx = reaction ? before[2 * a] : 0.0, ly = reaction ? before[2 * a + 1] : 0.0;
      px += (F(a, 0) - L(a, 0) + lx) / depth;
      py += (F(a, 1) - L(a, 1) + ly) / depth;
      scale += (std::fabs(F(a, 0)) + std::fabs(F(a, 1))) / depth;
      lift_scale += (std::fabs(lx) + std::fabs(ly)) / depth;
    }
    INFO("gas " << gx << ", " << gy << "; particles " << px << ", " << py << "; lift " << lift_scale);
    REQUIRE(scale > 0.0);
    if (reaction) REQUIRE(lift_scale > 1e-6 * scale);  // the lift is there and its reaction matters
    CHECK(std::fabs(gx + px) < 1e-12 * scale);
    CHECK(std::fabs(gy + py) < 1e-12 * scale);
  }
}

TEST_CASE("riser forces: eq 7.5's shear rate chi = du_y/dx on one particle in a linear shear flow",
          "[coupling][lift]") {
  // hand-made fields: v = a x on every v face (ghosts too), u = 0, rho and
  // eps uniform; a particle at rest off the grid lines
  const CouplingGrid g = grid_of(8, 8, 0.04, 0.04, 0.0, 0.0);
  GasFields<Space> f;
  f.allocate(g);
  const double a = 120.0, rho = 1.2, mu = 1.8e-5, xp = 0.0213, yp = 0.0187, d = 5e-4;
  auto hv = Kokkos::create_mirror_view(f.v);
  auto hu = Kokkos::create_mirror_view(f.u);
  auto hr = Kokkos::create_mirror_view(f.rho);
  Kokkos::deep_copy(hu, 0.0);
  Kokkos::deep_copy(hr, rho);
  for (int j = 0; j <= g.ny; ++j)
    for (int i = 0; i <= g.nx + 1; ++i) hv(g.vface(i, j)) = a * (i - 0.5) * g.dx;
  Kokkos::deep_copy(f.v, hv);
  Kokkos::deep_copy(f.u, hu);
  Kokkos::deep_copy(f.rho, hr);
  auto p = views_of<2>({{xp, yp, 0.0, 0.5 * d}});
  Kokkos::View<double* [2], Space::memory_space> F("F", 1);
  Kokkos::View<double* [1], Space::memory_space> no_torque;
  LiftLaws laws;
  laws.saffman = true;
  laws.viscosity = mu;
  for (const bool thesis : {true, false}) {
    laws.thesis_shear = thesis;
    Kokkos::deep_copy(F, 0.0);
    gas_lift<Space, 2>(p, g, laws, f, F, no_torque);
    auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), F);
    // slip (0, a x_p): the gas at the particle; chi = a; the vorticity a too
    Vec<2> slip;
    slip[0] = 0.0;
    slip[1] = a * xp;
    Vec<1> w;
    w[0] = a;
    const Vec<2> want =
        thesis ? thesis_shear_lift_force<2>(slip, a, d, rho, mu) : saffman_lift_force<2>(slip, w, d, rho, mu);
    INFO((thesis ? "thesis" : "vorticity")
         << ": " << h(0, 0) << ", " << h(0, 1) << " against " << want[0] << ", " << want[1]);
    REQUIRE(want[0] > 0.0);
    CHECK(h(0, 0) == Approx(want[0]).epsilon(1e-12));
    CHECK(h(0, 1) == Approx(want[1]).margin(1e-12 * want[0]));
  }
  // a particle that leads the gas: eq 7.5 as printed keeps the push along +x
  {
    auto hx = Kokkos::create_mirror_view(p.v);
    hx(0, 0) = 0.0;
    hx(0, 1) = 2.0 * a * xp;
    Kokkos::deep_copy(p.v, hx);
    laws.thesis_shear = true;
    Kokkos::deep_copy(F, 0.0);
    gas_lift<Space, 2>(p, g, laws, f, F, no_torque);
    auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), F);
    CHECK(h(0, 0) > 0.0);
  }
}

TEST_CASE("coupling: a stage that is off is never run", "[coupling]") {
  const std::string species =
      "[[particles.species]]\nname = \"glass\"\ndensity = 2500.0\ndiameter = 2e-3\n"
      "count = 50\nplacement = { kind = \"lattice\", region = [0.0, 0.04, 0.0, 0.02] }\n";
  const std::string gas =
      "boundaries = [ { side = \"bottom\", kind = \"influx\", velocity = 0.5 }, { side = \"top\", kind = \"pressure\" "
      "} ]\n";
  for (const std::string model : {"hard-sphere", "soft-sphere"}) {
    const Scene wet = parse_scene_text(coupled_scene("wet", model, 0.04, 0.06, "[8, 12]", gas, species, 0.002), "w");
    auto sim = make_simulation(wet, place_particles(wet));
    for (int k = 0; k < 5; ++k) sim->advance();
    REQUIRE(sim->stages().count("gas"));
    CHECK(sim->stages().at("gas").calls == 5);
    CHECK(sim->stages().at("coupling").calls == 10);  // deposit + drag, forces with the kick in their pass ("euler")
    REQUIRE(sim->gas() != nullptr);
    CHECK(sim->stages().count("lift") == 0);  // no lift effect in the scene: never launched
    const Scene lifted = parse_scene_text(
        coupled_scene("wet", model, 0.04, 0.06, "[8, 12]", gas, species, 0.002, "[effects]\nlift_saffman = true\n"),
        "l");
    auto lsim = make_simulation(lifted, place_particles(lifted));
    for (int k = 0; k < 5; ++k) lsim->advance();
    REQUIRE(lsim->stages().count("lift") == 1);
    CHECK(lsim->stages().at("lift").calls == 5);
    CHECK(lsim->stages().at("coupling").calls == 15);  // the kick after the lift: a pass of its own
    // a dry scene builds no gas solver and runs no coupling stage
    const Scene dry = parse_scene_text(
        coupled_scene("dry", model, 0.04, 0.06, "[8, 12]", "enabled = false\n" + gas, species, 0.002), "d");
    auto drysim = make_simulation(dry, place_particles(dry));
    for (int k = 0; k < 5; ++k) drysim->advance();
    CHECK(drysim->gas() == nullptr);
    CHECK(drysim->stages().count("gas") == 0);
    CHECK(drysim->stages().count("coupling") == 0);
  }
}
