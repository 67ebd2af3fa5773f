// The hard-sphere stepper (thesis ch. 2 §2.3-2.4, core/steppers/hard_sphere_stepper.hpp)
// against independent values: analytic single-particle and three-body
// outcomes (Figs 2.2-2.4, 2.15), an O(N^2) event-driven reference written
// here (global earliest event over all pairs, every particle moved at every
// event: a different code path from the lazy, list-based processor), energy
// conservation, and the failure modes through the dpm binary.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "core/placement/particles.hpp"
#include "core/scene/scene.hpp"
#include "core/steppers/simulation.hpp"
#include "kernels/laws/hard_sphere.hpp"
#include "kernels/laws/hard_sphere_prediction.hpp"
#include "tests/support/determinism.hpp"
#include "tests/support/h5read.hpp"
#include "tests/support/helpers.hpp"
#include "tests/support/random_gas.hpp"

using namespace dpm;
using dpm::test::random_gas;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct HsScene {
  int dim = 2;
  double width = 0.1, height = 0.1, depth = 0.02;
  double duration = 0.1, dt = 1e-4;
  double density = 2700.0, diameter = 4e-3;
  long count = 1;
  std::string placement = "{ kind = \"lattice\", region = [0.0, 0.1, 0.0, 0.1] }";
  double e = 1.0, mu = 0.0, beta0 = 0.0;
  double e_wall = -1, mu_wall = -1, beta0_wall = -1;
  bool gravity = false;
  std::string integrator = "verlet";  // external forces: "euler" one impulse per DT, else two halves
  std::string extra;                  // appended TOML ([hard_sphere] ...)

  std::string toml() const {
    std::ostringstream o;
    o.precision(17);
    o << "[scene]\nname = \"hs\"\ndimension = " << dim << "\nduration = " << duration << "\n";
    o << "[domain]\nwidth = " << width << "\nheight = " << height << "\n";
    if (dim == 3) o << "depth = " << depth << "\n";
    o << "[time]\ndt = " << dt << "\nintegrator = \"" << integrator << "\"\n";
    o << "[particles]\nmodel = \"hard-sphere\"\n";
    o << "[[particles.species]]\nname = \"a\"\ndensity = " << density << "\ndiameter = " << diameter
      << "\ncount = " << count << "\nplacement = " << placement << "\n";
    o << "[collisions]\nrestitution = " << e << "\nfriction = " << mu << "\ntangential_restitution = " << beta0
      << "\nwall = { restitution = " << (e_wall < 0 ? e : e_wall) << ", friction = " << (mu_wall < 0 ? mu : mu_wall)
      << ", tangential_restitution = " << (beta0_wall < 0 ? beta0 : beta0_wall) << " }\n";
    o << "[effects]\ngravity = " << (gravity ? "true" : "false") << "\n";
    o << extra;
    return o.str();
  }
  Scene scene() const { return parse_scene_text(toml(), "hard-sphere test scene"); }
};

struct Body {
  double x[3], v[3], w[3];
};

HostParticles bodies(const Scene& s, const std::vector<Body>& list) {
  HostParticles hp;
  hp.dimension = s.dimension;
  const int D = s.dimension;
  const SpeciesSpec& sp = s.particles.species[0];
  for (size_t i = 0; i < list.size(); ++i) {
    const Body& b = list[i];
    for (int k = 0; k < D; ++k) hp.position.push_back(b.x[k]);
    for (int k = 0; k < D; ++k) hp.velocity.push_back(b.v[k]);
    if (D == 2) hp.angular_velocity.push_back(b.w[2]);
    else
      for (int k = 0; k < 3; ++k) hp.angular_velocity.push_back(b.w[k]);
    hp.radius.push_back(0.5 * sp.diameter);
    hp.mass.push_back(sp.density * kPi / 6.0 * std::pow(sp.diameter, 3));
    hp.species.push_back(0);
    hp.id.push_back(static_cast<int>(i));
  }
  check_initial_state(s, hp);
  return hp;
}

double kinetic(const HostParticles& p) {
  const int D = p.dimension, R = p.spin_dim();
  double e = 0;
  for (long i = 0; i < p.size(); ++i) {
    for (int k = 0; k < D; ++k) e += 0.5 * p.mass[i] * p.velocity[i * D + k] * p.velocity[i * D + k];
    const double I = 0.4 * p.mass[i] * p.radius[i] * p.radius[i];
    for (int k = 0; k < R; ++k) e += 0.5 * I * p.angular_velocity[i * R + k] * p.angular_velocity[i * R + k];
  }
  return e;
}

}  // namespace

// ---- single particle (Figs 2.2-2.4) -------------------------------------

TEST_CASE("hard sphere: without gravity a particle between floor and ceiling loses speed as e^k, exactly",
          "[hard-sphere][single]") {
  // Fig 2.2 without the gravity that the impulse scheme discretises: after k
  // wall collisions the speed is e^k u0 and the collision times follow
  // from the free flights (independent of the event machinery).
  HsScene d;
  d.e = 0.8;
  d.height = 0.02;
  d.duration = 0.2;
  d.dt = 1e-4;
  const Scene s = d.scene();
  const double R = 2e-3, u0 = 1.0, y0 = 0.01;
  auto sim = make_simulation(s, bodies(s, {{{0.05, y0, 0}, {0, -u0, 0}, {0, 0, 0}}}), "serial");
  // analytic: times of the wall hits and the speed after each
  std::vector<double> hit_t;
  double t = (y0 - R) / u0, u = u0;
  while (t < s.duration) {
    hit_t.push_back(t);
    u *= d.e;
    t += (0.02 - 2 * R) / u;
  }
  REQUIRE(hit_t.size() >= 5);
  const long steps = static_cast<long>(std::llround(s.duration / s.time.dt));
  for (long k = 0; k < steps; ++k) sim->advance();
  const Ledger l = sim->ledger();
  CHECK(l.wall_collisions == static_cast<long>(hit_t.size()));
  const HostParticles p = sim->snapshot();
  const double speed = std::abs(p.velocity[1]);
  CHECK(speed == Approx(u0 * std::pow(d.e, static_cast<double>(hit_t.size()))).epsilon(1e-12));
  // position at the end from the last hit: on the floor (even k) or the ceiling
  const double since = s.duration - hit_t.back();
  const bool up = hit_t.size() % 2 == 1;
  const double y_expect = up ? R + since * speed : 0.02 - R - since * speed;
  CHECK(p.position[1] == Approx(y_expect).margin(1e-12));
  // dissipated normal energy: (1 - e^2) of the kinetic energy at each hit, in total the loss
  CHECK(l.dissipated_normal == Approx(0.5 * p.mass[0] * (u0 * u0 - speed * speed)).epsilon(1e-12));
  CHECK(l.total == Approx(0.5 * p.mass[0] * u0 * u0).epsilon(1e-13));
}

TEST_CASE("hard sphere: bounce heights under gravity fall as e^2 (Fig 2.2)", "[hard-sphere][single]") {
  // Gravity in two half impulses per DT (the default integrator): the apex
  // of each bounce follows h_{k+1} = e^2 h_k up to the O(g DT) error of the
  // impulses around the collision.
  HsScene d;
  d.e = 0.7;
  d.gravity = true;
  d.dt = 2e-5;
  d.duration = 0.6;
  d.height = 0.2;
  const Scene s = d.scene();
  const double R = 2e-3, h0 = 0.1;
  auto sim = make_simulation(s, bodies(s, {{{0.05, R + h0, 0}, {0, 0, 0}, {0, 0, 0}}}), "serial");
  std::vector<double> apex;
  double prev_vy = 0.0, prev_y = R + h0;
  const long steps = static_cast<long>(std::llround(s.duration / s.time.dt));
  for (long k = 0; k < steps; ++k) {
    sim->advance();
    const HostParticles p = sim->snapshot();
    const double vy = p.velocity[1];
    if (prev_vy > 0.0 && vy <= 0.0) apex.push_back(std::max(prev_y, p.position[1]) - R);
    prev_vy = vy;
    prev_y = p.position[1];
  }
  REQUIRE(apex.size() >= 3);
  double h = h0;
  for (size_t k = 0; k < 3; ++k) {
    h *= d.e * d.e;
    INFO("bounce " << k + 1);
    CHECK(apex[k] == Approx(h).epsilon(2e-3));
  }
}

namespace {
// One particle hits the floor at normal speed u with spin w0 about z (2-D),
// no gravity; returns the velocity and spin after the collision.
struct FloorHit {
  double vx, vy, w, dissipated_t, dissipated_n;
  long sliding, sticking;
};
FloorHit floor_hit(double e, double mu, double beta0, double u, double w0) {
  HsScene d;
  d.e = e;
  d.mu = mu;
  d.beta0 = beta0;
  d.duration = 1e-3;
  d.dt = 1e-4;
  const Scene s = d.scene();
  const double R = 2e-3;
  auto sim = make_simulation(s, bodies(s, {{{0.05, R + 0.5 * u * 1e-3, 0}, {0, -u, 0}, {0, 0, w0}}}), "serial");
  for (int k = 0; k < 10; ++k) sim->advance();
  const HostParticles p = sim->snapshot();
  const Ledger l = sim->ledger();
  REQUIRE(l.wall_collisions == 1);
  return {p.velocity[0],       p.velocity[1],        p.angular_velocity[0], l.dissipated_tangential,
          l.dissipated_normal, l.sliding_collisions, l.sticking_collisions};
}
}  // namespace

TEST_CASE("hard sphere: a spinning particle hitting the floor (Fig 2.3, mu > 0)", "[hard-sphere][single]") {
  // Floor normal n = -e_y (into the wall): the contact point moves at
  // v_t = v_x + R w (eq 2.12). B1 = 7/(2m) for a sphere on a wall (eq 2.15).
  const double R = 2e-3, u = 1.0, w0 = 100.0, e = 0.9;
  SECTION("mu = 0: the spin does not change the translation, nothing dissipated tangentially") {
    const FloorHit h = floor_hit(e, 0.0, 0.0, u, w0);
    CHECK(h.vx == 0.0);
    CHECK(h.vy == Approx(e * u).epsilon(1e-14));
    CHECK(h.w == w0);
    CHECK(h.dissipated_t == 0.0);
  }
  SECTION("sticking (mu large, beta0 = 0): the contact point stops, v_x = -2/7 R w0, w = 2/7 w0") {
    const FloorHit h = floor_hit(e, 10.0, 0.0, u, w0);
    CHECK(h.sticking == 1);
    CHECK(h.vx == Approx(-2.0 / 7.0 * R * w0).epsilon(1e-13));
    CHECK(h.w == Approx(2.0 / 7.0 * w0).epsilon(1e-13));
    CHECK(std::abs(h.vx + R * h.w) < 1e-15);
    CHECK(h.vy == Approx(e * u).epsilon(1e-14));
  }
  SECTION("sliding (small mu): the friction impulse is mu J_n, v_x = -mu (1 + e) u") {
    const double mu = 0.02;  // mu J_n B1 = 0.133 m/s < |v_t| = R w0 = 0.2 m/s: sliding (eq 2.21)
    const FloorHit h = floor_hit(e, mu, 0.0, u, w0);
    CHECK(h.sliding == 1);
    CHECK(h.vx == Approx(-mu * (1 + e) * u).epsilon(1e-13));
    CHECK(h.w == Approx(w0 - 2.5 * mu * (1 + e) * u / R).epsilon(1e-13));
    CHECK(h.dissipated_t > 0.0);
  }
}

TEST_CASE("hard sphere: beta0 = 1 reverses the contact-point velocity and dissipates nothing (Fig 2.4)",
          "[hard-sphere][single]") {
  const double R = 2e-3, u = 1.0, w0 = 100.0;
  const FloorHit h = floor_hit(1.0, 10.0, 1.0, u, w0);
  CHECK(h.sticking == 1);
  CHECK(h.vx + R * h.w == Approx(-R * w0).epsilon(1e-13));
  CHECK(h.vx == Approx(-4.0 / 7.0 * R * w0).epsilon(1e-13));
  CHECK(std::abs(h.dissipated_t) < 1e-18);
  CHECK(h.dissipated_n == 0.0);
}

TEST_CASE("hard sphere: the three-body case of Fig 2.15 is a sequence of two binary collisions", "[hard-sphere]") {
  // b and c nearly touch side by side; a comes down between them, so that
  // both collision times are equal (binary fractions: the two are the same
  // bits). The tie goes to the lower index pair (a, b) first, then (a, c)
  // with a's new velocity: elastic, smooth, equal masses exchange the normal
  // velocity components. The thesis' outcome: an asymmetric rebound.
  HsScene d;
  d.diameter = std::ldexp(1.0, -8);  // R = 2^-9 m
  d.duration = 1e-3;
  d.dt = 1e-3;
  const Scene s = d.scene();
  const double R = std::ldexp(1.0, -9), X = 0.0625, Y = 0.03125, gap = std::ldexp(1.0, -20), u = 1.0;
  const double dx = R + gap, dy = std::sqrt(4 * R * R - dx * dx);
  const double h = 1e-4;  // a's surface gap along its path, covered within the step
  auto sim = make_simulation(s,
                             bodies(s, {{{X, Y + dy + h, 0}, {0, -u, 0}, {0, 0, 0}},
                                        {{X - dx, Y, 0}, {0, 0, 0}, {0, 0, 0}},
                                        {{X + dx, Y, 0}, {0, 0, 0}, {0, 0, 0}}}),
                             "serial");
  sim->advance();
  const HostParticles p = sim->snapshot();
  CHECK(sim->ledger().collisions == 2);
  // analytic sequence at the contact geometry
  double va[2] = {0, -u}, vb[2] = {0, 0}, vc[2] = {0, 0};
  auto exchange = [](double* v1, double* v2, double nx, double ny) {
    const double un = (v1[0] - v2[0]) * nx + (v1[1] - v2[1]) * ny;
    v1[0] -= un * nx, v1[1] -= un * ny, v2[0] += un * nx, v2[1] += un * ny;
  };
  exchange(va, vb, -dx / (2 * R), -dy / (2 * R));
  exchange(va, vc, dx / (2 * R), -dy / (2 * R));
  for (int k = 0; k < 2; ++k) {
    CHECK(p.velocity[0 * 2 + k] == Approx(va[k]).margin(1e-12));
    CHECK(p.velocity[1 * 2 + k] == Approx(vb[k]).margin(1e-12));
    CHECK(p.velocity[2 * 2 + k] == Approx(vc[k]).margin(1e-12));
  }
  // asymmetric: b leaves twice as fast as c, a goes up and to the right
  const double sb = std::hypot(p.velocity[2], p.velocity[3]), sc = std::hypot(p.velocity[4], p.velocity[5]);
  CHECK(sb / sc == Approx(2.0).epsilon(1e-3));
  CHECK(p.velocity[0] > 0.1 * u);
  CHECK(p.velocity[1] > 0.0);
  CHECK(kinetic(p) == Approx(0.5 * p.mass[0] * u * u).epsilon(1e-13));
}

// ---- many bodies -----------------------------------------------------------

namespace {

// The O(N^2) reference: all particles share one clock; at each step the
// earliest event over all pairs and walls (ties: lower index pair first,
// walls after particles) is found by a full scan, every particle is moved to
// it, and the collision law is applied.
struct Reference {
  int D;
  std::vector<double> x, v, w, r, m;
  double L[3];
  std::vector<HardSphereParams> pair_p, wall_p;
  long pairs = 0, walls = 0;

  // smaller root of |dx + dv s| = sigma, approaching only; -1: none
  double pair_time(int i, int j) const {
    double b = 0, a = 0, c = 0;
    for (int k = 0; k < D; ++k) {
      const double dx = x[i * D + k] - x[j * D + k], dv = v[i * D + k] - v[j * D + k];
      b += dx * dv;
      a += dv * dv;
      c += dx * dx;
    }
    const double sigma = r[i] + r[j];
    if (b >= 0) return -1;
    const double disc = b * b - a * (c - sigma * sigma);
    if (disc < 0) return -1;
    return std::max(0.0, (-b - std::sqrt(disc)) / a);
  }
  double wall_time(int i, int w, double& dummy) const {
    (void)dummy;
    const int axis = w / 2;
    const double vk = v[i * D + axis];
    if (w % 2 == 0) return vk < 0 ? std::max(0.0, (x[i * D + axis] - r[i]) / -vk) : -1;
    return vk > 0 ? std::max(0.0, (L[axis] - r[i] - x[i * D + axis]) / vk) : -1;
  }
  void run(double T) {
    const int n = static_cast<int>(r.size());
    double now = 0;
    for (;;) {
      double best = T - now;
      int bi = -1, bj = 0;
      bool wall = false;
      for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j) {
          const double t = pair_time(i, j);
          if (t >= 0 && t < best) best = t, bi = i, bj = j, wall = false;
        }
      for (int i = 0; i < n; ++i)
        for (int q = 0; q < 2 * D; ++q) {
          double dd;
          const double t = wall_time(i, q, dd);
          if (t >= 0 && t < best) best = t, bi = i, bj = q, wall = true;
        }
      for (int i = 0; i < n; ++i)
        for (int k = 0; k < D; ++k) x[i * D + k] += v[i * D + k] * best;
      now += best;
      if (bi < 0) break;
      if (D == 2) collide<2>(bi, bj, wall);
      else collide<3>(bi, bj, wall);
    }
  }
  template <int DD>
  void collide(int i, int j, bool wall) {
    constexpr int RR = SpinDim<DD>::value;
    Vec<DD> vi, vj, n;
    Spin<DD> wi, wj;
    for (int k = 0; k < DD; ++k) vi[k] = v[i * DD + k];
    for (int k = 0; k < RR; ++k) wi[k] = w[i * RR + k];
    if (wall) {
      n = Vec<DD>::zero();
      n[j / 2] = j % 2 ? 1.0 : -1.0;
      hard_sphere_collide_wall<DD>(wall_p[0], n, solid_sphere(m[i], r[i]), vi, wi);
      ++walls;
    } else {
      Vec<DD> xi, xj;
      for (int k = 0; k < DD; ++k) xi[k] = x[i * DD + k], xj[k] = x[j * DD + k], vj[k] = v[j * DD + k];
      for (int k = 0; k < RR; ++k) wj[k] = w[j * RR + k];
      n = pair_normal<DD>(xi, xj);
      hard_sphere_collide<DD>(pair_p[0], n, solid_sphere(m[i], r[i]), vi, wi, solid_sphere(m[j], r[j]), vj, wj);
      for (int k = 0; k < DD; ++k) v[j * DD + k] = vj[k];
      for (int k = 0; k < RR; ++k) w[j * RR + k] = wj[k];
      ++pairs;
    }
    for (int k = 0; k < DD; ++k) v[i * DD + k] = vi[k];
    for (int k = 0; k < RR; ++k) w[i * RR + k] = wi[k];
  }
};

void compare_with_reference(int dim, const std::string& search) {
  HsScene d;
  d.dim = dim;
  d.width = dim == 2 ? 0.03 : 0.02;
  d.height = d.width;
  d.depth = d.width;
  d.diameter = dim == 2 ? 2e-3 : 3e-3;
  d.count = dim == 2 ? 30 : 40;
  d.placement = dim == 2 ? "{ kind = \"random\", region = [0.0, 0.03, 0.0, 0.03] }"
                         : "{ kind = \"random\", region = [0.0, 0.02, 0.0, 0.02, 0.0, 0.02] }";
  d.e = 0.9;
  d.mu = 0.2;
  d.beta0 = 0.3;
  d.e_wall = 0.8;
  d.mu_wall = 0.2;
  d.beta0_wall = 0.3;
  d.dt = 1e-3;
  d.duration = 0.02;
  d.extra = "[hard_sphere]\nevent_search = \"" + search + "\"\n";
  const Scene s = d.scene();
  const HostParticles p0 = random_gas(s, 0.3, 50.0, 3);
  auto sim = make_simulation(s, p0, "serial");
  Reference ref;
  ref.D = dim;
  ref.x = p0.position;
  ref.v = p0.velocity;
  ref.w = p0.angular_velocity;
  ref.r = p0.radius;
  ref.m = p0.mass;
  ref.L[0] = s.domain.width, ref.L[1] = s.domain.height, ref.L[2] = s.domain.depth;
  HardSphereParams pp, pw;
  pp.restitution = d.e, pp.friction = d.mu, pp.tangential_restitution = d.beta0;
  pw.restitution = d.e_wall, pw.friction = d.mu_wall, pw.tangential_restitution = d.beta0_wall;
  ref.pair_p = {pp};
  ref.wall_p = {pw};
  const long steps = static_cast<long>(std::llround(s.duration / s.time.dt));
  for (long k = 0; k < steps; ++k) sim->advance();
  ref.run(s.duration);
  const HostParticles p = sim->snapshot();
  const Ledger l = sim->ledger();
  INFO("pair collisions " << l.collisions << " / " << ref.pairs << ", wall " << l.wall_collisions << " / "
                          << ref.walls);
  REQUIRE(ref.pairs >= 20);
  REQUIRE(ref.walls >= 10);
  CHECK(l.collisions == ref.pairs);
  CHECK(l.wall_collisions == ref.walls);
  double dx = 0, dv = 0, dw = 0;
  for (size_t i = 0; i < p.position.size(); ++i) {
    dx = std::max(dx, std::abs(p.position[i] - ref.x[i]));
    dv = std::max(dv, std::abs(p.velocity[i] - ref.v[i]));
  }
  for (size_t i = 0; i < p.angular_velocity.size(); ++i) dw = std::max(dw, std::abs(p.angular_velocity[i] - ref.w[i]));
  CHECK(dx < 1e-12);
  CHECK(dv < 1e-10);
  CHECK(dw < 1e-7);
  CHECK(l.max_overlap < 1e-12);
}

}  // namespace

TEST_CASE("hard sphere: the event processor agrees with an O(N^2) all-pairs reference (2-D)",
          "[hard-sphere][reference]") {
  compare_with_reference(2, "tree");
}
TEST_CASE("hard sphere: the event processor agrees with an O(N^2) all-pairs reference (3-D)",
          "[hard-sphere][reference]") {
  compare_with_reference(3, "tree");
}
TEST_CASE("hard sphere: heap, calendar and tournament-tree event search give the same bits",
          "[hard-sphere][reference]") {
  compare_with_reference(2, "heap");
  compare_with_reference(2, "calendar");
  compare_with_reference(3, "calendar");
  HsScene d;
  d.width = d.height = 0.05;
  d.diameter = 2e-3;
  d.count = 200;
  d.placement = "{ kind = \"random\", region = [0.0, 0.05, 0.0, 0.05] }";
  d.e = 0.9, d.mu = 0.3, d.gravity = true, d.duration = 0.02;
  std::vector<HostParticles> out;
  for (const char* search : {"tree", "heap", "calendar"}) {
    d.extra = std::string("[hard_sphere]\nevent_search = \"") + search + "\"\n";
    const Scene s = d.scene();
    auto sim = make_simulation(s, random_gas(s, 0.5, 20.0, 5), "serial");
    for (int k = 0; k < 200; ++k) sim->advance();
    out.push_back(sim->snapshot());
  }
  for (int k = 1; k < 3; ++k) {
    CHECK(out[0].position == out[k].position);
    CHECK(out[0].velocity == out[k].velocity);
    CHECK(out[0].angular_velocity == out[k].angular_velocity);
  }
}

TEST_CASE("hard sphere: collisions per particle (the summary's spread) against counted trajectories", "[hard-sphere]") {
  // 101 discs of 2 mm in a 50 mm box, no gravity, elastic: one moves at
  // 1 m/s along y = 5 mm between the side walls (first wall at
  // t = (L - r - x0)/v = 0.039 s, then every (L - 2r)/v = 0.048 s: 4 wall
  // collisions in 0.2 s); two meet head on at 0.1 m/s along y = 25 mm (one
  // pair collision at t = 0.04 s; afterwards each needs 0.23 s to a wall);
  // 98 rest in rows from y = 30 mm on and never collide.
  for (const char* processor : {"serial", "parallel"}) {
    HsScene d;
    d.width = d.height = 0.05;
    d.diameter = 2e-3;
    d.duration = 0.2;
    d.extra = std::string("[hard_sphere]\nprocessor = \"") + processor + "\"\n";
    const Scene s = d.scene();
    std::vector<Body> list;
    list.push_back({{0.010, 0.005, 0}, {1.0, 0, 0}, {0, 0, 0}});
    list.push_back({{0.020, 0.025, 0}, {0.1, 0, 0}, {0, 0, 0}});
    list.push_back({{0.030, 0.025, 0}, {-0.1, 0, 0}, {0, 0, 0}});
    for (int k = 0; list.size() < 101; ++k)
      list.push_back({{0.0015 + 0.0025 * (k % 20), 0.030 + 0.004 * (k / 20), 0}, {0, 0, 0}, {0, 0, 0}});
    auto sim = make_simulation(s, bodies(s, list), "default");
    for (int k = 0; k < 2000; ++k) sim->advance();
    const CollisionSpread c = sim->collision_spread();
    INFO(processor);
    CHECK(c.particles == 101);
    CHECK(c.collided == 3);
    CHECK(c.total == 6);  // 4 wall collisions + one pair collision counted for both
    CHECK(c.top == 1);
    CHECK(c.top_share == Approx(4.0 / 6.0));
    CHECK(c.busiest_id == 0);
    CHECK(c.busiest == 4);
    REQUIRE(c.busiest_position.size() == 2);
    // at the left wall at t = 0.183 s, then 0.017 s at 1 m/s
    CHECK(c.busiest_position[0] == Approx(0.001 + 0.017).margin(1e-9));
    CHECK(c.busiest_position[1] == Approx(0.005).margin(1e-12));
    const Ledger l = sim->ledger();
    CHECK(l.collisions == 1);
    CHECK(l.wall_collisions == 4);
  }
}

TEST_CASE("hard sphere: energy ledger closes to round-off without gravity", "[hard-sphere][ledger]") {
  HsScene d;
  d.width = d.height = 0.08;
  d.diameter = 2e-3;
  d.count = 400;
  d.placement = "{ kind = \"random\", region = [0.0, 0.08, 0.0, 0.08] }";
  d.dt = 1e-4;
  SECTION("elastic and smooth: kinetic energy constant") {
    const Scene s = d.scene();
    auto sim = make_simulation(s, random_gas(s, 0.5, 0.0, 11), "serial");
    const double e0 = sim->ledger().total;
    for (int k = 0; k < 500; ++k) sim->advance();
    const Ledger l = sim->ledger();
    CHECK(l.collisions > 1500);
    CHECK(l.dissipated == 0.0);
    CHECK(std::abs(l.kinetic + l.rotational - e0) < 1e-12 * e0);
  }
  SECTION("inelastic, rough: kinetic + rotational + dissipated constant") {
    d.e = 0.8, d.mu = 0.3, d.beta0 = 0.4, d.e_wall = 0.7, d.mu_wall = 0.5, d.beta0_wall = 0.0;
    const Scene s = d.scene();
    auto sim = make_simulation(s, random_gas(s, 0.5, 100.0, 12), "serial");
    const double e0 = sim->ledger().total;
    for (int k = 0; k < 500; ++k) sim->advance();
    const Ledger l = sim->ledger();
    CHECK(l.collisions > 1000);
    CHECK(l.sliding_collisions > 0);
    CHECK(l.sticking_collisions > 0);
    CHECK(l.sliding_collisions + l.sticking_collisions == l.collisions + l.wall_collisions);
    CHECK(l.dissipated > 0.3 * e0);
    CHECK(l.dissipated == l.dissipated_normal + l.dissipated_tangential);
    CHECK(std::abs(l.total - e0) < 1e-12 * e0);
    CHECK(l.max_overlap < 1e-12);
  }
}

namespace {
// The largest change of the ledger's total from l0 over `steps` steps,
// looked at every 50 steps.
double worst_total_drift(Simulation& sim, const Ledger& l0, int steps) {
  double worst = 0;
  for (int k = 0; k < steps; ++k) {
    sim.advance();
    if (k % 50 == 49) worst = std::max(worst, std::abs(sim.ledger().total - l0.total));
  }
  return worst;
}
}  // namespace

TEST_CASE("hard sphere: with gravity as an impulse per DT the ledger drifts only by the impulse scheme's error",
          "[hard-sphere][ledger]") {
  // The kick v_y -= g DT followed by free flights is the thesis' first-order
  // scheme: kinetic + potential of a free particle is not conserved exactly
  // but oscillates within m g^2 DT^2-order terms per step and the total of
  // an elastic gas under gravity stays within m g |v| DT of its start.
  HsScene d;
  d.width = d.height = 0.08;
  d.diameter = 2e-3;
  d.count = 300;
  d.placement = "{ kind = \"random\", region = [0.0, 0.08, 0.02, 0.08] }";
  d.gravity = true;
  d.integrator = "euler";
  d.dt = 1e-5;
  const Scene s = d.scene();
  auto sim = make_simulation(s, random_gas(s, 0.5, 0.0, 13), "serial");
  const Ledger l0 = sim->ledger();
  const double worst = worst_total_drift(*sim, l0, 1000);
  const double mass = 300 * 2700.0 * kPi / 6 * 8e-9;
  CHECK(worst < mass * 9.81 * 1.5 * d.dt * 2);
}

TEST_CASE(
    "hard sphere: with gravity in two half impulses per DT the ledger closes to round-off away from floor and ceiling",
    "[hard-sphere][ledger]") {
  // The split scheme (time.integrator "verlet"): v_y -= g DT/2, the events
  // of the step, v_y -= g DT/2. A free flight is then the exact parabola at
  // the step ends, and the error a collision at time tau makes, m g dv_y
  // (tau - DT/2), cancels between the two partners (m_a dv_a = -m_b dv_b).
  // Side walls change v_x only. So an elastic gas that touches neither
  // floor nor ceiling keeps kinetic + potential to round-off, with
  // hundreds of collisions.
  HsScene d;
  d.width = 0.08;
  d.height = 0.2;
  d.diameter = 2e-3;
  d.count = 300;
  d.placement = "{ kind = \"random\", region = [0.0, 0.08, 0.08, 0.12] }";
  d.gravity = true;
  d.dt = 1e-5;
  const Scene s = d.scene();
  auto sim = make_simulation(s, random_gas(s, 0.5, 0.0, 13), "serial");
  const Ledger l0 = sim->ledger();
  const double worst = worst_total_drift(*sim, l0, 1000);
  const Ledger l1 = sim->ledger();
  REQUIRE(l1.collisions > 300);
  INFO("collisions " << l1.collisions << ", wall " << l1.wall_collisions << ", drift " << worst << " J of "
                     << l0.total);
  double ymin = 1.0, ymax = 0.0;
  const HostParticles p = sim->snapshot();
  for (long i = 0; i < p.size(); ++i) {
    ymin = std::min(ymin, p.position[2 * i + 1]);
    ymax = std::max(ymax, p.position[2 * i + 1]);
  }
  REQUIRE(ymin > 0.01);  // no floor or ceiling collision happened
  REQUIRE(ymax < 0.19);
  CHECK(worst < 1e-13 * l0.total);
}

TEST_CASE("hard sphere: an initial state that overlaps is refused with a message about the start",
          "[hard-sphere][failure]") {
  // two particles overlapping by 2 % of D, as a soft-sphere restart holds them
  HsScene d;
  d.count = 2;
  const Scene s = d.scene();
  const double D = 4e-3;
  // (built by hand: the scene's own placement check refuses overlaps that
  // are not from a restart file)
  HostParticles hp;
  hp.dimension = 2;
  for (int i = 0; i < 2; ++i) {
    hp.position.insert(hp.position.end(), {0.05 + i * 0.98 * D, 0.05});
    hp.velocity.insert(hp.velocity.end(), {0.0, 0.0});
    hp.angular_velocity.push_back(0.0);
    hp.radius.push_back(0.5 * D);
    hp.mass.push_back(2700.0 * kPi / 6.0 * D * D * D);
    hp.species.push_back(0);
    hp.id.push_back(i);
  }
  try {
    make_simulation(s, hp, "serial");
    FAIL("no error");
  } catch (const NumericalError& e) {
    const std::string m = e.what();
    INFO(m);
    CHECK(m.find("overlap of 2 % of the diameter at t = 0 s") != std::string::npos);
    CHECK(m.find("The initial state already overlaps") != std::string::npos);
    CHECK(m.find("static zone") == std::string::npos);
  }
}

// ---- failure modes and determinism through the binary ---------------------

namespace {

using dpm::test::run_dpm;
using dpm::test::ScratchDir;

std::string column_2d(const std::string& name, double e, long max_coll) {
  return "[scene]\nname = \"" + name + R"("
dimension = 2
duration = 0.5
[domain]
width = 0.02
height = 0.05
[time]
dt = 1.0e-4
[particles]
model = "hard-sphere"
[[particles.species]]
name = "glass"
density = 2500.0
diameter = 2.0e-3
count = 60
placement = { kind = "random", region = [0.0, 0.02, 0.0, 0.03] }
[collisions]
restitution = )" +
         std::to_string(e) + R"(
friction = 0.2
[hard_sphere]
max_collisions_per_particle = )" +
         std::to_string(max_coll) + "\n";
}

}  // namespace

TEST_CASE("hard sphere: a bed coming to rest (inelastic collapse) ends with exit 3 and suggests the soft-sphere model",
          "[hard-sphere][failure]") {
  ScratchDir dir("hs-collapse");
  const std::string scene = dir.write("c.toml", column_2d("collapse", 0.5, 200));
  auto r = run_dpm("run " + scene + " -q --out " + dir.file("o"));
  INFO(r.output);
  CHECK(r.exit_code == 3);
  {
    // the parallel processor hands the step to the serial reference, which
    // stops with the same message (particle, time) on 2 threads
    auto rp =
        run_dpm("run " + scene + " -q --threads 2 --set 'hard_sphere.processor=\"parallel\"' --out " + dir.file("p"));
    INFO(rp.output);
    CHECK(rp.exit_code == 3);
    const auto msg = [](const std::string& out) {
      const size_t k = out.find("took part in more than");
      return k == std::string::npos ? std::string() : out.substr(0, k + 200);
    };
    CHECK(!msg(r.output).empty());
    CHECK(msg(rp.output) == msg(r.output));
  }
  CHECK(r.output.find("hard_sphere.max_collisions_per_particle = 200") != std::string::npos);
  CHECK(r.output.find("particles.model = \"soft-sphere\"") != std::string::npos);
  CHECK(r.output.find("particle ") != std::string::npos);
  CHECK(r.output.find("at t = ") != std::string::npos);
  // the snapshots before the stop are readable, without NaN
  const std::string h5 = dir.file("o") + "/collapse.h5";
  REQUIRE(dpm::test::read_count(h5, "snapshots/count") >= 1);
  const long rows = dpm::test::read_count(h5, "series/count");
  const auto total = dpm::test::read_doubles(h5, "series/total");
  REQUIRE(rows > 1);
  for (long i = 0; i < rows; ++i) CHECK(std::isfinite(total[i]));
}

TEST_CASE("hard sphere: a collision missed by a too small neighbour list ends with exit 3", "[hard-sphere][failure]") {
  // Two particles 3 diameters apart approach at 25 m/s each: with a square of
  // 2.05 (R_a + R_b) they are not in each other's list and overlap by half a
  // diameter at the end of the first step.
  ScratchDir dir("hs-missed");
  const std::string text = R"([scene]
name = "missed"
dimension = 2
duration = 0.002
[domain]
width = 0.05
height = 0.05
[time]
dt = 1.0e-4
[particles]
model = "hard-sphere"
[[particles.species]]
name = "left"
density = 2500.0
diameter = 2.0e-3
count = 1
placement = { kind = "lattice", region = [0.018, 0.022, 0.023, 0.027], spacing = 4.0e-3 }
initial_velocity = [25.0, 0.0]
[[particles.species]]
name = "right"
density = 2500.0
diameter = 2.0e-3
count = 1
placement = { kind = "lattice", region = [0.024, 0.028, 0.023, 0.027], spacing = 4.0e-3 }
initial_velocity = [-25.0, 0.0]
[effects]
gravity = false
[hard_sphere]
neighbor_list_size = 2.05
)";
  const std::string scene = dir.write("m.toml", text);
  auto r = run_dpm("run " + scene + " -q --out " + dir.file("o"));
  INFO(r.output);
  CHECK(r.exit_code == 3);
  CHECK(r.output.find("not in the neighbour list") != std::string::npos);
  CHECK(r.output.find("hard_sphere.neighbor_list_size") != std::string::npos);
  CHECK(r.output.find("particle 0") != std::string::npos);
  CHECK(r.output.find("particle 1") != std::string::npos);
  // with the riser's list of 8 D_p (thesis §2.4) the same scene runs through
  auto ok = run_dpm("run " + scene + " -q --set hard_sphere.neighbor_list_size=8 --out " + dir.file("p"));
  INFO(ok.output);
  CHECK(ok.exit_code == 0);
}

TEST_CASE("hard sphere: a 3-D bed thinner than 5 diameters ends with exit 3 (thesis ch. 4 §6)",
          "[hard-sphere][failure]") {
  ScratchDir dir("hs-thin");
  const std::string text = R"([scene]
name = "thin"
dimension = 3
duration = 0.01
[domain]
width = 0.04
height = 0.04
depth = 0.016
[time]
dt = 1.0e-4
[particles]
model = "hard-sphere"
[[particles.species]]
name = "al"
density = 2700.0
diameter = 4.0e-3
count = 10
placement = { kind = "random", region = [0.0, 0.04, 0.0, 0.04, 0.0, 0.016] }
)";
  const std::string scene = dir.write("t.toml", text);
  auto r = run_dpm("run " + scene + " -q --out " + dir.file("o"));
  INFO(r.output);
  CHECK(r.exit_code == 3);
  CHECK(r.output.find("4 particle diameters deep") != std::string::npos);
  CHECK(r.output.find("domain.depth") != std::string::npos);
  auto c = run_dpm("check " + scene);
  CHECK(c.exit_code == 0);
  CHECK(c.output.find("below 5") != std::string::npos);
  auto ok =
      run_dpm("run " + scene +
              " -q --set domain.depth=0.022 --set particles.species.0.placement.region.5=0.022 --out " + dir.file("p"));
  INFO(ok.output);
  CHECK(ok.exit_code == 0);
}

namespace {
std::string hs_pour(const std::string& name, int dim) {
  if (dim == 2)
    return "[scene]\nname = \"" + name + R"("
dimension = 2
duration = 0.05
seed = 42
[domain]
width = 0.06
height = 0.12
[time]
dt = 1.0e-4
output_interval = 0.01
[particles]
model = "hard-sphere"
[[particles.species]]
name = "glass"
density = 2500.0
diameter = 2.0e-3
size_distribution = { kind = "lognormal", geometric_std = 0.2e-3 }
count = 500
placement = { kind = "random", region = [0.0, 0.06, 0.0, 0.12] }
initial_angular_velocity = 5.0
[[particles.species]]
name = "steel"
density = 7800.0
diameter = 3.0e-3
count = 60
placement = { kind = "random", region = [0.0, 0.06, 0.06, 0.12] }
initial_velocity = [0.3, -0.5]
[collisions]
restitution = 0.9
friction = 0.3
tangential_restitution = 0.2
wall = { restitution = 0.8, friction = 0.4 }
[[collisions.pair]]
species = ["glass", "steel"]
friction = 0.1
)";
  return "[scene]\nname = \"" + name + R"("
dimension = 3
duration = 0.04
seed = 7
[domain]
width = 0.04
height = 0.08
depth = 0.012
[time]
dt = 1.0e-4
output_interval = 0.01
[particles]
model = "hard-sphere"
[[particles.species]]
name = "glass"
density = 2500.0
diameter = 2.0e-3
size_distribution = { kind = "lognormal", geometric_std = 0.2e-3 }
count = 800
placement = { kind = "random", region = [0.0, 0.04, 0.0, 0.08, 0.0, 0.012] }
initial_angular_velocity = [1.0, -2.0, 3.0]
initial_velocity = [0.2, 0.0, -0.3]
[collisions]
restitution = 0.9
friction = 0.3
tangential_restitution = 0.2
)";
}

void hs_determinism(int dim) {
  using namespace dpm::test;
  ScratchDir dir("hs-det");
  const std::string name = "hsdet" + std::to_string(dim);
  const std::string f = check_determinism(dir, hs_pour(name, dim), name,
                                          {"particles/position", "particles/velocity", "particles/angular_velocity",
                                           "series/total", "series/collisions", "series/dissipated_tangential"});
  const auto coll = read_doubles(f, "series/collisions");
  const long nrows = read_count(f, "series/count");
  CHECK(coll[nrows - 1] > 1000);
}
}  // namespace

TEST_CASE("hard sphere: same bits on 1 and 2 threads and on Serial (2-D pour)", "[hard-sphere][determinism]") {
  hs_determinism(2);
}
TEST_CASE("hard sphere: same bits on 1 and 2 threads and on Serial (3-D pour)", "[hard-sphere][determinism]") {
  hs_determinism(3);
}

// The list schedule is a cost, not an accuracy knob: a list rebuilt at other
// times holds other far pairs, but none of them has an event within a step
// (a pair that could meet is in every valid list, and one missing ends the
// run), so the trajectory is the same bits with the default (rebuilt only by
// displacement) as with a rebuild at every step.
namespace {
void hs_schedule_independent(int dim) {
  using namespace dpm::test;
  ScratchDir dir("hs-sched");
  const std::string name = "hssched" + std::to_string(dim);
  const std::string scene = dir.write(name + ".toml", hs_pour(name, dim));
  auto every =
      run_dpm("run " + scene + " -q --threads 1 --set hard_sphere.neighbor_list_interval=1 --out " + dir.file("every"));
  auto lazy = run_dpm("run " + scene + " -q --threads 1 --out " + dir.file("lazy"));
  INFO(every.output + lazy.output);
  REQUIRE(every.exit_code == 0);
  REQUIRE(lazy.exit_code == 0);
  const std::string a = dir.file("every") + "/" + name + ".h5", b = dir.file("lazy") + "/" + name + ".h5";
  require_bitwise_equal(
      a, b,
      {"particles/position", "particles/velocity", "particles/angular_velocity", "series/total", "series/collisions",
       "series/wall_collisions", "series/dissipated_normal", "series/dissipated_tangential"});
  const long rows = read_count(a, "series/count");
  const double steps = read_doubles(a, "series/time")[rows - 1] / 1.0e-4;
  const double r_every = read_doubles(a, "series/list_rebuilds")[rows - 1];
  const double r_lazy = read_doubles(b, "series/list_rebuilds")[rows - 1];
  CHECK(r_every >= std::floor(steps + 0.5));  // one per step (and the first build)
  CHECK(r_lazy < r_every);                    // the schedule did differ
  CHECK(read_doubles(a, "series/collisions")[rows - 1] > 1000);
}
}  // namespace

TEST_CASE("hard sphere: the neighbour-list schedule does not change the trajectory (2-D pour)",
          "[hard-sphere][determinism]") {
  hs_schedule_independent(2);
}
TEST_CASE("hard sphere: the neighbour-list schedule does not change the trajectory (3-D pour)",
          "[hard-sphere][determinism]") {
  hs_schedule_independent(3);
}

// A soft-sphere state, whose contacts overlap, as the start of a hard-sphere
// run (the thesis' bubble scene starts both models from one overlap-free
// bed): refused as it is, run after placement.separate.
TEST_CASE("hard sphere: a soft-sphere bed starts after placement.separate pushes its contacts apart",
          "[hard-sphere][placement]") {
  ScratchDir dir("hs-separate");
  const std::string settle = dir.write("pile.toml", R"([scene]
name = "pile"
dimension = 2
duration = 0.25
[domain]
width = 0.03
height = 0.04
[time]
dt = 1.0e-4
contact_substeps = 10
output_interval = 0.25
[particles]
[[particles.species]]
name = "glass"
density = 2500.0
diameter = 2.0e-3
size_distribution = { kind = "lognormal", geometric_std = 0.1e-3 }
count = 120
placement = { kind = "lattice", region = [0.0, 0.03, 0.0, 0.04], spacing = 2.3e-3 }
[collisions]
restitution = 0.5
friction = 0.3
[soft_sphere]
normal_stiffness = 100.0
)");
  auto s1 = run_dpm("run " + settle + " -q --threads 1 --out " + dir.file("ss"));
  REQUIRE(s1.exit_code == 0);
  const std::string bed = dir.file("ss") + "/pile.h5";
  const std::string hs = dir.write("hs.toml", R"([scene]
name = "hs"
dimension = 2
duration = 0.02
[domain]
width = 0.03
height = 0.04
[time]
dt = 1.0e-4
output_interval = 0.01
[particles]
model = "hard-sphere"
[[particles.species]]
name = "glass"
density = 2500.0
diameter = 2.0e-3
size_distribution = { kind = "lognormal", geometric_std = 0.1e-3 }
count = 120
placement = { kind = "file", file = ")" + bed + R"(" }
[collisions]
restitution = 0.9
friction = 0.3
[effects]
gravity = false
)");
  auto refused = run_dpm("run " + hs + " --threads 1 --out " + dir.file("a"));
  INFO(refused.output);
  CHECK(refused.exit_code == 3);
  CHECK(refused.output.find("The initial state already overlaps") != std::string::npos);
  auto ok =
      run_dpm("run " + hs + " --threads 1 --set 'particles.species.0.placement.separate=true' --out " + dir.file("b"));
  INFO(ok.output);
  REQUIRE(ok.exit_code == 0);
  CHECK(ok.output.find("placement.separate: ") != std::string::npos);
  // the hard-sphere run started from the pile loosened by its contacts'
  // overlaps: no particle moved farther than the largest overlap times the
  // rows and columns of the pile (120 discs, about 14 per row of 0.03 m)
  using dpm::test::read_count;
  using dpm::test::read_doubles;
  const auto x0 = read_doubles(bed, "particles/position");
  const auto x1 = read_doubles(dir.file("b") + "/hs.h5", "particles/position");
  const long nss = read_count(bed, "snapshots/count");
  const size_t n2 = 120 * 2;
  double moved = 0.0;
  for (size_t q = 0; q < n2; ++q) moved = std::max(moved, std::fabs(x1[q] - x0[(nss - 1) * n2 + q]));
  const auto at = ok.output.find("largest overlap before ");
  REQUIRE(at != std::string::npos);
  const double overlap = std::stod(ok.output.substr(at + 23));
  CHECK(overlap > 0.0);
  CHECK(moved > 0.0);
  CHECK(moved <= overlap * (120.0 / 14.0 + 15.0));
}
