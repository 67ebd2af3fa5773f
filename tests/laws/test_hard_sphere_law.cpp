// The hard-sphere collision law and collision-time prediction
// (kernels/laws/hard_sphere.hpp, thesis ch. 2 §2, eqs 2.1-2.32 and the Psi
// relations of §2.5) against values computed here, independently of the
// library: closed forms derived by hand for each case, conservation laws,
// the thesis' piecewise Psi line (eqs 2.64-2.65) and brute-force time
// marching of the free flight.
//
// The contact-point velocity is recomputed here in the thesis' own notation
// (eq 2.11, normal n_th from b to a, eq 2.1), so the tests also check that the
// code's a-to-b convention describes the same physics.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <initializer_list>
#include <random>

#include "kernels/common/integrate.hpp"
#include "kernels/laws/hard_sphere.hpp"
#include "kernels/laws/hard_sphere_prediction.hpp"
#include "kernels/laws/soft_sphere.hpp"

using namespace dpm;

namespace {

// ---------------------------------------------------------------- helpers

template <int D>
Vec<D> make(std::initializer_list<double> c) {
  Vec<D> v = Vec<D>::zero();
  int k = 0;
  for (double x : c)
    if (k < D) v[k++] = x;  // a 3-D literal serves the 2-D case too
  return v;
}
template <int D>
double norm(const Vec<D>& a) {
  return std::sqrt(dot(a, a));
}
template <int D>
Vec<D> unit(const Vec<D>& a) {
  return (1.0 / norm(a)) * a;
}
template <int D>
double dist(const Vec<D>& a, const Vec<D>& b) {
  return norm(a - b);
}

// w x r written out here (not taken from vec.hpp).
Vec<2> wx(const Vec<1>& w, const Vec<2>& r) { return make<2>({-w[0] * r[1], w[0] * r[0]}); }
Vec<3> wx(const Vec<3>& w, const Vec<3>& r) {
  return make<3>({w[1] * r[2] - w[2] * r[1], w[2] * r[0] - w[0] * r[2], w[0] * r[1] - w[1] * r[0]});
}
// r x p as an angular quantity.
Vec<1> rx(const Vec<2>& r, const Vec<2>& p) { return make<1>({r[0] * p[1] - r[1] * p[0]}); }
Vec<3> rx(const Vec<3>& r, const Vec<3>& p) { return wx(r, p); }

template <int D>
struct Body {
  Vec<D> x, v;
  Spin<D> w;
  double m, R;
  double inertia() const { return 0.4 * m * R * R; }  // eq 2.8
  double kinetic() const { return 0.5 * m * dot(v, v) + 0.5 * inertia() * dot(w, w); }
};

template <int D>
Body<D> body(double m, double R, const Vec<D>& x, const Vec<D>& v, const Spin<D>& w) {
  Body<D> b;
  b.m = m;
  b.R = R;
  b.x = x;
  b.v = v;
  b.w = w;
  return b;
}

// Thesis eq 2.1 and 2.11: n_th from b to a, contact-point velocity of a
// relative to b.
template <int D>
Vec<D> contact_velocity(const Body<D>& a, const Body<D>& b) {
  const Vec<D> n_th = unit(a.x - b.x);
  return (a.v - wx(a.w, a.R * n_th)) - (b.v + wx(b.w, b.R * n_th));
}
// The same against a wall at rest; `into` is the unit normal from a into it.
template <int D>
Vec<D> contact_velocity_wall(const Body<D>& a, const Vec<D>& into) {
  return a.v + wx(a.w, a.R * into);
}

template <int D>
HardSphereImpulse<D> collide(const HardSphereParams& p, Body<D>& a, Body<D>& b) {
  const Vec<D> n = unit(b.x - a.x);
  return hard_sphere_collide<D>(p, n, solid_sphere(a.m, a.R), a.v, a.w, solid_sphere(b.m, b.R), b.v, b.w);
}
template <int D>
HardSphereImpulse<D> collide_wall(const HardSphereParams& p, Body<D>& a, const Vec<D>& into) {
  return hard_sphere_collide_wall<D>(p, into, solid_sphere(a.m, a.R), a.v, a.w);
}

HardSphereParams params(double e, double mu, double beta0) {
  HardSphereParams p;
  p.restitution = e;
  p.friction = mu;
  p.tangential_restitution = beta0;
  return p;
}

// A proper rotation (Rodrigues), to put a planar case into a plane that is
// not aligned with the axes.
struct Rotation {
  double q[3][3];
  Vec<3> operator()(const Vec<3>& a) const {
    Vec<3> r;
    for (int i = 0; i < 3; ++i) r[i] = q[i][0] * a[0] + q[i][1] * a[1] + q[i][2] * a[2];
    return r;
  }
};
Rotation rotation(Vec<3> axis, double angle) {
  axis = unit(axis);
  const double c = std::cos(angle), s = std::sin(angle), k = 1.0 - c;
  const double x = axis[0], y = axis[1], z = axis[2];
  return Rotation{{{c + x * x * k, x * y * k - z * s, x * z * k + y * s},
                   {y * x * k + z * s, c + y * y * k, y * z * k - x * s},
                   {z * x * k - y * s, z * y * k + x * s, c + z * z * k}}};
}
const Rotation kQ = rotation(make<3>({1.0, 2.0, 3.0}), 0.7);
Vec<3> lift(const Vec<2>& a) { return make<3>({a[0], a[1], 0.0}); }
Vec<3> lift(const Vec<1>& w) { return make<3>({0.0, 0.0, w[0]}); }
Body<3> lift(const Body<2>& a, const Rotation& Q) {
  return body<3>(a.m, a.R, Q(lift(a.x)), Q(lift(a.v)), Q(lift(a.w)));
}

struct Rng {
  std::mt19937_64 g;
  explicit Rng(unsigned long seed) : g(seed) {}
  double u(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(g); }
  template <int D>
  Vec<D> vec(double scale) {
    Vec<D> v;
    for (int k = 0; k < D; ++k) v[k] = u(-scale, scale);
    return v;
  }
  template <int D>
  Vec<D> dir() {
    for (;;) {
      const Vec<D> v = vec<D>(1.0);
      const double l = norm(v);
      if (l > 0.1 && l <= 1.0) return (1.0 / l) * v;
    }
  }
};

// A random pair at contact that approaches with normal speed in [0.05, 2] m/s.
template <int D>
void random_pair(Rng& g, Body<D>& a, Body<D>& b) {
  const double Ra = g.u(0.5e-3, 3e-3), Rb = g.u(0.5e-3, 3e-3);
  const double rho = 2500.0;
  a = body<D>(rho * 4.18879 * Ra * Ra * Ra * g.u(0.5, 2.0), Ra, g.vec<D>(0.1), g.vec<D>(1.0),
              (1.0 / Ra) * g.vec<SpinDim<D>::value>(1.0));
  const Vec<D> n = g.dir<D>();  // from a to b
  b = body<D>(rho * 4.18879 * Rb * Rb * Rb * g.u(0.5, 2.0), Rb, a.x + (Ra + Rb) * n, g.vec<D>(1.0),
              (1.0 / Rb) * g.vec<SpinDim<D>::value>(1.0));
  const double un = -dot(contact_velocity(a, b), unit(a.x - b.x));  // approach speed
  a.v = a.v + (g.u(0.05, 2.0) - un) * n;
}
// A random sphere touching a wall, approaching it with normal speed in [0.05, 2] m/s.
template <int D>
void random_wall(Rng& g, Body<D>& a, Vec<D>& into) {
  const double R = g.u(0.5e-3, 3e-3);
  a = body<D>(2500.0 * 4.18879 * R * R * R, R, g.vec<D>(0.1), g.vec<D>(1.0), (1.0 / R) * g.vec<SpinDim<D>::value>(1.0));
  into = g.dir<D>();
  const double un = dot(contact_velocity_wall(a, into), into);
  a.v = a.v + (g.u(0.05, 2.0) - un) * into;
}

HardSphereParams random_params(Rng& g) { return params(g.u(0.0, 1.0), g.u(0.0, 0.6), g.u(0.0, 1.0)); }

template <int D>
Spin<D> angular_momentum(const Body<D>& a) {  // about the origin
  return rx(a.x, a.m * a.v) + a.inertia() * a.w;
}

bool bitwise_equal(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// ---------------------------------------------------------------- collision operator

template <int D>
void head_on(const Vec<D>& d) {
  const double masses[][2] = {{1.0e-4, 1.0e-4}, {1.0e-4, 3.7e-4}, {2.0e-5, 7.0e-3}};
  for (const auto& mm : masses) {
    for (double e : {0.0, 0.5, 0.9, 1.0}) {
      const double ma = mm[0], mb = mm[1], Ua = 1.3, Ub = -0.4, Ra = 1e-3, Rb = 2.5e-3;
      Body<D> a = body<D>(ma, Ra, make<D>({0.1, 0.2, 0.3}), Ua * d, Spin<D>::zero());
      Body<D> b = body<D>(mb, Rb, a.x + (Ra + Rb) * d, Ub * d, Spin<D>::zero());
      const double ke0 = a.kinetic() + b.kinetic();
      const HardSphereImpulse<D> r = collide(params(e, 0.3, 0.4), a, b);
      // 1-D collision with restitution e
      const double va = (ma * Ua + mb * Ub - mb * e * (Ua - Ub)) / (ma + mb);
      const double vb = (ma * Ua + mb * Ub + ma * e * (Ua - Ub)) / (ma + mb);
      INFO("D=" << D << " ma=" << ma << " mb=" << mb << " e=" << e);
      CHECK(dist(a.v, va * d) <= 1e-14 * std::abs(Ua));
      CHECK(dist(b.v, vb * d) <= 1e-14 * std::abs(Ua));
      CHECK(norm(a.w) * Ra <= 1e-14);
      CHECK(norm(b.w) * Rb <= 1e-14);
      const double pscale = ma * std::abs(Ua) + mb * std::abs(Ub);
      CHECK(dist(a.m * a.v + b.m * b.v, (ma * Ua + mb * Ub) * d) <= 1e-14 * pscale);
      const double meff = ma * mb / (ma + mb);
      const double loss = (1.0 - e * e) * 0.5 * meff * (Ua - Ub) * (Ua - Ub);
      CHECK(std::abs(ke0 - (a.kinetic() + b.kinetic()) - loss) <= 1e-13 * ke0);
      CHECK(std::abs(r.dissipated_normal - loss) <= 1e-14 * ke0);
      CHECK(std::abs(r.dissipated_tangential) <= 1e-14 * ke0);
      CHECK_FALSE(r.elastic);
    }
  }
}

TEST_CASE("head-on collisions: restitution, momentum and normal energy loss", "[hard_sphere]") {
  head_on<2>(unit(make<2>({0.6, -0.8})));
  head_on<2>(make<2>({1.0, 0.0}));
  head_on<3>(unit(make<3>({0.3, -0.5, 0.81})));
}

// Sphere on a floor (2-D, wall below, n into the wall = -y). Contact point
// at (0, -R): slip s = v_x + w R. With J_n = (1+e) m v_n, 1/B1 = 2m/7 and
// dw = R J_x / I = 5 J_x / (2 m R): sticking (J_x = -(1+beta0) 2m s/7)
//   v_x' = v_x - 2/7 (1+beta0) s,  w' = w - 5/7 (1+beta0) s / R;
// sliding (J_x = -mu J_n sgn s)
//   v_x' = v_x - mu (1+e) v_n sgn s,  w' = w - 5/2 mu (1+e) v_n sgn s / R.
TEST_CASE("oblique wall impact: sliding and sticking against closed forms", "[hard_sphere]") {
  const double m = 2.1e-4, R = 1.5e-3, vn = 0.8;
  const Vec<2> into = make<2>({0.0, -1.0});
  struct Case {
    double vx, w0, e, mu, beta0;
  };
  const Case cases[] = {
      {0.5, 0.0, 0.9, 10.0, 0.0},     // sticking, rolling afterwards
      {0.5, 0.0, 0.9, 10.0, 1.0},     // sticking, slip reversed
      {0.5, 0.0, 0.9, 10.0, 0.35},    // sticking
      {0.5, -200.0, 0.7, 10.0, 0.2},  // sticking with spin
      {2.0, 0.0, 0.9, 0.1, 0.35},     // sliding
      {-2.0, 300.0, 0.8, 0.15, 0.0},  // sliding, spin and slip of opposite sign
      {0.1, -900.0, 0.6, 0.05, 0.5},  // sliding driven by back spin
  };
  for (const Case& c : cases) {
    Body<2> a = body<2>(m, R, make<2>({0.0, R}), make<2>({c.vx, -vn}), make<1>({c.w0}));
    const double ke0 = a.kinetic();
    const HardSphereImpulse<2> r = collide_wall(params(c.e, c.mu, c.beta0), a, into);
    const double s = c.vx + c.w0 * R;
    const bool sticking = (1.0 + c.beta0) * std::abs(s) <= 3.5 * c.mu * (1.0 + c.e) * vn;
    double vx, w;
    if (sticking) {
      vx = c.vx - 2.0 / 7.0 * (1.0 + c.beta0) * s;
      w = c.w0 - 5.0 / 7.0 * (1.0 + c.beta0) * s / R;
    } else {
      const double sg = s > 0 ? 1.0 : -1.0;
      vx = c.vx - c.mu * (1.0 + c.e) * vn * sg;
      w = c.w0 - 2.5 * c.mu * (1.0 + c.e) * vn * sg / R;
    }
    INFO("vx=" << c.vx << " w0=" << c.w0 << " mu=" << c.mu << " beta0=" << c.beta0);
    CHECK(r.sliding == !sticking);
    CHECK(std::abs(a.v[0] - vx) <= 1e-14 * 3.0);
    CHECK(std::abs(a.v[1] - c.e * vn) <= 1e-15);
    CHECK(std::abs(a.w[0] - w) * R <= 1e-14 * 3.0);
    if (sticking) {
      const double s1 = contact_velocity_wall(a, into)[0];
      CHECK(std::abs(s1 + c.beta0 * s) <= 1e-14 * 3.0);
    }
    CHECK(std::abs(ke0 - a.kinetic() - (r.dissipated_normal + r.dissipated_tangential)) <= 1e-13 * ke0);
  }
  SECTION("beta0 = 0 sticking leaves a rolling sphere with v_t' = 5/7 v_t") {
    Body<2> a = body<2>(m, R, make<2>({0.0, R}), make<2>({0.7, -vn}), make<1>({0.0}));
    collide_wall(params(0.5, 1.0, 0.0), a, into);
    CHECK(std::abs(a.v[0] - 5.0 / 7.0 * 0.7) <= 1e-15);
    CHECK(std::abs(a.v[0] + a.w[0] * R) <= 1e-15);  // rolling: v_x = -w R
  }
}

// Two equal spheres, b at rest, a hits it at angle th to the line of centres
// (2-D, n = x, t = y). B2 = 2/m, B1 = 7/m, J_n = (1+e) m V cos(th)/2.
TEST_CASE("oblique pair collision: sliding and sticking against closed forms", "[hard_sphere]") {
  const double m = 3e-4, R = 2e-3, V = 1.7;
  for (double th : {0.1, 0.4, 0.8, 1.2, 1.5}) {
    for (double beta0 : {0.0, 0.33, 1.0}) {
      const double e = 0.9, mu = 0.2;
      Body<2> a = body<2>(m, R, make<2>({0.0, 0.0}), make<2>({V * std::cos(th), V * std::sin(th)}), make<1>({0.0}));
      Body<2> b = body<2>(m, R, make<2>({2 * R, 0.0}), make<2>({0.0, 0.0}), make<1>({0.0}));
      const double ke0 = a.kinetic() + b.kinetic();
      const HardSphereImpulse<2> r = collide(params(e, mu, beta0), a, b);
      const bool sticking = std::tan(th) <= 3.5 * mu * (1.0 + e) / (1.0 + beta0);
      const double jn = 0.5 * (1.0 + e) * m * V * std::cos(th);
      const double jt = sticking ? (1.0 + beta0) * m * V * std::sin(th) / 7.0 : mu * jn;
      INFO("th=" << th << " beta0=" << beta0);
      CHECK(r.sliding == !sticking);
      CHECK(dist(a.v, make<2>({V * std::cos(th) - jn / m, V * std::sin(th) - jt / m})) <= 1e-14 * V);
      CHECK(dist(b.v, make<2>({jn / m, jt / m})) <= 1e-14 * V);
      // friction on a at its right side points -y: clockwise (negative) spin for both
      CHECK(std::abs(a.w[0] + 2.5 * jt / (m * R)) * R <= 1e-14 * V);
      CHECK(std::abs(b.w[0] + 2.5 * jt / (m * R)) * R <= 1e-14 * V);
      CHECK(std::abs(r.dissipated_normal - (1 - e * e) * 0.25 * m * V * V * std::cos(th) * std::cos(th)) <=
            1e-14 * ke0);
      CHECK(std::abs(ke0 - a.kinetic() - b.kinetic() - r.dissipated_normal - r.dissipated_tangential) <= 1e-13 * ke0);
    }
  }
}

// Sticking reverses the contact-point tangential velocity by -beta0 (eq 2.19)
// for unequal radii and masses with spin: B1 = 7/2 B2 for unequal radii.
template <int D>
void sticking_reversal(unsigned long seed) {
  Rng g(seed);
  for (int i = 0; i < 200; ++i) {
    for (double beta0 : {0.0, 0.33, 1.0}) {
      Body<D> a, b;
      random_pair<D>(g, a, b);
      const Vec<D> n_th = unit(a.x - b.x);
      const Vec<D> v0 = contact_velocity(a, b);
      const Vec<D> vt0 = v0 - dot(v0, n_th) * n_th;
      const double ke0 = a.kinetic() + b.kinetic();
      const HardSphereImpulse<D> r = collide(params(0.8, 1e6, beta0), a, b);
      const Vec<D> v1 = contact_velocity(a, b);
      const Vec<D> vt1 = v1 - dot(v1, n_th) * n_th;
      REQUIRE_FALSE(r.sliding);
      CHECK(dist(vt1, -beta0 * vt0) <= 1e-13 * norm(v0));
      CHECK(std::abs(dot(v1, n_th) + 0.8 * dot(v0, n_th)) <= 1e-13 * norm(v0));
      if (beta0 == 1.0) CHECK(std::abs(r.dissipated_tangential) <= 1e-15 * ke0);
    }
  }
}

TEST_CASE("sticking pair collisions reverse the contact slip by -beta0 (unequal radii, spin)", "[hard_sphere]") {
  sticking_reversal<2>(11);
  sticking_reversal<3>(12);
}

TEST_CASE("3-D wall impact: spin about the normal is untouched, slip reversed in its own direction", "[hard_sphere]") {
  const Vec<3> into = unit(make<3>({0.2, -1.0, 0.3}));
  const double R = 1e-3, m = 1e-5;
  // spin with a component along the normal and one that makes the slip
  // point away from the tangential velocity
  Body<3> a = body<3>(m, R, make<3>({0.0, 0.0, 0.0}), make<3>({0.4, -1.0, 0.1}), make<3>({150.0, -80.0, 400.0}));
  const double spin_n0 = dot(a.w, into);
  const Vec<3> v0 = contact_velocity_wall(a, into);
  const Vec<3> vt0 = v0 - dot(v0, into) * into;
  collide_wall(params(0.7, 5.0, 0.4), a, into);
  const Vec<3> v1 = contact_velocity_wall(a, into);
  CHECK(std::abs(dot(a.w, into) - spin_n0) <= 1e-13 * norm(a.w));
  CHECK(dist(v1 - dot(v1, into) * into, -0.4 * vt0) <= 1e-14 * norm(v0));
  CHECK(std::abs(dot(v1, into) + 0.7 * dot(v0, into)) <= 1e-14 * norm(v0));
}

// eqs 2.62-2.65. Psi_before = -(v_ab,0.t)/(v_ab,0.n_th), Psi_after =
// -(v_ab.t)/(v_ab,0.n_th). The printed eqs 2.64-2.65 have "before" and
// "after" exchanged; the model gives Psi_after = -beta0 Psi_before
// (sticking) and Psi_after = Psi_before - 7/2 (1+e) mu (sliding), i.e.
// Psi_after = max of the two.
template <int D>
void psi_sweep(bool wall, const Vec<D>& n, const Vec<D>& t, unsigned long seed) {
  const double e = 0.97, mu = 0.1, beta0 = 0.33;  // glass, §2.5
  const double psi_c = 3.5 * (1.0 + e) * mu / (1.0 + beta0);
  Rng g(seed);
  int sliding = 0, sticking = 0;
  for (int i = 1; i <= 200; ++i) {
    const double psi = 2.0 * i / 200.0;
    const double un = 1.0;
    const Vec<D> vab0 = un * n + (psi * un) * t;  // n from a to b (into the wall)
    Body<D> a = body<D>(2e-5, 1.2e-3, make<D>({0.01, 0.02, 0.03}), Vec<D>::zero(),
                        (1.0 / 1.2e-3) * g.vec<SpinDim<D>::value>(1.0));
    Body<D> b = body<D>(7e-5, 1.9e-3, a.x + (1.2e-3 + 1.9e-3) * n, g.vec<D>(1.0),
                        (1.0 / 1.9e-3) * g.vec<SpinDim<D>::value>(1.0));
    HardSphereImpulse<D> r;
    double after;
    if (wall) {
      a.v = vab0 - wx(a.w, a.R * n);
      r = collide_wall(params(e, mu, beta0), a, n);
      after = dot(contact_velocity_wall(a, n), t) / un;
    } else {
      a.v = b.v + vab0 - wx(a.R * a.w + b.R * b.w, n);
      const Vec<D> n_th = unit(a.x - b.x);
      const Vec<D> v0 = contact_velocity(a, b);
      REQUIRE(std::abs(-dot(v0, t) / dot(v0, n_th) - psi) <= 1e-12);  // eq 2.63
      r = collide(params(e, mu, beta0), a, b);
      after = -dot(contact_velocity(a, b), t) / dot(v0, n_th);  // eq 2.62
    }
    const double expect = std::max(-beta0 * psi, psi - 3.5 * (1.0 + e) * mu);
    INFO("wall=" << wall << " psi_before=" << psi);
    CHECK(std::abs(after - expect) <= 1e-12);
    if (std::abs(psi - psi_c) > 1e-9) CHECK(r.sliding == (psi > psi_c));
    (r.sliding ? sliding : sticking)++;
  }
  CHECK(sliding > 50);
  CHECK(sticking > 40);
}

TEST_CASE("Psi_after against Psi_before follows the thesis' piecewise line (eqs 2.62-2.65)", "[hard_sphere]") {
  psi_sweep<2>(false, make<2>({1.0, 0.0}), make<2>({0.0, 1.0}), 21);
  psi_sweep<2>(true, unit(make<2>({0.3, -1.0})), unit(make<2>({1.0, 0.3})), 22);
  const Vec<3> n = kQ(make<3>({1.0, 0.0, 0.0})), t = kQ(make<3>({0.0, 0.6, 0.8}));
  psi_sweep<3>(false, n, t, 23);
  psi_sweep<3>(true, n, t, 24);
}

template <int D>
void conservation(unsigned long seed) {
  Rng g(seed);
  for (int i = 0; i < 2000; ++i) {
    Body<D> a, b;
    random_pair<D>(g, a, b);
    const HardSphereParams p = random_params(g);
    const Vec<D> P0 = a.m * a.v + b.m * b.v;
    const Spin<D> L0 = angular_momentum(a) + angular_momentum(b);
    const double ke0 = a.kinetic() + b.kinetic();
    const double pscale = a.m * norm(a.v) + b.m * norm(b.v);
    const double lscale =
        norm(a.x) * a.m * norm(a.v) + norm(b.x) * b.m * norm(b.v) + a.inertia() * norm(a.w) + b.inertia() * norm(b.w);
    const HardSphereImpulse<D> r = collide(p, a, b);
    INFO("D=" << D << " case " << i);
    CHECK(dist(a.m * a.v + b.m * b.v, P0) <= 1e-14 * pscale);
    CHECK(dist(angular_momentum(a) + angular_momentum(b), L0) <= 1e-14 * lscale);
    CHECK(r.dissipated_normal >= 0.0);
    CHECK(r.dissipated_tangential >= 0.0);
    CHECK(std::abs(ke0 - a.kinetic() - b.kinetic() - r.dissipated_normal - r.dissipated_tangential) <= 1e-13 * ke0);
  }
  for (int i = 0; i < 2000; ++i) {
    Body<D> a;
    Vec<D> into;
    random_wall<D>(g, a, into);
    const double ke0 = a.kinetic();
    const HardSphereImpulse<D> r = collide_wall(random_params(g), a, into);
    CHECK(r.dissipated_normal >= 0.0);
    CHECK(r.dissipated_tangential >= 0.0);
    CHECK(std::abs(ke0 - a.kinetic() - r.dissipated_normal - r.dissipated_tangential) <= 1e-13 * ke0);
  }
}

TEST_CASE("momentum, angular momentum about a fixed point, and the energy ledger", "[hard_sphere]") {
  conservation<2>(31);
  conservation<3>(32);
}

template <int D>
void elastic(unsigned long seed) {
  Rng g(seed);
  for (int i = 0; i < 500; ++i) {
    // e = 1, mu = 0 (smooth), and e = 1, beta0 = 1 sticking (perfectly rough)
    for (const HardSphereParams& p : {params(1.0, 0.0, g.u(0.0, 1.0)), params(1.0, 1e6, 1.0)}) {
      Body<D> a, b;
      random_pair<D>(g, a, b);
      const double ke0 = a.kinetic() + b.kinetic();
      const Spin<D> w0a = a.w, w0b = b.w;
      const HardSphereImpulse<D> r = collide(p, a, b);
      CHECK(std::abs(a.kinetic() + b.kinetic() - ke0) <= 1e-14 * ke0);
      CHECK(r.dissipated_normal == 0.0);
      CHECK(std::abs(r.dissipated_tangential) <= 1e-16 * ke0);
      if (p.friction == 0.0) {  // smooth: spins untouched (up to the round-off of n x n)
        CHECK(dist(a.R * a.w, a.R * w0a) <= 1e-15 * (norm(a.v) + norm(b.v)));
        CHECK(dist(b.R * b.w, b.R * w0b) <= 1e-15 * (norm(a.v) + norm(b.v)));
      }
      Vec<D> into;
      random_wall<D>(g, a, into);
      const double kw = a.kinetic();
      collide_wall(p, a, into);
      CHECK(std::abs(a.kinetic() - kw) <= 1e-14 * kw);
    }
  }
}

TEST_CASE("elastic smooth and elastic perfectly rough collisions conserve kinetic energy", "[hard_sphere]") {
  elastic<2>(41);
  elastic<3>(42);
}

TEST_CASE("below MINCO the normal restitution is 1; friction still acts", "[hard_sphere]") {
  const double m = 1e-4, R = 1e-3;
  const Vec<2> into = make<2>({0.0, -1.0});
  HardSphereParams p = params(0.5, 0.5, 0.0);
  REQUIRE(p.elastic_below == 1e-4);  // thesis default (§2.1)
  const double vt = 2e-8;            // sticking for every vn below: (1+beta0) vt <= 7/2 mu (1+1) vn
  for (double vn : {1e-7, 5e-5, 0.99e-4}) {
    Body<2> a = body<2>(m, R, make<2>({0.0, R}), make<2>({vt, -vn}), make<1>({0.0}));
    const HardSphereImpulse<2> r = collide_wall(p, a, into);
    INFO("vn=" << vn);
    CHECK(r.elastic);
    CHECK(std::abs(a.v[1] - vn) <= 1e-15 * vn);
    CHECK(r.dissipated_normal == 0.0);
    // sticking (1/B1 = 2m/7): the slip is gone and tangential energy dissipated
    CHECK_FALSE(r.sliding);
    CHECK(std::abs(a.v[0] + a.w[0] * R) <= 1e-15 * vt);
    const double et = 0.5 * (2.0 * m / 7.0) * vt * vt;
    CHECK(std::abs(r.dissipated_tangential - et) <= 1e-14 * et);
  }
  for (double vn : {1e-4, 2e-4}) {  // at and above the threshold: e applies
    Body<2> a = body<2>(m, R, make<2>({0.0, R}), make<2>({0.0, -vn}), make<1>({0.0}));
    const HardSphereImpulse<2> r = collide_wall(p, a, into);
    CHECK_FALSE(r.elastic);
    CHECK(std::abs(a.v[1] - 0.5 * vn) <= 1e-15 * vn);
  }
  // a pair: the threshold is on the relative normal velocity
  Body<3> a = body<3>(m, R, make<3>({0.0, 0.0, 0.0}), make<3>({1.0 + 3e-5, 0.0, 0.0}), Spin<3>::zero());
  Body<3> b = body<3>(m, R, make<3>({2 * R, 0.0, 0.0}), make<3>({1.0, 0.0, 0.0}), Spin<3>::zero());
  const HardSphereImpulse<3> r = collide(p, a, b);
  CHECK(r.elastic);
  CHECK(std::abs((b.v[0] - a.v[0]) - 3e-5) <= 1e-15);
}

TEST_CASE("a pair that does not approach gets no impulse", "[hard_sphere]") {
  const double m = 1e-4, R = 1e-3;
  for (double u : {0.0, -0.3}) {
    Body<2> a = body<2>(m, R, make<2>({0.0, 0.0}), make<2>({u, 0.5}), make<1>({10.0}));
    Body<2> b = body<2>(m, R, make<2>({2 * R, 0.0}), make<2>({0.0, 0.0}), make<1>({0.0}));
    const Body<2> a0 = a, b0 = b;
    const HardSphereImpulse<2> r = collide(params(0.5, 0.5, 0.5), a, b);
    CHECK(norm(r.impulse) == 0.0);
    CHECK(dist(a.v, a0.v) == 0.0);
    CHECK(a.w[0] == a0.w[0]);
    CHECK(dist(b.v, b0.v) == 0.0);
    CHECK(r.dissipated_normal + r.dissipated_tangential == 0.0);
  }
}

// The same physical collision in 2-D and in 3-D, in a plane rotated away
// from the axes, gives the rotated outcome.
TEST_CASE("2-D and 3-D agree on the same planar collision in a rotated plane", "[hard_sphere]") {
  Rng g(51);
  for (int i = 0; i < 500; ++i) {
    const HardSphereParams p = random_params(g);
    Body<2> a, b;
    random_pair<2>(g, a, b);
    Body<3> A = lift(a, kQ), B = lift(b, kQ);
    const HardSphereImpulse<2> r2 = collide(p, a, b);
    const HardSphereImpulse<3> r3 = collide(p, A, B);
    const double vs = norm(a.v) + norm(b.v) + a.R * norm(a.w) + b.R * norm(b.w);
    CHECK(r2.sliding == r3.sliding);
    CHECK(dist(A.v, kQ(lift(a.v))) <= 1e-13 * vs);
    CHECK(dist(B.v, kQ(lift(b.v))) <= 1e-13 * vs);
    CHECK(dist(a.R * A.w, a.R * kQ(lift(a.w))) <= 1e-13 * vs);
    CHECK(dist(b.R * B.w, b.R * kQ(lift(b.w))) <= 1e-13 * vs);
    const double ke = A.kinetic() + B.kinetic() + r3.dissipated_normal + r3.dissipated_tangential;
    CHECK(std::abs(r2.dissipated_normal - r3.dissipated_normal) <= 1e-13 * ke);
    CHECK(std::abs(r2.dissipated_tangential - r3.dissipated_tangential) <= 1e-13 * ke);

    Vec<2> into;
    random_wall<2>(g, a, into);
    A = lift(a, kQ);
    const HardSphereImpulse<2> w2 = collide_wall(p, a, into);
    const HardSphereImpulse<3> w3 = collide_wall(p, A, kQ(lift(into)));
    CHECK(w2.sliding == w3.sliding);
    const double ws = norm(a.v) + a.R * norm(a.w);
    CHECK(dist(A.v, kQ(lift(a.v))) <= 1e-13 * ws);
    CHECK(dist(a.R * A.w, a.R * kQ(lift(a.w))) <= 1e-13 * ws);
  }
}

// Both models share one convention: for the same normal and contact-point
// velocity, the soft-sphere force and the hard-sphere impulse on a point the
// same way, and the spins change the same way; and both use I = 2/5 m R^2.
TEST_CASE("hard-sphere impulse and soft-sphere force agree in sign and inertia", "[hard_sphere]") {
  Rng g(61);
  const SoftSphereParams sp = make_soft_sphere_params(0.9, 0.3, 0.4, 1e4, 2.0 / 7.0 * 1e4);
  for (int i = 0; i < 100; ++i) {
    Body<3> a, b;
    random_pair<3>(g, a, b);
    const Vec<3> n = unit(b.x - a.x);
    const Vec<3> vab = contact_velocity(a, b);  // thesis eq 2.11, the same vector as eq 2.41
    Vec<3> xi = Vec<3>::zero();
    const double meff = a.m * b.m / (a.m + b.m);
    const ContactForce<3> f = soft_sphere_contact<3>(sp, n, 1e-7, vab, meff, a.R, 1e-9, xi);
    const Vec<3> wa0 = a.w;
    const HardSphereImpulse<3> r = collide(params(0.9, 0.3, 0.4), a, b);
    CHECK(dot(f.force, n) < 0.0);  // pushes a away from b
    CHECK(dot(r.impulse, n) < 0.0);
    const Vec<3> ft = f.force - dot(f.force, n) * n, jt = r.impulse - dot(r.impulse, n) * n;
    CHECK(dot(ft, jt) >= 0.999999 * norm(ft) * norm(jt));  // same direction (against the slip)
    const Vec<3> dwa = a.w - wa0;
    CHECK(dot(dwa, f.torque) >= 0.999999 * norm(dwa) * norm(f.torque));
  }
  for (double m : {1e-6, 3e-4, 2.0})
    for (double R : {1e-4, 2e-3, 0.05}) CHECK(bitwise_equal(solid_sphere(m, R).inv_inertia, inverse_inertia(m, R)));
}

// ---------------------------------------------------------------- prediction

// First time >= t0 at which |x_a(t) - x_b(t)| = s, by sampling the free
// flight and bisecting the first sign change; -1 if none is found.
template <int D>
double brute_force(const Vec<D>& xa, const Vec<D>& va, double ta, const Vec<D>& xb, const Vec<D>& vb, double tb,
                   double s, double t0, double t1) {
  auto f = [&](double t) { return dist(xa + (t - ta) * va, xb + (t - tb) * vb) - s; };
  const int N = 20000;
  double lo = t0;
  for (int k = 1; k <= N; ++k) {
    double hi = t0 + (t1 - t0) * k / N;
    if (f(hi) <= 0.0) {
      for (int it = 0; it < 200; ++it) {
        const double mid = 0.5 * (lo + hi);
        (f(mid) <= 0.0 ? hi : lo) = mid;
      }
      return hi;
    }
    lo = hi;
  }
  return -1.0;
}

template <int D>
void against_brute_force(unsigned long seed) {
  Rng g(seed);
  int hits = 0, misses = 0;
  for (int i = 0; i < 300; ++i) {
    const double s = g.u(1e-3, 6e-3);
    const Vec<D> xa = g.vec<D>(3 * s), xb = g.vec<D>(3 * s), vb = g.vec<D>(1.0);
    // roughly aimed at b, so that about half of the pairs hit
    const Vec<D> va = vb + g.u(0.1, 2.0) * (unit(xb - xa) + g.vec<D>(0.8));
    const double ta = g.u(0.0, 1e-3), tb = g.u(0.0, 1e-3), t0 = std::max(ta, tb);
    const Vec<D> r0 = (xa + (t0 - ta) * va) - (xb + (t0 - tb) * vb);
    if (norm(r0) <= s) continue;                            // overlapping starts are tested separately
    const double T = 2.0 * (norm(r0) + s) / norm(va - vb);  // beyond the closest approach
    const double tbf = brute_force<D>(xa, va, ta, xb, vb, tb, s, t0, t0 + T);
    const double tp = predict_pair<D>(3, xa, va, ta, 8, xb, vb, tb, s);
    INFO("D=" << D << " case " << i);
    if (tbf >= 0.0) {
      ++hits;
      CHECK(std::abs(tp - tbf) <= 1e-12 * T);
    } else {
      ++misses;
      // none found by sampling: either no event, or a graze shallower than
      // the sampling resolves
      if (tp != no_event()) {
        const Vec<D> rp = (xa + (tp - ta) * va) - (xb + (tp - tb) * vb);
        CHECK(std::abs(norm(rp) - s) <= 1e-6 * s);
      }
    }
  }
  CHECK(hits > 40);
  CHECK(misses > 30);
}

TEST_CASE("pair prediction against brute-force time marching of the free flight", "[hard_sphere][predict]") {
  against_brute_force<2>(71);
  against_brute_force<3>(72);
}

// b at rest at the origin, a at (-L, d) moving along +x at V: contact at
// s = (L - sqrt(sigma^2 - d^2)) / V when d < sigma. From far away (L = 1000
// sigma) the discriminant in its (r.v)^2 - v^2 c form would lose all its
// digits; the |r x v| form keeps them.
template <int D>
void grazing(const Rotation* Q) {
  const double sigma = 2e-3, V = 0.7, ta = 0.25, tb = 0.1;
  for (double L : {5e-3, 2.0})
    for (double delta : {1e-2, 1e-6, 1e-8, 1e-10, -1e-10, -1e-6}) {
      const double d = sigma * (1.0 - delta);
      Vec<D> xa = make<D>({-L, d, 0.0}), va = make<D>({V, 0.0, 0.0}), xb = Vec<D>::zero(), vb = Vec<D>::zero();
      if constexpr (D == 3) {
        xa = (*Q)(xa);
        va = (*Q)(va);
      }
      const double t = predict_pair<D>(1, xa, va, ta, 2, xb, vb, tb, sigma);
      INFO("D=" << D << " L=" << L << " delta=" << delta);
      if (delta > 0) {
        const double h = std::sqrt((sigma - d) * (sigma + d));
        const double expect = ta + (L - h) / V;
        // a graze is ill-conditioned: ds/dd = d / (V h); allow a few ulps of
        // the inputs (eps L) through it
        const double tol = 1e-14 * (L / V) + 4e-16 * ta + 4.0 * 2.2e-16 * L * d / (V * h);
        CHECK(std::abs(t - expect) <= tol);
      } else {
        CHECK(t == no_event());
      }
    }
}

TEST_CASE("pair prediction: grazing hits and misses", "[hard_sphere][predict]") {
  grazing<2>(nullptr);
  grazing<3>(&kQ);
}

// Pairs a hair apart (gap 1e-16 to 1e-9 sigma) approaching in random
// directions: the event is at or just after t0, never before (the root
// c / (-b + sqrt(disc)) has the sign of c; (-b - sqrt(disc)) / a need not).
template <int D>
void near_contact(unsigned long seed) {
  Rng g(seed);
  for (int i = 0; i < 20000; ++i) {
    const double s = g.u(1e-3, 6e-3), t0 = g.u(0.0, 1.0);
    const Vec<D> n = g.dir<D>();
    const Vec<D> xb = g.vec<D>(0.1), xa = xb + (s * (1.0 + std::pow(10.0, -g.u(9.0, 16.0)))) * n;
    const Vec<D> vb = g.vec<D>(1.0);
    Vec<D> va = vb + g.vec<D>(1.0);
    const double un = -dot(va - vb, n);  // approach speed
    if (un < 0.05) va = va - (0.05 - un) * n;
    const double t = predict_pair<D>(i, xa, va, t0, i + 1, xb, vb, t0, s);
    INFO("D=" << D << " case " << i);
    CHECK(t >= t0);
    CHECK(t - t0 <= (1e-9 * s + 1e-15) / 0.05);
  }
}

TEST_CASE("pair prediction: approaching pairs a hair apart collide at once, never in the past",
          "[hard_sphere][predict]") {
  near_contact<2>(95);
  near_contact<3>(96);
}

// A gap of 2^-45 sigma given exactly (sigma = 2^-9 m, so r^2 - sigma^2 =
// 2 sigma g + g^2 is exact to 2^-46): an oblique approach at speed V takes
// s = c / (2 |r.v|) (1 + O(c / (sigma cos)^2)). The textbook root
// (-b - sqrt(disc)) / a loses all but the last few bits here.
TEST_CASE("pair prediction: tiny exact gaps keep their digits", "[hard_sphere][predict]") {
  const double sigma = std::ldexp(1.0, -9), gap = std::ldexp(1.0, -54), V = 0.9;
  for (double phi : {0.0, 0.3, 1.0}) {
    const Vec<2> xa = make<2>({sigma + gap, 0.0}), va = make<2>({-V * std::cos(phi), V * std::sin(phi)});
    const double t = predict_pair<2>(0, xa, va, 0.0, 1, make<2>({0.0, 0.0}), make<2>({0.0, 0.0}), 0.0, sigma);
    const double expect = (2.0 * sigma * gap) / (2.0 * (sigma + gap) * V * std::cos(phi));
    INFO("phi=" << phi);
    CHECK(std::abs(t - expect) <= 1e-11 * expect);
  }
}

TEST_CASE("pair prediction: overlapping, receding, parallel and tangential pairs", "[hard_sphere][predict]") {
  const double s = 2e-3;
  const double ta = 0.3, tb = 0.5;
  const Vec<3> d = unit(kQ(make<3>({1.0, 0.0, 0.0})));  // from b to a
  // overlapping and approaching: now, t0 = max(ta, tb) exactly
  CHECK(bitwise_equal(predict_pair<3>(0, 0.99 * s * d, -0.2 * d, tb, 1, Vec<3>::zero(), Vec<3>::zero(), ta, s), tb));
  CHECK(bitwise_equal(predict_pair<2>(0, make<2>({0.0, 0.5 * s}), make<2>({0.0, -1.0}), tb - 1e-6, 1,
                                      make<2>({0.0, 0.0}), make<2>({0.1, 0.0}), tb, s),
                      tb));
  // touching exactly and approaching: now
  CHECK(bitwise_equal(predict_pair<2>(0, make<2>({s, 0.0}), make<2>({-1.0, 0.3}), ta, 1, make<2>({0.0, 0.0}),
                                      make<2>({0.0, 0.0}), ta, s),
                      ta));
  // overlapping and receding: no event
  CHECK(predict_pair<3>(0, 0.99 * s * d, 0.2 * d, tb, 1, Vec<3>::zero(), Vec<3>::zero(), ta, s) == no_event());
  CHECK(predict_pair<3>(0, 0.5 * s * d, 1e-9 * d, tb, 1, Vec<3>::zero(), Vec<3>::zero(), ta, s) == no_event());
  // separated and receding
  CHECK(predict_pair<3>(0, 3 * s * d, 0.2 * d, tb, 1, Vec<3>::zero(), Vec<3>::zero(), ta, s) == no_event());
  // parallel motion: no relative velocity
  CHECK(predict_pair<3>(0, 3 * s * d, make<3>({1.0, 2.0, 3.0}), tb, 1, Vec<3>::zero(), make<3>({1.0, 2.0, 3.0}), tb,
                        s) == no_event());
  CHECK(predict_pair<3>(0, 0.9 * s * d, make<3>({1.0, 2.0, 3.0}), tb, 1, Vec<3>::zero(), make<3>({1.0, 2.0, 3.0}), tb,
                        s) == no_event());
  // separated, moving tangentially
  const Vec<3> tan = unit(kQ(make<3>({0.0, 1.0, 0.0})));
  CHECK(predict_pair<3>(0, 1.5 * s * d, 0.4 * tan, tb, 1, Vec<3>::zero(), Vec<3>::zero(), tb, s) == no_event());
  // touching (to round-off), moving tangentially, in many orientations
  Rng g(81);
  for (int i = 0; i < 2000; ++i) {
    const Vec<3> n = g.dir<3>();
    const Vec<3> t = unit(wx(n, g.dir<3>()));
    const Vec<3> xa = g.vec<3>(0.1), va = g.vec<3>(1.0);
    const double sg = s * g.u(0.5, 2.0);
    const double t3 = predict_pair<3>(i, xa + sg * n, va + g.u(0.01, 3.0) * t, tb, i + 1, xa, va, tb, sg);
    CHECK(t3 == no_event());
    const double phi = g.u(0.0, 6.283185307179586);
    const Vec<2> n2 = make<2>({std::cos(phi), std::sin(phi)}), t2 = make<2>({-n2[1], n2[0]});
    const double t2d = predict_pair<2>(i + 1, make<2>({0.1, 0.2}) + sg * n2, g.u(-3.0, 3.0) * t2, ta, i,
                                       make<2>({0.1, 0.2}), make<2>({0.0, 0.0}), ta, sg);
    CHECK(t2d == no_event());
  }
}

template <int D>
void symmetry(unsigned long seed) {
  Rng g(seed);
  int events = 0;
  for (int i = 0; i < 20000; ++i) {
    const double s = g.u(1e-3, 6e-3);
    const Vec<D> xa = g.vec<D>(2 * s), xb = g.vec<D>(2 * s), va = g.vec<D>(1.0), vb = g.vec<D>(1.0);
    const double ta = g.u(0.0, 1e-2), tb = i % 7 == 0 ? ta : g.u(0.0, 1e-2);
    const int ia = static_cast<int>(g.u(0.0, 1e6)), ib = ia + 1 + static_cast<int>(g.u(0.0, 100.0));
    const double tab = predict_pair<D>(ia, xa, va, ta, ib, xb, vb, tb, s);
    const double tba = predict_pair<D>(ib, xb, vb, tb, ia, xa, va, ta, s);
    CHECK(bitwise_equal(tab, tba));
    CHECK(tab >= std::max(ta, tb));
    if (tab != no_event() && tab > std::max(ta, tb)) ++events;
  }
  CHECK(events > 500);
}

TEST_CASE("pair prediction: operand order does not change a bit; never before max(ta, tb)", "[hard_sphere][predict]") {
  symmetry<2>(91);
  symmetry<3>(92);
}

// predict_pairs (the lane form the event processor uses) against
// predict_pair, bit for bit, with every case of time_to_contact mixed in one
// batch: receding, tangential, overlapping, touching, hitting, missing,
// grazing, parallel, and both operand orders.
// The partner lanes predict_pairs reads, as the event kernels hand them over:
// host and device callable like theirs.
template <int B>
struct Lanes {
  const int* ib;
  const double (*xb)[B];
  const double (*vb)[B];
  const double *tb, *rs;
  KOKKOS_INLINE_FUNCTION int id(int q) const { return ib[q]; }
  KOKKOS_INLINE_FUNCTION double x(int q, int k) const { return xb[k][q]; }
  KOKKOS_INLINE_FUNCTION double v(int q, int k) const { return vb[k][q]; }
  KOKKOS_INLINE_FUNCTION double t(int q) const { return tb[q]; }
  KOKKOS_INLINE_FUNCTION double r_sum(int q) const { return rs[q]; }
};

template <int D>
void lanes_against_scalar(unsigned long seed) {
  constexpr int B = 8;
  Rng g(seed);
  long events = 0, none = 0, now = 0;
  for (int batch = 0; batch < 4000; ++batch) {
    const double s0 = g.u(1e-3, 6e-3);
    const int ia = 1000 + static_cast<int>(g.u(0.0, 1e5));
    const Vec<D> xa = g.vec<D>(0.05), va = g.vec<D>(1.0);
    const double ta = g.u(0.0, 1e-3);
    int ib[B];
    double xb[D][B], vb[D][B], tb[B], rs[B], out[B];
    Vec<D> x[B], v[B];
    for (int q = 0; q < B; ++q) {
      const double s = s0 * g.u(0.5, 1.5);
      const Vec<D> n = g.dir<D>();
      Vec<D> t = g.vec<D>(1.0);
      t = t - dot(t, n) * n;  // tangential to n
      const double ttb = (q + batch) % 5 == 0 ? ta : g.u(0.0, 1e-3);
      switch ((q + 3 * batch) % 8) {
        case 0: x[q] = xa + g.u(1.0, 4.0) * s * n, v[q] = va + g.vec<D>(1.0); break;       // anything
        case 1: x[q] = xa + g.u(1.01, 3.0) * s * n, v[q] = va + g.u(0.1, 2.0) * n; break;  // a hits b: b recedes
        case 2: x[q] = xa + g.u(1.01, 3.0) * s * n, v[q] = va - g.u(0.1, 2.0) * n + 0.3 * t; break;  // approach
        case 3: x[q] = xa + 0.9 * s * n, v[q] = va + g.vec<D>(1.0); break;                           // overlapping
        case 4: x[q] = xa + (s * (1.0 + std::pow(10.0, -g.u(9.0, 16.0)))) * n, v[q] = va - 0.5 * n; break;
        case 5: x[q] = xa + g.u(0.99, 1.5) * s * n, v[q] = va + t; break;                             // tangential
        case 6: x[q] = xa + g.u(1.0, 3.0) * s * n, v[q] = va; break;                                  // parallel
        default: x[q] = xa + g.u(1.5, 3.0) * s * n, v[q] = va - 1.0 * n + g.u(1.0, 20.0) * t; break;  // grazing
      }
      ib[q] = (q % 2 == 0) ? ia - 1 - q : ia + 1 + q;  // both operand orders
      for (int k = 0; k < D; ++k) {
        xb[k][q] = x[q][k];
        vb[k][q] = v[q][k];
      }
      tb[q] = ttb;
      rs[q] = s;
    }
    predict_pairs<D, B>(ia, xa, va, ta, Lanes<B>{ib, xb, vb, tb, rs}, out);
    for (int q = 0; q < B; ++q) {
      const double ref = predict_pair<D>(ia, xa, va, ta, ib[q], x[q], v[q], tb[q], rs[q]);
      INFO("D=" << D << " batch " << batch << " lane " << q);
      CHECK(bitwise_equal(out[q], ref));
      if (ref == no_event()) ++none;
      else if (ref == std::max(ta, tb[q])) ++now;
      else ++events;
    }
  }
  CHECK(events > 2000);
  CHECK(none > 2000);
  CHECK(now > 500);
}

TEST_CASE("pair prediction: the lane form gives the bits of predict_pair", "[hard_sphere][predict]") {
  lanes_against_scalar<2>(101);
  lanes_against_scalar<3>(102);
}

// predict_box_walls (the lane form) against predict_wall on each wall, bit
// for bit: particles inside, touching and beyond the walls, moving towards,
// away and parallel.
template <int D>
void walls_against_scalar(unsigned long seed) {
  Rng g(seed);
  const double L[3] = {0.1, 0.25, 0.02};
  long hits = 0, now = 0, none = 0;
  for (int i = 0; i < 20000; ++i) {
    const double R = g.u(2e-4, 3e-3);
    Vec<D> x, v = g.vec<D>(2.0);
    for (int k = 0; k < D; ++k) {
      const int kind = static_cast<int>(g.u(0.0, 5.0));
      x[k] = kind == 0 ? R : kind == 1 ? L[k] - R : kind == 2 ? g.u(-R, 2 * R) : g.u(0.0, L[k]);
      if (g.u(0.0, 1.0) < 0.1) v[k] = 0.0;
    }
    const double t = g.u(0.0, 1e-3);
    double out[2 * D];
    predict_box_walls<D>(x, v, t, R, L, out);
    for (int w = 0; w < 2 * D; ++w) {
      const int axis = w / 2, side = w % 2;
      const double ref = predict_wall<D>(x, v, t, R, axis, side ? L[axis] : 0.0, side ? 1 : -1);
      INFO("D=" << D << " case " << i << " wall " << w);
      CHECK(bitwise_equal(out[w], ref));
      if (ref == no_event()) ++none;
      else if (ref == t) ++now;
      else ++hits;
    }
  }
  CHECK(hits > 1000);
  CHECK(now > 1000);
  CHECK(none > 1000);
}

TEST_CASE("wall prediction: the lane form gives the bits of predict_wall", "[hard_sphere][predict]") {
  walls_against_scalar<2>(111);
  walls_against_scalar<3>(112);
}

TEST_CASE("pair prediction: huge and tiny velocities, large reference times", "[hard_sphere][predict]") {
  const double s = 3e-3, L = 7e-3;
  const Vec<3> d = unit(kQ(make<3>({0.3, 1.0, -0.2})));
  for (double V : {1e8, 1e3, 1.0, 1e-6, 1e-12}) {
    for (double t_ref : {0.0, 1e-3, 1e3}) {
      // head-on, closing speed V, centre distance L
      const double t3 = predict_pair<3>(4, L * d, -0.25 * V * d, t_ref, 2, Vec<3>::zero(), 0.75 * V * d, t_ref, s);
      const double t2 = predict_pair<2>(4, make<2>({0.0, L}), make<2>({0.0, -V}), t_ref, 2, make<2>({0.0, 0.0}),
                                        make<2>({0.0, 0.0}), t_ref, s);
      const double expect = (L - s) / V;
      INFO("V=" << V << " t_ref=" << t_ref);
      CHECK(std::abs((t3 - t_ref) - expect) <= 1e-14 * expect + 4e-16 * t_ref);
      CHECK(std::abs((t2 - t_ref) - expect) <= 1e-14 * expect + 4e-16 * t_ref);
      CHECK(t3 >= t_ref);
    }
  }
}

TEST_CASE("pair prediction depends only on the stored states, not on their reference times", "[hard_sphere][predict]") {
  Rng g(93);
  for (int i = 0; i < 1000; ++i) {
    const double s = 2e-3;
    const Vec<2> xa = g.vec<2>(3 * s), xb = g.vec<2>(3 * s), va = g.vec<2>(1.0), vb = g.vec<2>(1.0);
    const double ta = 0.01, tb = 0.0105;
    const double t = predict_pair<2>(0, xa, va, ta, 1, xb, vb, tb, s);
    // the same flight of a, stored at an earlier time
    const double dt = 2e-4;
    const double t_early = predict_pair<2>(0, xa - dt * va, va, ta - dt, 1, xb, vb, tb, s);
    if (t == no_event()) continue;
    CHECK(std::abs(t - t_early) <= 1e-12);
  }
}

TEST_CASE("wall prediction on both sides of each axis (eq 2.32)", "[hard_sphere][predict]") {
  const double R = 1.5e-3, t_ref = 0.2;
  const Vec<3> x = make<3>({0.05, 0.1, 0.02});
  const double lo[3] = {0.0, 0.0, 0.0}, hi[3] = {0.12, 0.4, 0.03};
  for (int k = 0; k < 3; ++k) {
    Vec<3> v = make<3>({0.3, -0.7, 0.2});
    // towards the high wall
    v[k] = 0.9;
    CHECK(std::abs(predict_wall<3>(x, v, t_ref, R, k, hi[k], +1) - (t_ref + (hi[k] - R - x[k]) / 0.9)) <= 1e-15);
    CHECK(predict_wall<3>(x, v, t_ref, R, k, lo[k], -1) == no_event());
    // towards the low wall
    v[k] = -0.6;
    CHECK(std::abs(predict_wall<3>(x, v, t_ref, R, k, lo[k], -1) - (t_ref + (x[k] - R - lo[k]) / 0.6)) <= 1e-15);
    CHECK(predict_wall<3>(x, v, t_ref, R, k, hi[k], +1) == no_event());
    // parallel
    v[k] = 0.0;
    CHECK(predict_wall<3>(x, v, t_ref, R, k, hi[k], +1) == no_event());
    CHECK(predict_wall<3>(x, v, t_ref, R, k, lo[k], -1) == no_event());
    // touching or overlapping: now if approaching, no event if receding
    Vec<3> xt = x;
    // (touching is "to round-off": hi - R + 0 need not be exactly R from hi)
    for (double ov : {0.0, 0.1 * R, 1.2 * R}) {
      const double slack = ov == 0.0 ? 1e-15 : 0.0;
      xt[k] = hi[k] - R + ov;
      v[k] = 0.2;
      CHECK(std::abs(predict_wall<3>(xt, v, t_ref, R, k, hi[k], +1) - t_ref) <= slack);
      v[k] = -0.2;
      CHECK(predict_wall<3>(xt, v, t_ref, R, k, hi[k], +1) == no_event());
      xt[k] = lo[k] + R - ov;
      CHECK(std::abs(predict_wall<3>(xt, v, t_ref, R, k, lo[k], -1) - t_ref) <= slack);
      v[k] = 0.2;
      CHECK(predict_wall<3>(xt, v, t_ref, R, k, lo[k], -1) == no_event());
    }
  }
  // 2-D, and the normal of the collision that follows: n = into * e_axis
  Body<2> a = body<2>(1e-4, R, make<2>({0.05, 0.1}), make<2>({-0.4, 0.3}), make<1>({0.0}));
  const double t = predict_wall<2>(a.x, a.v, t_ref, R, 0, 0.0, -1);
  CHECK(std::abs(t - (t_ref + (0.05 - R) / 0.4)) <= 1e-15);
  a.x = a.x + (t - t_ref) * a.v;
  CHECK(std::abs(a.x[0] - R) <= 1e-15);
  collide_wall(params(0.8, 0.0, 0.0), a, make<2>({-1.0, 0.0}));
  CHECK(std::abs(a.v[0] - 0.32) <= 1e-15);
  CHECK(std::abs(a.v[1] - 0.3) <= 1e-15);
  CHECK(predict_wall<2>(a.x, a.v, t, R, 0, 0.0, -1) == no_event());
}

}  // namespace
