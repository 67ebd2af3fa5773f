// The linear spring/dash-pot law (kernels/laws/soft_sphere.hpp, thesis ch. 2
// §3) against analytic values: contact time (eq 2.55), normal restitution
// (eq 2.56-2.57), tangential restitution of sticking contacts (eqs 2.58-2.60),
// the Coulomb slider (eqs 2.49-2.50) and the mirror symmetry that the full
// neighbour list relies on.
//
// The collisions here are integrated by a tiny host loop that calls the law
// exactly as the contact sweep does (normal from a to b, relative velocity by
// eq 2.41, history updated in place, b evaluated from its own side), at a
// step of 1/100000 of the contact time, so that the integration error (first
// order, ~ omega dt |ln e|) stays below 1e-4 and the comparison is with the
// law itself. Every reference value is computed here from the thesis
// formulas, never taken from the library.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>

#include "kernels/laws/soft_sphere.hpp"

using namespace dpm;

namespace {

constexpr double kPi = 3.14159265358979323846;

// eq 2.55, written out independently of the library
double contact_time_eq255(double e, double b2, double kn) {
  const double l = e > 0.0 ? std::log(e) : 0.0;
  return std::sqrt((kPi * kPi + l * l) / (b2 * kn));
}

// eq 2.59: k_t that makes the tangential contact time equal the normal one
double kt_eq259(double e, double beta0, double kn) {
  const double le = std::log(e), lb = std::log(beta0);
  return 2.0 / 7.0 * (kPi * kPi + lb * lb) / (kPi * kPi + le * le) * kn;
}

template <int D>
struct Body {
  Vec<D> x, v;
  Spin<D> w;
  double m, r;
  double inertia() const { return 0.4 * m * r * r; }  // eq 2.8, solid sphere
};

template <int D>
Vec<D> unit(std::initializer_list<double> c) {
  Vec<D> v;
  int k = 0;
  for (double x : c) v[k++] = x;
  const double l = std::sqrt(dot(v, v));
  return (1.0 / l) * v;
}

// Result of one integrated contact.
template <int D>
struct Outcome {
  double t_start = 0, t_end = -1;  // contact start (analytic) and end (interpolated)
  Vec<D> u0, u_end;                // relative contact-point velocity before / at detachment (tangential part)
  double vn0 = 0, vn_end = 0;      // relative normal velocity (v_ab . n) before / after
  bool ever_slid = false;
  double max_slide_err = 0;               // max | |F_t| - mu |F_n| | / (mu |F_n|) over sliding steps
  bool mirror_exact = true;               // F from b's side == -F from a's side at every step
  double max_ft = 0, ft_end = 0;          // |F_t| peak and at the last step in contact
  double overlap_end = 0;                 // overlap when the integration stopped
  double spring_max = 0, spring_end = 0;  // k_t |xi|: peak and at the last step in contact
  long steps_in_contact = 0, steps_sliding = 0;
};

// Integrates a and b (b == nullptr: a wall, normal n_wall from a into it,
// wall surface at distance `wall_gap0` from a's surface at t = 0).
// Symplectic Euler as in thesis eqs 2.36-2.38 with a tiny step.
template <int D>
Outcome<D> collide(const SoftSphereParams& p, Body<D> a, Body<D>* b_in, const Vec<D>& n_wall, double wall_gap0,
                   double dt, double t_max) {
  Outcome<D> o;
  Body<D> b = b_in ? *b_in : a;
  const bool wall = b_in == nullptr;
  double wall_gap = wall_gap0;  // surface gap to the wall, tracked along n_wall
  Vec<D> xi_a = Vec<D>::zero(), xi_b = Vec<D>::zero();
  auto geometry = [&](Vec<D>& n, double& overlap) {
    if (wall) {
      n = n_wall;
      overlap = -wall_gap;
    } else {
      const Vec<D> d = b.x - a.x;
      const double dist = std::sqrt(dot(d, d));
      n = (1.0 / dist) * d;
      overlap = a.r + b.r - dist;
    }
  };
  auto rel_velocity = [&](const Vec<D>& n) {
    if (wall) return a.v + cross(a.r * a.w, n);
    return (a.v - b.v) + cross(a.r * a.w + b.r * b.w, n);  // eq 2.41
  };
  Vec<D> n;
  double ov;
  geometry(n, ov);
  {
    const Vec<D> vab = rel_velocity(n);
    o.vn0 = dot(vab, n);
    o.u0 = vab - o.vn0 * n;
    o.t_start = -ov / o.vn0;  // constant velocities until contact
  }
  const double m_eff = wall ? a.m : a.m * b.m / (a.m + b.m);  // 1 / B2, eq 2.16
  bool touched = false;
  double prev_ov = ov, t = 0.0;
  while (t < t_max) {
    geometry(n, ov);
    if (ov > 0.0) {
      touched = true;
      const Vec<D> vab = rel_velocity(n);
      const ContactForce<D> fa = soft_sphere_contact<D>(p, n, ov, vab, m_eff, a.r, dt, xi_a);
      const Vec<D> fn = dot(fa.force, n) * n;
      const Vec<D> ft = fa.force - fn;
      const double ftm = std::sqrt(dot(ft, ft));
      o.max_ft = std::max(o.max_ft, ftm);
      o.ft_end = ftm;
      if (fa.sliding) {
        o.ever_slid = true;
        const double lim = p.friction * std::sqrt(dot(fn, fn));
        o.max_slide_err = std::max(o.max_slide_err, std::abs(ftm - lim) / lim);
      }
      ++o.steps_in_contact;
      if (fa.sliding) ++o.steps_sliding;
      const double spring = p.tangential_stiffness * std::sqrt(dot(xi_a, xi_a));
      o.spring_max = std::max(o.spring_max, spring);
      o.spring_end = spring;
      if (!wall) {
        // b evaluated from its own side, as the full neighbour list does:
        // n_ba = -n, v_ba = -v_ab, its own history xi_b
        const ContactForce<D> fb = soft_sphere_contact<D>(p, -n, ov, -vab, m_eff, b.r, dt, xi_b);
        for (int k = 0; k < D; ++k)
          if (fb.force[k] != -fa.force[k]) o.mirror_exact = false;
        b.v = b.v + (dt / b.m) * fb.force;
        b.w = b.w + (dt / b.inertia()) * fb.torque;
      }
      a.v = a.v + (dt / a.m) * fa.force;
      a.w = a.w + (dt / a.inertia()) * fa.torque;
    } else {
      xi_a = Vec<D>::zero();
      xi_b = Vec<D>::zero();
      if (touched) {
        // detached during the last drift: interpolate the zero crossing
        o.t_end = t - dt * ov / (ov - prev_ov);
        break;
      }
    }
    prev_ov = ov;
    const Vec<D> v_along = a.v;
    a.x = a.x + dt * a.v;
    if (wall) wall_gap -= dt * dot(v_along, n_wall);
    else b.x = b.x + dt * b.v;
    t += dt;
  }
  geometry(n, ov);
  o.overlap_end = ov;
  const Vec<D> vab = rel_velocity(n);
  o.vn_end = dot(vab, n);
  o.u_end = vab - o.vn_end * n;
  return o;
}

// 4 mm aluminium, the particles of the thesis' chapter 2 examples
constexpr double kRho = 2700.0, kDiam = 4e-3;
const double kMass = kRho * kPi / 6.0 * kDiam * kDiam * kDiam;

template <int D>
Body<D> sphere(const Vec<D>& x, const Vec<D>& v, double m = kMass, double r = 0.5 * kDiam) {
  Body<D> b;
  b.x = x;
  b.v = v;
  b.w = Spin<D>::zero();
  b.m = m;
  b.r = r;
  return b;
}

// Head-on pair collision along direction `n` (a -> b), relative speed 0.02 m/s.
template <int D>
Outcome<D> head_on_pair(double e, double kn, double mass_ratio, const Vec<D>& n) {
  const SoftSphereParams p = make_soft_sphere_params(e, 0.0, 0.0, kn, 2.0 / 7.0 * kn);
  const double mb = mass_ratio * kMass;
  const double b2 = 1.0 / kMass + 1.0 / mb;
  const double tc = contact_time_eq255(e > 0 ? e : 1.0, b2, kn);
  const double dt = tc / 100000.0;
  Body<D> a = sphere<D>(Vec<D>::zero(), 0.01 * n);
  Body<D> b = sphere<D>((kDiam + 0.3 * 0.02 * dt) * n, -0.01 * n, mb);
  return collide<D>(p, a, &b, n, 0.0, dt, e > 0 ? 10.0 * tc : 20.0 * tc);
}

template <int D>
Outcome<D> head_on_wall(double e, double kn, const Vec<D>& n) {
  const SoftSphereParams p = make_soft_sphere_params(e, 0.0, 0.0, kn, 2.0 / 7.0 * kn);
  const double tc = contact_time_eq255(e > 0 ? e : 1.0, 1.0 / kMass, kn);
  const double dt = tc / 100000.0;
  Body<D> a = sphere<D>(Vec<D>::zero(), 0.5 * n);
  return collide<D>(p, a, nullptr, n, 0.3 * 0.5 * dt, dt, e > 0 ? 10.0 * tc : 20.0 * tc);
}

// The integration error of the damped oscillator sits in the exponent,
// e_measured = exp((1 + eps) ln e), so the rebound ratio is compared in log
// space (first order in dt: eps < 1e-4 at 1e5 steps per contact even for e = 0.01, where zeta = 0.83); e = 1 to 1e-6.
#define CHECK_REBOUND(measured, e)                                  \
  do {                                                              \
    const double m_ = (measured), e_ = (e);                         \
    if (e_ == 1.0) CHECK(m_ == Approx(1.0).margin(1e-6));           \
    else CHECK(std::log(m_) == Approx(std::log(e_)).epsilon(1e-4)); \
  } while (0)

}  // namespace

TEST_CASE("law: damping and contact-time helpers follow eqs 2.55-2.57", "[law][soft-sphere]") {
  const double kn = 800.0, m_eff = 0.5 * kMass;
  // thesis §4.3: 4 mm aluminium pair, k = 800 N/m, e = 0.9: 7.47e-4 s
  CHECK(normal_contact_time(0.9, 2.0 / kMass, kn) == Approx(7.47e-4).epsilon(1e-3));
  CHECK(contact_time_eq255(0.9, 2.0 / kMass, kn) == Approx(7.47e-4).epsilon(1e-3));
  for (double e : {0.05, 0.5, 0.9, 0.99}) {
    const double tc = contact_time_eq255(e, 1.0 / m_eff, kn);
    const double eta_eq256 = -2.0 * std::log(e) / ((1.0 / m_eff) * tc);
    CHECK(normal_damping_factor(e, kn) * std::sqrt(m_eff) == Approx(eta_eq256).epsilon(1e-12));
  }
  CHECK(normal_damping_factor(0.0, kn) * std::sqrt(m_eff) == Approx(2.0 * std::sqrt(kn * m_eff)));  // eq 2.57
  CHECK(normal_damping_factor(1.0, kn) == 0.0);
  // eq 2.60 with B1 = 7/2 B2
  const double b1 = 3.5 / m_eff, kt = 2.0 / 7.0 * kn;
  for (double b0 : {0.1, 0.5, 0.9}) {
    const double l = std::log(b0);
    const double tct = std::sqrt((kPi * kPi + l * l) / (b1 * kt));  // eq 2.58
    CHECK(tangential_damping_factor(b0, kt) * std::sqrt(m_eff) == Approx(-2.0 * l / (b1 * tct)).epsilon(1e-12));
  }
}

TEST_CASE("law: head-on pair of equal particles, contact time eq 2.55 (B2 = 2/m) and rebound e", "[law][soft-sphere]") {
  const double kn = 800.0;
  for (double e : {1.0, 0.9, 0.5, 0.1, 0.01}) {
    INFO("e = " << e);
    const Outcome<2> o = head_on_pair<2>(e, kn, 1.0, unit<2>({1.0, 0.0}));
    const double tc = contact_time_eq255(e, 2.0 / kMass, kn);
    CHECK(o.t_end - o.t_start == Approx(tc).epsilon(2e-4));
    CHECK_REBOUND(-o.vn_end / o.vn0, e);
    CHECK(o.mirror_exact);
  }
}

TEST_CASE("law: head-on pair of unequal masses uses B2 = 1/m_a + 1/m_b", "[law][soft-sphere]") {
  const double kn = 1000.0;
  for (double ratio : {3.0, 0.2}) {
    for (double e : {1.0, 0.7, 0.05}) {
      INFO("m_b/m_a = " << ratio << ", e = " << e);
      const Outcome<2> o = head_on_pair<2>(e, kn, ratio, unit<2>({1.0, 0.0}));
      const double b2 = 1.0 / kMass + 1.0 / (ratio * kMass);
      CHECK(o.t_end - o.t_start == Approx(contact_time_eq255(e, b2, kn)).epsilon(2e-4));
      CHECK_REBOUND(-o.vn_end / o.vn0, e);
      // the equal-mass time would be clearly different
      CHECK(std::abs(o.t_end - o.t_start - contact_time_eq255(e, 2.0 / kMass, kn)) >
            0.05 * contact_time_eq255(e, b2, kn));
    }
  }
}

TEST_CASE("law: particle-wall contact uses B2 = 1/m", "[law][soft-sphere]") {
  const double kn = 1.0e4;
  for (double e : {1.0, 0.9, 0.5, 0.01}) {
    INFO("e = " << e);
    const Outcome<2> o = head_on_wall<2>(e, kn, unit<2>({0.0, -1.0}));
    CHECK(o.t_end - o.t_start == Approx(contact_time_eq255(e, 1.0 / kMass, kn)).epsilon(2e-4));
    CHECK_REBOUND(-o.vn_end / o.vn0, e);
  }
}

TEST_CASE("law: 3-D head-on contacts along an oblique axis", "[law][soft-sphere][3d]") {
  const Vec<3> n = unit<3>({1.0, 2.0, -2.0});
  for (double e : {1.0, 0.8, 0.02}) {
    INFO("e = " << e);
    const Outcome<3> pair = head_on_pair<3>(e, 800.0, 2.0, n);
    CHECK(pair.t_end - pair.t_start == Approx(contact_time_eq255(e, 1.0 / kMass + 0.5 / kMass, 800.0)).epsilon(2e-4));
    CHECK_REBOUND(-pair.vn_end / pair.vn0, e);
    CHECK(pair.mirror_exact);
    CHECK(std::sqrt(dot(pair.u_end, pair.u_end)) < 1e-12);  // head-on stays head-on
    const Outcome<3> wall = head_on_wall<3>(e, 1.0e4, n);
    CHECK(wall.t_end - wall.t_start == Approx(contact_time_eq255(e, 1.0 / kMass, 1.0e4)).epsilon(2e-4));
    CHECK_REBOUND(-wall.vn_end / wall.vn0, e);
  }
}

TEST_CASE("law: e = 0 is critically damped, the contact never rebounds", "[law][soft-sphere]") {
  // eq 2.57: x_n = v0 t exp(-w t) > 0 for all t (w = sqrt(B2 k_n)); the
  // relative normal velocity v0 (1 - w t) exp(-w t) turns once and decays
  // without ever reaching a separating speed. Checked up to w t = 8, where
  // the overlap (1e-9 m) is still far above round-off of the positions.
  const double kn = 800.0;
  const double w = std::sqrt(2.0 / kMass * kn);
  const SoftSphereParams p = make_soft_sphere_params(0.0, 0.0, 0.0, kn, 2.0 / 7.0 * kn);
  const double dt = kPi / w / 100000.0;
  Body<2> a = sphere<2>(Vec<2>::zero(), Vec<2>{{0.01, 0.0}});
  Body<2> b = sphere<2>(Vec<2>{{kDiam, 0.0}}, Vec<2>{{-0.01, 0.0}});  // touching at t = 0
  const Outcome<2> o = collide<2>(p, a, &b, Vec<2>::zero(), 0.0, dt, 8.0 / w);
  CHECK(o.t_end < 0.0);  // never detached
  const double v0 = 0.02, wt = 8.0;
  CHECK(o.overlap_end == Approx(v0 / w * wt * std::exp(-wt)).epsilon(2e-3));
  CHECK(o.vn_end / o.vn0 == Approx((1.0 - wt) * std::exp(-wt)).epsilon(2e-3));
  // wall, B2 = 1/m
  const double ww = std::sqrt(1.0e4 / kMass);
  const SoftSphereParams pw = make_soft_sphere_params(0.0, 0.0, 0.0, 1.0e4, 2.0 / 7.0 * 1.0e4);
  const Outcome<2> ow = collide<2>(pw, sphere<2>(Vec<2>::zero(), Vec<2>{{0.0, -0.5}}), nullptr, unit<2>({0.0, -1.0}),
                                   0.0, kPi / ww / 100000.0, 8.0 / ww);
  CHECK(ow.t_end < 0.0);
  CHECK(ow.overlap_end == Approx(0.5 / ww * wt * std::exp(-wt)).epsilon(2e-3));
}

TEST_CASE("law: sticking contacts with k_t by eq 2.59 restore the contact-point velocity as -beta0 u0",
          "[law][soft-sphere]") {
  // Particle-wall, spinning sphere plus tangential translation, mu large.
  // With the tangential contact time (eq 2.58) equal to the normal one, the
  // tangential spring is back at xi = 0 at detachment with u = -beta0 u0.
  const double kn = 1.0e4;
  struct Case {
    double e, beta0;
    bool by_eq259;
  };
  for (Case c : {Case{1.0, 1.0, false}, Case{0.9, 0.9, false}, Case{0.5, 0.5, false}, Case{0.9, 0.4, true},
                 Case{0.6, 0.95, true}, Case{0.95, 0.2, true}}) {
    INFO("e = " << c.e << ", beta0 = " << c.beta0 << (c.by_eq259 ? " (k_t by eq 2.59)" : " (k_t = 2/7 k_n)"));
    const double kt = c.by_eq259 ? kt_eq259(c.e, c.beta0, kn) : 2.0 / 7.0 * kn;
    const SoftSphereParams p = make_soft_sphere_params(c.e, 1e6, c.beta0, kn, kt);
    const double tc = contact_time_eq255(c.e, 1.0 / kMass, kn);
    const double dt = tc / 100000.0;
    {  // 2-D: floor below (n = -y), moving +x, spinning
      Body<2> a = sphere<2>(Vec<2>::zero(), Vec<2>{{0.05, -0.3}});
      a.w[0] = 20.0;
      const Outcome<2> o = collide<2>(p, a, nullptr, unit<2>({0.0, -1.0}), 0.3 * 0.3 * dt, dt, 10 * tc);
      CHECK_FALSE(o.ever_slid);
      CHECK(o.t_end - o.t_start == Approx(tc).epsilon(2e-4));
      CHECK(-o.vn_end / o.vn0 == Approx(c.e).epsilon(2e-4));
      CHECK(-o.u_end[0] / o.u0[0] == Approx(c.beta0).epsilon(5e-4).margin(2e-4));
      CHECK(o.spring_end < 2e-3 * o.spring_max);  // spring unloaded at detachment (xi back to 0)
    }
    {  // 3-D: oblique normal, slip in two tangential directions
      const Vec<3> n = unit<3>({0.3, -1.0, 0.2});
      Body<3> a = sphere<3>(Vec<3>::zero(), 0.3 * n + Vec<3>{{0.04, 0.0, -0.03}});
      a.w = Vec<3>{{5.0, -7.0, 12.0}};
      const Outcome<3> o = collide<3>(p, a, nullptr, n, 0.3 * 0.3 * dt, dt, 10 * tc);
      CHECK_FALSE(o.ever_slid);
      CHECK(-o.vn_end / o.vn0 == Approx(c.e).epsilon(2e-4));
      const double u02 = dot(o.u0, o.u0);
      CHECK(-dot(o.u_end, o.u0) / u02 == Approx(c.beta0).epsilon(5e-4).margin(2e-4));
      const Vec<3> perp = o.u_end - (dot(o.u_end, o.u0) / u02) * o.u0;
      CHECK(std::sqrt(dot(perp, perp)) < 1e-3 * std::sqrt(u02));
    }
  }
}

TEST_CASE("law: sticking pair contact, beta0 = e with k_t = 2/7 k_n, unequal masses", "[law][soft-sphere]") {
  // B1 = 7/2 B2 holds for any two solid spheres, so the default k_t makes the
  // tangential and normal contact times equal whenever beta0 = e.
  const double kn = 1000.0;
  for (double e : {1.0, 0.8, 0.3}) {
    INFO("e = beta0 = " << e);
    const SoftSphereParams p = make_soft_sphere_params(e, 1e6, e, kn, 2.0 / 7.0 * kn);
    const double mb = 2.5 * kMass;
    const double tc = contact_time_eq255(e, 1.0 / kMass + 1.0 / mb, kn);
    const double dt = tc / 100000.0;
    Body<2> a = sphere<2>(Vec<2>::zero(), Vec<2>{{0.01, 0.0}});
    a.w[0] = 1.0;
    Body<2> b = sphere<2>(Vec<2>{{kDiam + 0.3 * 0.02 * dt, 0.0}}, Vec<2>{{-0.01, 0.0}}, mb);
    const Outcome<2> o = collide<2>(p, a, &b, Vec<2>::zero(), 0.0, dt, 10 * tc);
    CHECK_FALSE(o.ever_slid);
    CHECK(o.mirror_exact);
    CHECK(-o.vn_end / o.vn0 == Approx(e).epsilon(2e-4));
    // the normal rotates by ~1e-4 rad while the contact point slips: 1e-3
    CHECK(-o.u_end[1] / o.u0[1] == Approx(e).epsilon(1e-3));
  }
}

TEST_CASE("law: the slider limits |F_t| to mu |F_n| (eqs 2.49-2.50)", "[law][soft-sphere]") {
  const double kn = 1.0e4, mu = 0.3, m_eff = kMass;
  const SoftSphereParams p = make_soft_sphere_params(0.7, mu, 0.4, kn, 2.0 / 7.0 * kn);
  SECTION("direct evaluations in 2-D and 3-D") {
    const Vec<2> n2 = unit<2>({0.6, -0.8});
    // fast slip: trial force far above the limit
    Vec<2> xi2 = Vec<2>::zero();
    const Vec<2> v2 = Vec<2>{{0.8, 0.6}} + (-0.1) * n2;  // slip along the tangent, approaching
    const ContactForce<2> c2 = soft_sphere_contact<2>(p, n2, 1e-6, v2, m_eff, 2e-3, 1e-6, xi2);
    REQUIRE(c2.sliding);
    const Vec<2> fn2 = dot(c2.force, n2) * n2, ft2 = c2.force - fn2;
    CHECK(std::sqrt(dot(ft2, ft2)) == Approx(mu * std::sqrt(dot(fn2, fn2))).epsilon(1e-13));
    CHECK(dot(ft2, v2 - dot(v2, n2) * n2) < 0.0);                                          // opposes the slip
    CHECK(std::sqrt(dot(xi2, xi2)) * kn * 2.0 / 7.0 == Approx(std::sqrt(dot(ft2, ft2))));  // spring holds F_t
    // slow slip: below the limit the trial force is returned unchanged
    Vec<2> xi_s = Vec<2>::zero();
    const Vec<2> vs = Vec<2>{{0.8e-4, 0.6e-4}} + (-0.1) * n2;
    const ContactForce<2> cs = soft_sphere_contact<2>(p, n2, 1e-6, vs, m_eff, 2e-3, 1e-6, xi_s);
    CHECK_FALSE(cs.sliding);
    const Vec<2> vts = vs - dot(vs, n2) * n2;
    const Vec<2> ft_trial = (-p.tangential_stiffness) * xi_s - (p.tangential_damping_factor * std::sqrt(m_eff)) * vts;
    const Vec<2> fns = dot(cs.force, n2) * n2;
    CHECK(std::sqrt(dot(cs.force - fns - ft_trial, cs.force - fns - ft_trial)) <=
          1e-13 * std::sqrt(dot(cs.force, cs.force)));

    const Vec<3> n3 = unit<3>({1.0, -2.0, 0.5});
    Vec<3> xi3{{1e-7, 2e-7, -1e-7}};
    const Vec<3> v3{{0.5, 0.1, -0.4}};
    const ContactForce<3> c3 = soft_sphere_contact<3>(p, n3, 2e-6, v3, m_eff, 2e-3, 1e-6, xi3);
    REQUIRE(c3.sliding);
    const Vec<3> fn3 = dot(c3.force, n3) * n3, ft3 = c3.force - fn3;
    CHECK(std::sqrt(dot(ft3, ft3)) == Approx(mu * std::sqrt(dot(fn3, fn3))).epsilon(1e-13));
    CHECK(std::abs(dot(xi3, n3)) < 1e-14 * std::sqrt(dot(xi3, xi3)));  // history in the tangent plane
  }
  SECTION("a loaded spring whose slip reverses slides against the new slip (eq 2.50)") {
    // The spring holds the load of a forward slip (xi along +x: its pull
    // -k_t xi points backwards), and the contact point now slips backwards.
    // The trial force (eq 2.48) is dominated by the spring and points
    // backwards too, along the slip; eq 2.50 gives -mu |F_n| t with
    // t = v_t / |v_t| (eq 2.44): forwards, against the slip.
    const Vec<2> n = unit<2>({0.0, -1.0});  // a floor below
    Vec<2> xi{{1e-4, 0.0}};
    const Vec<2> v{{-1e-3, -0.01}};  // slipping backwards, approaching
    const ContactForce<2> c = soft_sphere_contact<2>(p, n, 1e-6, v, m_eff, 2e-3, 1e-6, xi);
    REQUIRE(c.sliding);
    const Vec<2> fn = dot(c.force, n) * n, ft = c.force - fn;
    const double fn_mag = std::sqrt(dot(fn, fn));
    CHECK(ft[0] == Approx(mu * fn_mag).epsilon(1e-13));  // forwards, |F_t| = mu |F_n|
    CHECK(ft[1] == 0.0);
    CHECK(xi[0] == Approx(-ft[0] / p.tangential_stiffness).epsilon(1e-13));  // the spring carries F_t
    CHECK(xi[1] == 0.0);
    // no slip at all (the normal load dropped under a loaded spring): the
    // slider holds against the spring's pull
    Vec<2> xi0{{1e-4, 0.0}};
    const ContactForce<2> c0 = soft_sphere_contact<2>(p, n, 1e-6, Vec<2>{{0.0, -0.01}}, m_eff, 2e-3, 1e-6, xi0);
    REQUIRE(c0.sliding);
    CHECK(c0.force[0] < 0.0);
    CHECK(-c0.force[0] == Approx(mu * std::abs(c0.force[1])).epsilon(1e-13));
  }
  SECTION("an oblique wall impact slides throughout with |F_t| = mu |F_n| at every step") {
    const double tc = contact_time_eq255(0.7, 1.0 / kMass, kn);
    const double dt = tc / 100000.0;
    Body<2> a = sphere<2>(Vec<2>::zero(), Vec<2>{{1.0, -0.2}});
    const Outcome<2> o = collide<2>(p, a, nullptr, unit<2>({0.0, -1.0}), 0.3 * 0.2 * dt, dt, 10 * tc);
    CHECK(o.ever_slid);
    CHECK(o.steps_sliding == o.steps_in_contact);
    CHECK(o.max_slide_err < 1e-12);
    CHECK(o.u_end[0] > 0.0);                                // still slipping forwards at detachment
    CHECK(-o.vn_end / o.vn0 == Approx(0.7).epsilon(2e-4));  // friction does not touch the normal law
  }
}

namespace {
std::uint64_t lcg_state = 0x9E3779B97F4A7C15ULL;
double lcg() {  // deterministic uniform in [-1, 1)
  lcg_state = lcg_state * 6364136223846793005ULL + 1442695040888963407ULL;
  return static_cast<double>(lcg_state >> 11) * 0x1.0p-52 - 1.0;
}
template <int D>
Vec<D> random_vec(double scale) {
  Vec<D> v;
  for (int k = 0; k < D; ++k) v[k] = scale * lcg();
  return v;
}
template <int D>
bool bit_equal(const Vec<D>& a, const Vec<D>& b) {
  return std::memcmp(a.c, b.c, sizeof(a.c)) == 0;
}

template <int D>
void check_mirror(int trials) {
  int sliding = 0, sticking = 0;
  for (int t = 0; t < trials; ++t) {
    const double mu = (t % 3 == 0) ? 0.0 : 0.5 * (1.0 + lcg());
    const SoftSphereParams p = make_soft_sphere_params(0.5 * (1.0 + lcg()), mu, 0.5 * (1.0 + lcg()),
                                                       1e3 * (2.0 + lcg()), 300.0 * (2.0 + lcg()));
    Vec<D> n = random_vec<D>(1.0);
    n = (1.0 / std::sqrt(dot(n, n))) * n;
    const double ov = 1e-6 * (1.5 + lcg());
    const Vec<D> v = random_vec<D>(t % 2 ? 1e-3 : 1.0);
    const Vec<D> xi0 = random_vec<D>(1e-6);  // not in the tangent plane: exercises the projection
    const double m_eff = 1e-4 * (1.5 + lcg()), ra = 2e-3, dt = 1e-6;
    Vec<D> xi_ab = xi0, xi_ba = -xi0;
    const ContactForce<D> ab = soft_sphere_contact<D>(p, n, ov, v, m_eff, ra, dt, xi_ab);
    const ContactForce<D> ba = soft_sphere_contact<D>(p, -n, ov, -v, m_eff, ra, dt, xi_ba);
    INFO("trial " << t);
    CHECK(bit_equal(ba.force, -ab.force));
    CHECK(bit_equal(xi_ba, -xi_ab));
    CHECK(ba.sliding == ab.sliding);
    // equal radii: the same torque on both (friction spins both the same way)
    CHECK(bit_equal(ba.torque, ab.torque));
    (ab.sliding ? sliding : sticking)++;
  }
  CHECK(sliding > trials / 10);
  CHECK(sticking > trials / 10);
}
}  // namespace

TEST_CASE("law: evaluated from b's side (n -> -n, xi -> -xi, v_ab -> -v_ab) the force negates bitwise",
          "[law][soft-sphere]") {
  check_mirror<2>(500);
  check_mirror<3>(500);
}
