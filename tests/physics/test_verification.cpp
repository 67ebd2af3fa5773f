// Verification scenes of the soft-sphere stepper (thesis ch. 2 §3-4,
// Figs 2.13, 2.14, 2.16), run through make_simulation()
// exactly as `dpm run` does. Each test compares with an independent value:
// an analytic result derived in the comments, or a number of the thesis.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "core/placement/particles.hpp"
#include "core/scene/scene.hpp"
#include "core/steppers/simulation.hpp"

using namespace dpm;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRho = 2700.0, kDiam = 4e-3, kR = 2e-3;  // 4 mm aluminium (thesis §4.2)
const double kMass = kRho * kPi / 6.0 * kDiam * kDiam * kDiam;

double contact_time_eq255(double e, double b2, double kn) {
  const double l = e > 0.0 ? std::log(e) : 0.0;
  return std::sqrt((kPi * kPi + l * l) / (b2 * kn));
}

// These small systems run on the Serial backend (no thread start-up per
// kernel launch on shared cores).
const char* const kBackend = "serial";

struct SpeciesDef {
  std::string name = "a";
  double density = kRho, diameter = kDiam;
};

// A scene in TOML; the particles are then set body by body (exact positions).
struct SceneDef {
  int dim = 2;
  double width = 0.1, height = 0.1, depth = 0.02;
  double duration = 10.0, dt = 1e-5;
  int substeps = 1;
  std::string integrator = "verlet";
  std::vector<SpeciesDef> species{SpeciesDef{}};
  double e = 1.0, mu = 0.0, beta0 = 0.0;
  double e_wall = -1, mu_wall = -1, beta0_wall = -1;  // < 0: as the pairs
  double kn = 1000.0, kt_ratio = 2.0 / 7.0;
  bool gravity = false;
  std::string placement;  // non-empty: placement of species 0 (count given), others "lattice" dummies
  long count = 1;

  std::string toml() const {
    std::ostringstream o;
    o.precision(17);
    o << "[scene]\nname = \"verify\"\ndimension = " << dim << "\nduration = " << duration << "\n";
    o << "[domain]\nwidth = " << width << "\nheight = " << height << "\n";
    if (dim == 3) o << "depth = " << depth << "\n";
    o << "[time]\ndt = " << dt << "\ncontact_substeps = " << substeps << "\nintegrator = \"" << integrator << "\"\n";
    o << "[particles]\nmodel = \"soft-sphere\"\n";
    for (size_t i = 0; i < species.size(); ++i) {
      const SpeciesDef& s = species[i];
      o << "[[particles.species]]\nname = \"" << s.name << "\"\ndensity = " << s.density
        << "\ndiameter = " << s.diameter << "\n";
      if (i == 0 && !placement.empty()) {
        o << "count = " << count << "\nplacement = " << placement << "\n";
      } else {
        o << "count = 1\nplacement = { kind = \"lattice\", region = [0.0, " << width << ", 0.0, " << height;
        if (dim == 3) o << ", 0.0, " << depth;
        o << "] }\n";
      }
    }
    o << "[collisions]\nrestitution = " << e << "\nfriction = " << mu << "\ntangential_restitution = " << beta0
      << "\nwall = { restitution = " << (e_wall < 0 ? e : e_wall) << ", friction = " << (mu_wall < 0 ? mu : mu_wall)
      << ", tangential_restitution = " << (beta0_wall < 0 ? beta0 : beta0_wall) << " }\n";
    o << "[soft_sphere]\nnormal_stiffness = " << kn << "\ntangential_stiffness_ratio = " << kt_ratio << "\n";
    o << "[effects]\ngravity = " << (gravity ? "true" : "false") << "\n";
    return o.str();
  }
  Scene scene() const { return parse_scene_text(toml(), "verification scene"); }
};

struct BodyDef {
  int species;
  double x[3], v[3], w[3];
};

HostParticles bodies(const Scene& s, const std::vector<BodyDef>& list) {
  HostParticles hp;
  hp.dimension = s.dimension;
  const int D = s.dimension, R = D == 2 ? 1 : 3;
  for (size_t i = 0; i < list.size(); ++i) {
    const BodyDef& b = list[i];
    const SpeciesSpec& sp = s.particles.species[b.species];
    for (int k = 0; k < D; ++k) hp.position.push_back(b.x[k]);
    for (int k = 0; k < D; ++k) hp.velocity.push_back(b.v[k]);
    if (D == 2) hp.angular_velocity.push_back(b.w[2]);
    else
      for (int k = 0; k < R; ++k) hp.angular_velocity.push_back(b.w[k]);
    hp.radius.push_back(0.5 * sp.diameter);
    hp.mass.push_back(sp.density * kPi / 6.0 * std::pow(sp.diameter, 3));
    hp.species.push_back(b.species);
    hp.id.push_back(static_cast<int>(i));
  }
  check_initial_state(s, hp);
  return hp;
}

double distance(const HostParticles& p, int i, int j) {
  const int D = p.dimension;
  double d2 = 0;
  for (int k = 0; k < D; ++k) {
    const double d = p.position[j * D + k] - p.position[i * D + k];
    d2 += d * d;
  }
  return std::sqrt(d2);
}
double kinetic(const HostParticles& p) {
  const int D = p.dimension;
  double e = 0;
  for (long i = 0; i < p.size(); ++i)
    for (int k = 0; k < D; ++k) e += 0.5 * p.mass[i] * p.velocity[i * D + k] * p.velocity[i * D + k];
  return e;
}

// Binary head-on collision along x, run through the stepper; the surface gap
// (pair) or the gap to the left wall, sampled every step, gives the contact
// start and end by linear interpolation.
struct Binary {
  double t_contact = 0, restitution = 0;
  double ke_before = 0, ke_after = 0;
};

Binary run_head_on(SceneDef def, bool wall, double gap0, double speed, double mass_ratio = 1.0) {
  const int D = def.dim;
  if (mass_ratio != 1.0) def.species = {SpeciesDef{"a"}, SpeciesDef{"b", kRho * mass_ratio}};
  const Scene s = def.scene();
  const double y = 0.5 * def.height, z = 0.5 * def.depth;
  std::vector<BodyDef> list;
  if (wall) {
    list.push_back(BodyDef{0, {kR + gap0, y, z}, {-speed, 0, 0}, {0, 0, 0}});
  } else {
    const double xa = 0.5 * def.width - kR - 0.5 * gap0;
    list.push_back(BodyDef{0, {xa, y, z}, {0.5 * speed, 0, 0}, {0, 0, 0}});
    list.push_back(BodyDef{mass_ratio != 1.0 ? 1 : 0, {xa + kDiam + gap0, y, z}, {-0.5 * speed, 0, 0}, {0, 0, 0}});
  }
  const HostParticles hp = bodies(s, list);
  auto sim = make_simulation(s, hp, kBackend);
  Binary r;
  r.ke_before = kinetic(hp);
  auto gap = [&](const HostParticles& p) { return wall ? p.position[0] - kR : distance(p, 0, 1) - kDiam; };
  double g_prev = gap(hp), t_prev = 0, t_start = -1, t_end = -1;
  for (long step = 0; step < 2000000 && t_end < 0; ++step) {
    sim->advance();
    const HostParticles p = sim->snapshot();
    const double g = gap(p), t = sim->time();
    if (t_start < 0 && g < 0) t_start = t_prev + (t - t_prev) * g_prev / (g_prev - g);
    if (t_start >= 0 && g_prev < 0 && g >= 0) {
      t_end = t_prev + (t - t_prev) * (-g_prev) / (g - g_prev);
      r.ke_after = kinetic(p);
      const double vrel = wall ? p.velocity[0] : p.velocity[D] - p.velocity[0];
      r.restitution = vrel / speed;
    }
    g_prev = g;
    t_prev = t;
  }
  r.t_contact = t_end - t_start;
  return r;
}

}  // namespace

TEST_CASE("stepper: head-on contacts last eq 2.55 and rebound with e (pair B2 = 2/m or 1/ma+1/mb, wall B2 = 1/m)",
          "[verification][soft-sphere]") {
  struct Case {
    int dim;
    const char* integ;
  };
  for (Case c : {Case{2, "verlet"}, Case{2, "euler"}, Case{3, "verlet"}}) {
    for (double e : {1.0, 0.9, 0.3, 0.05}) {
      for (int kind = 0; kind < 3; ++kind) {  // 0 equal pair, 1 unequal pair (m_b = 3 m_a), 2 wall
        if (c.dim == 3 && (e == 0.3 || e == 0.05)) continue;
        const double ratio = kind == 1 ? 3.0 : 1.0;
        const double b2 = kind == 2 ? 1.0 / kMass : 1.0 / kMass + 1.0 / (ratio * kMass);
        SceneDef def;
        def.dim = c.dim;
        def.integrator = c.integ;
        def.e = e;
        def.kn = 1000.0;
        const double tc = contact_time_eq255(e, b2, def.kn);
        def.dt = tc / 1000.0;
        def.duration = 1.0;
        const Binary r = run_head_on(def, kind == 2, 0.37 * 0.02 * def.dt, 0.02, ratio);
        INFO(c.dim << "-D, " << c.integ << ", e = " << e
                   << (kind == 0   ? ", equal pair"
                       : kind == 1 ? ", m_b = 3 m_a"
                                   : ", wall"));
        // 1000 steps per contact; the contact end falls inside a step and the
        // first-order part of the error is ~ w dt |ln e| (w dt = pi/1000)
        CHECK(r.t_contact == Approx(tc).epsilon(1e-3));
        if (e == 1.0) CHECK(r.restitution == Approx(1.0).epsilon(1e-4));
        // the dash-pot is integrated to first order (both integrators evaluate
        // it with the drift velocity): ln e carries an error ~ w dt
        else
          CHECK(std::log(r.restitution) ==
                Approx(std::log(e)).epsilon(1.5 * std::sqrt(kPi * kPi + std::log(e) * std::log(e)) / 1000.0));
      }
    }
  }
}

TEST_CASE("Fig 2.13: rough elastic pair, k_t = 2/7 k_n gives the hard-sphere rotation, k_t = k_n does not",
          "[verification][soft-sphere][thesis]") {
  // Hard sphere, sticking, beta0 = 1 (eqs 2.14-2.24): the contact-point
  // tangential velocity u = (v_a - v_b).t + R (w_a + w_b) reverses. The
  // tangential impulse J (on a) changes u by 2J/m + 2 R^2 J / I = 7 J / m, so
  // J = -2 m u0 / 7 and w_a' = w0 + R J / I = w0 - 5/7 w0 = 2/7 w0,
  // w_b' = -5/7 w0, v_a,y' = -v_b,y' = -2/7 R w0.
  // Soft sphere with fixed n: the tangential oscillator has W_t = sqrt(B1 k_t),
  // B1 = 7/2 B2; at detachment (t_c = pi / sqrt(B2 k_n), e = 1) its phase is
  // theta = pi sqrt(3.5 k_t / k_n): u = u0 cos(theta), F_t = F_t,max sin(theta).
  // k_t = 2/7 k_n: theta = pi (the hard-sphere result, no force left);
  // k_t = k_n: theta = 1.871 pi, w_a' = w0 (1 + 5/14 (cos theta - 1)) = 0.971 w0
  // and |F_t| at detachment = 0.397 of its peak.
  const double w0 = 1.0;
  for (double ratio : {2.0 / 7.0, 1.0}) {
    SceneDef def;
    def.species = {SpeciesDef{"a"}, SpeciesDef{"b"}};
    def.e = 1.0;
    def.beta0 = 1.0;
    def.mu = 1e3;
    def.kn = 1000.0;
    def.kt_ratio = ratio;
    def.dt = 1e-7;  // thesis: 1e-7 s
    def.integrator = "euler";
    const Scene s = def.scene();
    const double y = 0.05, gap = 4e-7;
    const HostParticles hp = bodies(s, {BodyDef{0, {0.05 - kR - 0.5 * gap, y, 0}, {0.01, 0, 0}, {0, 0, w0}},
                                        BodyDef{1, {0.05 + kR + 0.5 * gap, y, 0}, {-0.01, 0, 0}, {0, 0, 0}}});
    auto sim = make_simulation(s, hp, kBackend);
    HostParticles prev = hp;
    bool touched = false, done = false;
    double ft_max = 0, ft_last = 0;
    const double inertia = 0.4 * kMass * kR * kR;
    for (long step = 0; step < 100000 && !done; ++step) {
      const bool in_contact = distance(prev, 0, 1) < kDiam;
      sim->advance();
      HostParticles p = sim->snapshot();
      if (in_contact) {
        touched = true;
        // euler: the step's torque is the one of the state at its start
        const double ft = std::abs(inertia * (p.angular_velocity[0] - prev.angular_velocity[0]) / def.dt / kR);
        ft_max = std::max(ft_max, ft);
        ft_last = ft;
      } else if (touched) {
        done = true;
      }
      prev = std::move(p);
    }
    REQUIRE(done);
    const double wa = prev.angular_velocity[0], wb = prev.angular_velocity[1];
    INFO("k_t / k_n = " << ratio << ": w_a' = " << wa << ", w_b' = " << wb
                        << ", F_t at detachment / peak = " << ft_last / ft_max);
    CHECK(prev.velocity[0] == Approx(-0.01).epsilon(1e-3));  // e = 1
    if (ratio < 0.5) {
      CHECK(wa == Approx(2.0 / 7.0 * w0).epsilon(2e-3));
      CHECK(wb == Approx(-5.0 / 7.0 * w0).epsilon(2e-3));
      CHECK(prev.velocity[1] == Approx(-2.0 / 7.0 * kR * w0).epsilon(2e-3));
      CHECK(ft_last < 5e-3 * ft_max);
    } else {
      const double theta = kPi * std::sqrt(3.5);
      CHECK(wa == Approx(w0 * (1.0 + 5.0 / 14.0 * (std::cos(theta) - 1.0))).epsilon(2e-3));
      CHECK(std::abs(wa - 2.0 / 7.0 * w0) > 0.5 * w0);  // far from the hard-sphere result
      CHECK(ft_last / ft_max == Approx(std::abs(std::sin(theta))).epsilon(2e-2));
    }
  }
}

namespace {
// Fig 2.14 set-up: head-on at +-0.01 m/s, e = 0.9, k_n = 800 N/m, euler with
// contact step dt; the contact starts a fraction `phase` into a step.
double energy_error_fig214(double dt, double phase) {
  SceneDef def;
  def.e = 0.9;
  def.kn = 800.0;
  def.dt = dt;
  def.duration = 1.0;
  def.integrator = "euler";
  const double gap = 0.02 * dt * (2.0 + phase);
  const Binary r = run_head_on(def, false, gap, 0.02);
  return (r.ke_after - 0.81 * r.ke_before) / (0.81 * r.ke_before);
}
}  // namespace

TEST_CASE("Fig 2.14: energy-balance error of a head-on collision at 2e-4 s and 1e-5 s",
          "[verification][soft-sphere][thesis]") {
  // Relative error (E_after - e^2 E_before) / (e^2 E_before). It depends on
  // where in a step the contact starts (the thesis reports one run: 1.64 % at
  // 2e-4 s, 0.05 % at 1e-5 s), so the start is swept over a step.
  const int n = 24;
  double lo[2] = {1e9, 1e9}, hi[2] = {-1e9, -1e9}, mean[2] = {0, 0}, amax[2] = {0, 0}, amin[2] = {1e9, 1e9};
  const double dts[2] = {2e-4, 1e-5};
  for (int k = 0; k < 2; ++k) {
    for (int i = 0; i < n; ++i) {
      const double err = energy_error_fig214(dts[k], (i + 0.5) / n);
      lo[k] = std::min(lo[k], err);
      hi[k] = std::max(hi[k], err);
      mean[k] += err / n;
      amax[k] = std::max(amax[k], std::abs(err));
      amin[k] = std::min(amin[k], std::abs(err));
    }
  }
  INFO("2e-4 s: error in [" << 100 * lo[0] << ", " << 100 * hi[0] << "] %, mean " << 100 * mean[0]
                            << " %, |err| >= " << 100 * amin[0] << " %");
  INFO("1e-5 s: error in [" << 100 * lo[1] << ", " << 100 * hi[1] << "] %, mean " << 100 * mean[1]
                            << " %, |err| >= " << 100 * amin[1] << " %");
  // Thesis 1.64 % lies inside the band the start phase spans at 2e-4 s
  // (dpm: -19.6 % to +28.4 %, phase mean +2.1 %); the error there is large.
  CHECK(lo[0] <= 0.0164);
  CHECK(hi[0] >= 0.0164);
  CHECK(amax[0] > 0.10);
  // At 1e-5 s dpm gives -0.23 % to +0.41 % (phase mean -0.02 %); the thesis'
  // 0.05 % lies inside that band, although |error| here never drops below
  // 0.15 % (first-order scheme: |error| ~ w dt |ln e| ~ 0.4 %).
  CHECK(lo[1] <= 0.0005);
  CHECK(hi[1] >= 0.0005);
  CHECK(amax[1] < 0.005);
  CHECK(amax[1] < amax[0] / 40.0);  // far smaller than at 2e-4 s
}

TEST_CASE("Fig 2.16: symmetric three-body collision stays symmetric", "[verification][soft-sphere][thesis]") {
  for (int dim : {2, 3}) {
    for (const char* integ : {"verlet", "euler"}) {
      SceneDef def;
      def.dim = dim;
      def.integrator = integ;
      def.e = 1.0;
      def.mu = 0.0;
      def.kn = 1000.0;
      def.height = 0.09375;
      def.dt = contact_time_eq255(1.0, 2.0 / kMass, def.kn) / 200.0;
      def.species = {SpeciesDef{"a"}, SpeciesDef{"b"}, SpeciesDef{"c"}};
      const Scene s = def.scene();
      // y0 = 3/64 m: y0 +- small offsets share one binade, so mirror images round alike
      const double y0 = 0.046875, z = dim == 3 ? 0.01 : 0.0, xb = 0.06, v0 = 0.05;
      const double xa = xb - std::sqrt(3.0) * kR - 1e-6;
      const HostParticles hp =
          bodies(s, {BodyDef{0, {xa, y0, z}, {v0, 0, 0}, {0, 0, 0}}, BodyDef{1, {xb, y0 + kR, z}, {0, 0, 0}, {0, 0, 0}},
                     BodyDef{2, {xb, y0 - kR, z}, {0, 0, 0}, {0, 0, 0}}});
      auto sim = make_simulation(s, hp, kBackend);
      const long steps = static_cast<long>(0.02 / def.dt);
      for (long i = 0; i < steps; ++i) sim->advance();
      const HostParticles p = sim->snapshot();
      const int D = dim;
      INFO(dim << "-D " << integ << ": a (" << p.velocity[0] << ", " << p.velocity[1] << "), b (" << p.velocity[D]
               << ", " << p.velocity[D + 1] << "), c (" << p.velocity[2 * D] << ", " << p.velocity[2 * D + 1] << ")");
      CHECK(p.velocity[1] == 0.0);
      CHECK(p.velocity[D] == p.velocity[2 * D]);
      CHECK(p.velocity[D + 1] == -p.velocity[2 * D + 1]);
      CHECK(p.position[D] == p.position[2 * D]);
      CHECK(p.position[D + 1] - y0 == y0 - p.position[2 * D + 1]);
      CHECK(p.velocity[D + 1] > 0.0);                          // b and c were pushed apart
      CHECK(kinetic(p) == Approx(kinetic(hp)).epsilon(1e-3));  // e = 1, mu = 0
      double px = 0;
      for (int i = 0; i < 3; ++i) px += p.mass[i] * p.velocity[i * D];
      CHECK(px == Approx(kMass * v0).epsilon(1e-12));
    }
  }
}

TEST_CASE("bouncing particle loses height as e^2 per bounce", "[verification][soft-sphere]") {
  // Energy at the apex is m g h; each wall contact keeps e^2 of the kinetic
  // energy. Soft-sphere error: gravity acting during the contact shifts the
  // rebound by ~ g / (w v_impact) ~ 2e-3 relative (w = sqrt(k_n/m)).
  for (int dim : {2, 3}) {
    for (const char* integ : {"verlet", "euler"}) {
      SceneDef def;
      def.dim = dim;
      def.integrator = integ;
      def.e = 0.9;
      def.kn = 1.0e4;
      // 50 contact steps per DT: ~150 steps per wall contact. At the default
      // 10 (30 per contact) the rebound depends on where in a step the
      // contact starts by up to ~1 % (measured 0.8077 / 0.8192 / 0.8076 for
      // three bounces, converging to 0.8099 at 100), which is the
      // soft-sphere discretisation error, not a loss of e.
      def.dt = 1e-4;
      def.substeps = 50;
      def.gravity = true;
      def.height = 0.05;
      const Scene s = def.scene();
      const double h0 = 0.02;
      const HostParticles hp = bodies(s, {BodyDef{0, {0.05, kR + h0, 0.01}, {0, 0, 0}, {0, 0, 0}}});
      auto sim = make_simulation(s, hp, kBackend);
      std::vector<double> apex{h0};
      double top = 0, prev_vy = 0;
      bool rising = false;
      while (apex.size() < 4 && sim->time() < 1.0) {
        sim->advance();
        const HostParticles p = sim->snapshot();
        const double y = p.position[1] - kR, vy = p.velocity[1];
        if (vy > 0 && y > 0) rising = true;
        if (rising) top = std::max(top, y);
        if (rising && prev_vy > 0 && vy <= 0) {
          apex.push_back(top);
          top = 0;
          rising = false;
        }
        prev_vy = vy;
      }
      REQUIRE(apex.size() == 4);
      for (int i = 1; i < 4; ++i) {
        INFO(dim << "-D " << integ << ": bounce " << i << ": h = " << apex[i] << " m, ratio " << apex[i] / apex[i - 1]);
        CHECK(apex[i] / apex[i - 1] == Approx(0.81).epsilon(5e-3));
      }
    }
  }
}

TEST_CASE("sticking oblique wall impact with beta0 = 0 leaves a (nearly) rolling sphere",
          "[verification][soft-sphere]") {
  // Hard sphere (thesis eq 2.22, beta0 = 0): u' = 0, so v_t' = v_t - 2/7 v_t = 5/7 v_t.
  // Soft sphere: beta0 = 0 is a critically damped tangential oscillator
  // (W_t = sqrt(B1 k_t) = sqrt(B2 k_n) for k_t = 2/7 k_n), so at detachment
  // theta = W_t t_c = sqrt(pi^2 + ln^2 e) and u' = u0 (1 - theta) exp(-theta):
  // the contact point slips back by 9 % of u0 and v_t' = v_t (1 - 2/7 (1 - u'/u0)).
  const double e = 0.9;
  const double theta = std::sqrt(kPi * kPi + std::log(e) * std::log(e));
  const double slip = (1.0 - theta) * std::exp(-theta);
  const double ratio_ss = 1.0 - 2.0 / 7.0 * (1.0 - slip);
  for (int dim : {2, 3}) {
    SceneDef def;
    def.dim = dim;
    def.e = e;
    def.mu = 1e3;
    def.beta0 = 0.0;
    def.kn = 1.0e4;
    def.dt = contact_time_eq255(e, 1.0 / kMass, def.kn) / 1000.0;
    const Scene s = def.scene();
    const double vt[3] = {0.3, 0.0, dim == 3 ? -0.4 : 0.0};
    const double vtm = std::sqrt(vt[0] * vt[0] + vt[2] * vt[2]);
    const HostParticles hp = bodies(s, {BodyDef{0, {0.05, kR + 1e-7, 0.01}, {vt[0], -0.5, vt[2]}, {0, 0, 0}}});
    auto sim = make_simulation(s, hp, kBackend);
    HostParticles p = hp;
    for (long i = 0; i < 5000 && !(p.position[1] > kR + 2e-7); ++i) {
      sim->advance();
      p = sim->snapshot();
    }
    const int D = dim;
    REQUIRE(p.position[1] > kR);
    double vt_after = 0;
    for (int k : {0, 2})
      if (k < D) vt_after += p.velocity[k] * vt[k] / vtm;
    INFO(dim << "-D: v_t'/v_t = " << vt_after / vtm << " (soft-sphere analytic " << ratio_ss << ", hard-sphere 5/7)");
    CHECK(p.velocity[1] == Approx(0.5 * e).epsilon(2e-3));
    CHECK(vt_after / vtm == Approx(ratio_ss).epsilon(2e-3));
    CHECK(vt_after / vtm == Approx(5.0 / 7.0).epsilon(0.04));
  }
}

TEST_CASE("settled pile at rest, overlaps below 1 % of the diameter at k_n = 1e4 N/m", "[verification][soft-sphere]") {
  // Static equilibrium: with frictionless side walls the floor carries the
  // whole weight, sum over floor contacts of k_n overlap = N m g.
  for (int dim : {2, 3}) {
    SceneDef def;
    def.dim = dim;
    def.width = dim == 2 ? 0.08 : 0.04;
    def.height = 0.1;
    def.depth = 0.02;
    def.e = 0.3;
    def.mu = 0.3;
    def.beta0 = 0.0;
    def.mu_wall = 0.0;
    def.kn = 1.0e4;
    def.dt = 1e-4;
    def.substeps = 10;
    def.gravity = true;
    def.count = dim == 2 ? 200 : 120;
    def.placement = dim == 2 ? "{ kind = \"random\", region = [0.0, 0.08, 0.0, 0.08] }"
                             : "{ kind = \"random\", region = [0.0, 0.04, 0.0, 0.05, 0.0, 0.02] }";
    const Scene s = def.scene();
    const HostParticles hp = place_particles(s);
    auto sim = make_simulation(s, hp, kBackend);
    // 0.8 s: a random pour settles at different times from seed to seed;
    // over seeds 1-8 every pile was below the speed bound from 0.8 s on in
    // 2-D and 3-D, while at 0.4 s some (3-D) piles were still moving.
    for (int i = 0; i < 8000; ++i) sim->advance();
    const Ledger l = sim->ledger();
    const HostParticles p = sim->snapshot();
    // The pile is every particle touching another one: it must be at rest.
    // The walls are frictionless (floor too), so a particle that ends up
    // alone on the floor keeps sliding: it must lie on the floor with no
    // vertical motion. How many end up alone depends on the pour (0-4 over
    // seeds 1-8); the pile must hold nearly all of them.
    double vmax = 0, floor_force = 0, lone_vy = 0;
    long lone = 0;
    for (long i = 0; i < p.size(); ++i) {
      double v2 = 0;
      for (int k = 0; k < dim; ++k) v2 += p.velocity[i * dim + k] * p.velocity[i * dim + k];
      bool touches = false;
      for (long j = 0; j < p.size() && !touches; ++j) touches = j != i && distance(p, i, j) < p.radius[i] + p.radius[j];
      if (touches) {
        vmax = std::max(vmax, std::sqrt(v2));
      } else {
        ++lone;
        lone_vy = std::max(lone_vy, std::abs(p.velocity[i * dim + 1]));
        CHECK(p.position[i * dim + 1] < p.radius[i]);  // on the floor
      }
      const double ov = p.radius[i] - p.position[i * dim + 1];
      if (ov > 0) floor_force += def.kn * ov;
    }
    CHECK(lone <= p.size() / 20);
    CHECK(lone_vy < 1e-6);
    const double weight = p.size() * kMass * 9.81;
    INFO(dim << "-D pile of " << p.size() << " (" << lone << " sliding alone): max speed " << vmax
             << " m/s, max overlap " << 100 * l.max_overlap << " % of d, floor force / weight "
             << floor_force / weight);
    CHECK(vmax < 1e-3);
    CHECK(l.max_overlap < 0.01);
    CHECK(floor_force / weight == Approx(1.0).epsilon(0.01));
  }
}

TEST_CASE("discrete-gradient integrator: elastic contacts conserve energy at every contact phase, verlet does not",
          "[verification][soft-sphere][discrete-gradient]") {
  // Head-on elastic smooth pair and wall impact at 21 steps per contact
  // (k_n = 1e4 N/m, DT_contact = 1e-5 s as the default scene), the contact
  // starting at 12 phases within a step. The kinetic energy after the
  // contact must equal the kinetic energy before it: the independent value.
  // Verlet's error depends on the phase (~(w dt)^2 / 8 = 0.3 % bound); the
  // discrete gradient makes the spring's work over every step exactly
  // -dU, so only the iteration tolerance (1e-10) and round-off remain.
  for (bool wall : {false, true}) {
    double worst[2] = {0, 0};
    for (int k = 0; k < 2; ++k) {
      for (int i = 0; i < 12; ++i) {
        SceneDef def;
        def.kn = 1e4;
        def.dt = 1e-5;
        def.integrator = k == 0 ? "verlet" : "discrete-gradient";
        const Binary r = run_head_on(def, wall, 0.5 * 1e-5 * (2.0 + (i + 0.5) / 12), 0.5);
        worst[k] = std::max(worst[k], std::abs(r.ke_after - r.ke_before) / r.ke_before);
        if (k == 1) {
          // the contact itself is the analytic one (eq 2.55, e = 1): the
          // mid-point rule is second order, 21 steps per contact
          const double tc = contact_time_eq255(1.0, wall ? 1.0 / kMass : 2.0 / kMass, def.kn);
          CHECK(r.t_contact == Approx(tc).epsilon(5e-3));
          CHECK(r.restitution == Approx(1.0).epsilon(1e-9));
        }
      }
    }
    INFO((wall ? "wall" : "pair") << ": worst |dE|/E verlet " << worst[0] << ", discrete-gradient " << worst[1]);
    CHECK(worst[0] > 1e-4);  // verlet: the contact-phase error the scheme removes
    CHECK(worst[1] < 1e-9);
  }
}

TEST_CASE("discrete-gradient integrator: dissipative contacts rebound with e and the dash-pot's work is the loss",
          "[verification][soft-sphere][discrete-gradient]") {
  // e = 0.9 head-on at 1000 steps per contact: the rebound ratio is e (eq
  // 2.56) to the first-order error of the dash-pot in time, as for the other
  // integrators, and the contact time is eq 2.55.
  for (bool wall : {false, true}) {
    SceneDef def;
    def.e = 0.9;
    def.dt = 0.37e-5;
    def.kn = 800.0;
    def.integrator = "discrete-gradient";
    const double b2 = wall ? 1.0 / kMass : 2.0 / kMass;
    const double tc = contact_time_eq255(0.9, b2, def.kn);
    def.dt = tc / 1000.0;
    const Binary r = run_head_on(def, wall, 0.37 * 0.02 * def.dt, 0.02);
    INFO((wall ? "wall" : "pair"));
    CHECK(r.t_contact == Approx(tc).epsilon(1e-3));
    CHECK(std::log(r.restitution) ==
          Approx(std::log(0.9)).epsilon(1.5 * std::sqrt(kPi * kPi + std::log(0.9) * std::log(0.9)) / 1000.0));
  }
}
