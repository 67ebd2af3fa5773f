// Equation of state of the event-driven hard-sphere model: an
// elastic (e = 1), smooth (mu = 0) hard-disc gas in a closed square box at
// area fractions 0.1-0.5, and the 3-D analogue, a hard-sphere gas in a closed
// cube at volume fractions 0.1-0.4; no gravity, box walls, the stepper of
// `dpm run` (make_simulation) and its cumulative collision counters
// (Ledger::collisions, Ledger::wall_collisions, the `collisions` and
// `wall_collisions` series columns).
//
// Literature
// ----------
// - Hard discs: D. Henderson, Mol. Phys. 30, 971 (1975):
//     Z = P/(n kT) = (1 + eta^2/8) / (1 - eta)^2,  eta = n pi sigma^2 / 4.
//   Its series 1 + 2 eta + 3.125 eta^2 + 4.25 eta^3 reproduces the exact
//   B2 (2 eta) and B3 (3.128 eta^2). Against the virial series summed to
//   B10 (coefficients of N. Clisby and B. M. McCoy, J. Stat. Phys. 122, 15
//   (2006); geometric tail) Henderson's Z - 1 is within 0.02 % for
//   eta <= 0.2 and high by 0.05 % at eta = 0.3, 0.2 % at 0.4, 0.6 % at 0.5.
// - Hard spheres: N. F. Carnahan and K. E. Starling, J. Chem. Phys. 51, 635
//   (1969): Z = (1 + eta + eta^2 - eta^3) / (1 - eta)^3, eta = n pi sigma^3/6;
//   its Z - 1 is low by at most about 0.35 % against the same virial series
//   for eta <= 0.4.
// - Contact value of the pair distribution from the virial theorem,
//   Z - 1 = (pi/2) n sigma^2 g(sigma) = 2 eta g (discs) and
//   Z - 1 = (2 pi/3) n sigma^3 g(sigma) = 4 eta g (spheres):
//     g = (1 - 7 eta/16) / (1 - eta)^2          (Henderson),
//     g = (1 - eta/2) / (1 - eta)^3             (Carnahan-Starling).
// - Enskog collision frequency per particle, from the flux of pairs at
//   contact: n g(sigma) times the cross-section (2 sigma in 2-D, pi sigma^2
//   in 3-D) times the mean relative speed (sqrt(pi kT/m) in 2-D,
//   4 sqrt(kT/(pi m)) in 3-D):
//     Gamma = 2 n sigma g sqrt(pi kT/m)      (discs),
//     Gamma = 4 n sigma^2 g sqrt(pi kT/m)    (spheres).
//   The two relations are one: each collision carries the impulse J = m u_n
//   (equal masses, e = 1), whose mean over collisions at equilibrium is
//   <J> = sqrt(pi m kT); the virial theorem gives Z - 1 = Gamma sigma <J> /
//   (2 d kT), with the formulas above in either dimension. kT is the
//   translational kinetic energy per degree of freedom, 2 E_kin / (d N),
//   constant in the elastic gas (spins stay 0 without friction).
//
// The closed box
// --------------
// Centres move in a box of side L' = L - sigma (volume V = L'^d, wall area
// S = 2 d L'^(d-1)). The virial theorem of the closed box, with the wall
// impulses acting at the centres' planes of closest approach, is exact at
// equilibrium:
//   (I)  L' F = d N kT + C sigma <J> - [sum m (x - L/2).v] / t,
// F the sum over the d axes of the mean force on one wall, F = (W/t) m
// <|u_n|>_wall with <|u_n|> = sqrt(pi kT/(2m)) over the wall collisions, C
// and W the pair and wall collision rates (counts / t), and the last term the
// change of the virial over the measuring time (measured here from the two
// snapshots; up to about 1 % of the other terms in these runs). (I) involves no equation of
// state: it checks that the pair and the wall collisions exchange momentum
// as they should. By the contact theorem it is also the wall pressure:
// the wall collision rate per area is rho_contact sqrt(kT/(2 pi m)) and
// P_wall = rho_contact kT.
// The bulk density n_b in the middle of the box is lower than N/V: the walls
// adsorb Gamma_a particles per area, and near a wall a particle has fewer
// partners. To first order in S/V (mechanical definition of the wall
// tension gamma, P_T deficit near a wall; Gibbs' adsorption Gamma_a =
// -d gamma/d mu), (I) becomes
//   C = (1/2) n_b V Gamma(n_b) - (d/sigma) sqrt(kT/(pi m)) (Gamma_a + (d-1)/d beta gamma) S,
//   N = n_b V + Gamma_a S,
// which is what the test predicts, with gamma and Gamma_a of the
// scaled-particle theory (SPT; the cavity work W(r) = -kT ln(1 - n v(r))
// matched at r = sigma/2 to P v(r) + surface terms; planes of closest approach):
//   2-D: beta gamma sigma = -(2/pi) eta^2/(1-eta)^2,       Gamma_a sigma = (4/pi) eta^2/(1+eta);
//   3-D: beta gamma sigma^2 = -(9/(2pi)) eta^2 (1+eta)/(1-eta)^3,   Gamma_a sigma^2 = (9/pi) eta^2/(1+2 eta).
// (The 3-D forms are also Rosenfeld's fundamental-measure result and are
// exact to O(eta^2); the 2-D forms exceed the exact low-density wall terms,
// Gamma_a = (2/3) n^2 sigma^3, beta gamma = -(1/3) n^2 sigma^3, by 3 pi/8 = 1.18.)
// With N = 2500 discs the walls lower the collision rate below (1/2) N
// Gamma(N/V) by 1.3 % (eta = 0.1) to 7.1 % (eta = 0.5), with 2744 spheres
// by 8.8 % (eta = 0.1) to 30 % (eta = 0.4); the centres within one diameter
// of a wall are 3 % to 6 % of the discs and 23 % to 34 % of the spheres.
// Without the correction the test could not tell these from a bug.
//
// Tolerances (relative)
// ---------------------
// Collision rate C, |C_measured / C_predicted - 1| <= sum of
//   statistics   4 / sqrt(C t): the count of a stationary process; the
//                variance of the counts in blocks of 10-50 sigma/v0 measured
//                0.6-1.0 times the Poisson value (2-D, eta = 0.1 and 0.4), so
//                this is 4 standard deviations (0.9-1.6 % here);
//   EOS          1 % (Henderson) or 0.5 % (Carnahan-Starling): the bounds
//                of their error in Z - 1 quoted above;
//   walls        u times the size of the first-order wall correction,
//                C_bulk / C_predicted - 1 with C_bulk = (1/2) N Gamma(N/V)
//                the rate without walls (0.013-0.076 in 2-D, 0.097-0.44 in 3-D): u = 0.2 in 2-D (the SPT factor 1.18
//                at low density; the 4 corners add 1/(4 L') of the wall term
//                at second virial order, < 0.4 %), u = 0.1 in 3-D (SPT is
//                exact at O(eta^2) and within 3.5 % of the Carnahan-Starling
//                consistent White-Bear functional for eta <= 0.4; the 12 edges
//                add (2/pi) sigma^2/L'^2 of the bulk rate at second virial
//                order, 3 % of the wall term at L' = 15, more at higher density).
//   Checked offline with larger boxes: at eta = 0.4 in 3-D the deviation is
//   -2.4 %, -1.4 %, -0.8 % for L' = 15.3, 21.9, 28.4 sigma (N = 2744, 8000,
//   17576), at eta = 0.3 -1.6 %, -1.0 % for L' = 16.9, 24.1: a finite-size
//   residual of 3-7 % of the wall correction that shrinks with the box (not
//   a collision deficit of the processor); in 2-D 400 discs (wall
//   corrections of 3 % to 19 %) agree within 0.5 % at eta = 0.1, 0.3, 0.5,
//   and 2500 discs over 10x longer runs (eta = 0.1, 0.4) within 0.11 %.
// Virial identity (I): 4 sqrt(1/W + 1/C) (W, C: the counts; long runs of
//   6e4 wall collisions scatter by 0.2-0.6 %, about 1/sqrt(W)).
//
// Measured values: the table at the end of this file. CPU time of the file
// in the Release build (g++ 12, -O3 -march=native, one thread): about 27 s
// (ctest -j2 on this 2-core machine: 26 s wall), half to three quarters of it
// in the hard-sphere stepper's neighbour-list rebuilds (one per step here).
#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "core/placement/particles.hpp"
#include "core/scene/scene.hpp"
#include "core/steppers/simulation.hpp"

using namespace dpm;

namespace {

constexpr double kPi = 3.14159265358979323846;

// ---- theory (lengths in sigma, kT/m in (sigma / time)^2) ----------------------

double particle_volume(int dim) { return dim == 2 ? kPi / 4 : kPi / 6; }

double eos_z(int dim, double eta) {  // Henderson (2-D), Carnahan-Starling (3-D)
  if (dim == 2) return (1 + eta * eta / 8) / ((1 - eta) * (1 - eta));
  return (1 + eta + eta * eta - eta * eta * eta) / std::pow(1 - eta, 3);
}
double contact_g(int dim, double eta) {
  if (dim == 2) return (1 - 7 * eta / 16) / ((1 - eta) * (1 - eta));
  return (1 - eta / 2) / std::pow(1 - eta, 3);
}
double enskog_frequency(int dim, double n, double kT_m) {  // per particle
  return (dim == 2 ? 2.0 : 4.0) * n * contact_g(dim, n * particle_volume(dim)) * std::sqrt(kPi * kT_m);
}
double spt_wall_tension(int dim, double eta) {  // beta gamma sigma^(d-1)
  if (dim == 2) return -(2 / kPi) * eta * eta / ((1 - eta) * (1 - eta));
  return -(9 / (2 * kPi)) * eta * eta * (1 + eta) / std::pow(1 - eta, 3);
}
double spt_adsorption(int dim, double eta) {  // Gamma_a sigma^(d-1)
  if (dim == 2) return (4 / kPi) * eta * eta / (1 + eta);
  return (9 / kPi) * eta * eta / (1 + 2 * eta);
}

struct Prediction {
  double eta_bulk = 0;   // n_b v_1
  double rate = 0;       // pair collisions per unit time, walls to first order
  double rate_bulk = 0;  // (1/2) N Gamma(N/V): no walls
  double pressure = 0;   // wall pressure P_b - 2 (d-1) gamma / L', per unit particle mass
  double wall_size() const { return std::abs(rate_bulk / rate - 1.0); }
};

Prediction predict(int dim, long n_particles, double Lp, double kT_m) {
  const double V = std::pow(Lp, dim), S = 2.0 * dim * std::pow(Lp, dim - 1), v1 = particle_volume(dim);
  double nb = n_particles / V;
  for (int it = 0; it < 200; ++it) nb = (n_particles - spt_adsorption(dim, nb * v1) * S) / V;
  const double eta = nb * v1;
  Prediction p;
  p.eta_bulk = eta;
  p.rate =
      0.5 * nb * V * enskog_frequency(dim, nb, kT_m) -
      dim * std::sqrt(kT_m / kPi) * (spt_adsorption(dim, eta) + (dim - 1.0) / dim * spt_wall_tension(dim, eta)) * S;
  p.rate_bulk = 0.5 * n_particles * enskog_frequency(dim, n_particles / V, kT_m);
  // force on a wall = force across a parallel plane in the middle, P_b L'^(d-1) - gamma times the
  // perimeter 2 (d-1) L'^(d-2) of the plane's section of the box; per wall area:
  p.pressure = kT_m * (nb * eos_z(dim, eta) - 2.0 * (dim - 1) * spt_wall_tension(dim, eta) / Lp);
  return p;
}

// ---- the gas -------------------------------------------------------------------

struct GasCase {
  int dim = 2;
  double phi = 0.3;         // N v_1 / L'^d
  int side = 50;            // N = side^dim, started on a square / cubic lattice
  double list_size = 5.0;   // hard_sphere.neighbor_list_size (D_nblist)
  double dt = 0.05;         // DT, sigma / v0 (v0: rms speed per component)
  double t_equil = 20.0;    // discarded, sigma / v0
  double t_measure = 50.0;  // sigma / v0
  unsigned seed = 1;
};

struct GasRun {
  long n = 0;
  double Lp = 0;    // L - sigma, in sigma
  double kT_m = 0;  // (sigma / time)^2, time unit sigma / v0
  double t = 0;     // measuring time
  long pairs = 0, walls = 0;
  double virial_change = 0;  // [sum (x - L/2).v]_t0^t1, sigma^2 / time (per unit mass)
  double energy_drift = 0;
  long impulsive = 0, processed = 0;
  double max_overlap = 0;
  double cpu = 0;
};

GasRun run_gas(const GasCase& g) {
  const auto c0 = std::chrono::steady_clock::now();
  const int D = g.dim;
  const double sigma = 1e-3, rho = 2500.0, v0 = 1.0;  // time unit sigma / v0 = 1 ms
  const long n = std::lround(std::pow(g.side, D));
  const double Lp = std::pow(n * particle_volume(D) / g.phi, 1.0 / D);
  const double L = (Lp + 1.0) * sigma, pitch = Lp / g.side * sigma;
  std::ostringstream t;
  t.precision(17);
  t << "[scene]\nname = \"eos\"\ndimension = " << D << "\nduration = 1.0\n[domain]\nwidth = " << L << "\nheight = " << L
    << "\n";
  if (D == 3) t << "depth = " << L << "\n";
  t << "[time]\ndt = " << g.dt * sigma / v0 << "\n[particles]\nmodel = \"hard-sphere\"\n"
    << "[[particles.species]]\nname = \"a\"\ndensity = " << rho << "\ndiameter = " << sigma
    << "\ncount = 1\nplacement = { kind = \"lattice\", region = [0.0, " << L << ", 0.0, " << L;
  if (D == 3) t << ", 0.0, " << L;
  t << "] }\n[collisions]\nrestitution = 1.0\nfriction = 0.0\ntangential_restitution = 0.0\n"
    << "wall = { restitution = 1.0, friction = 0.0, tangential_restitution = 0.0 }\n"
    << "[effects]\ngravity = false\n"
    // the list is rebuilt when a particle has moved 1/8 of its margin; DT
    // keeps a step's largest displacement below 3/8 of the margin
    << "[hard_sphere]\nneighbor_list_size = " << g.list_size << "\nneighbor_list_interval = 1000000\n";
  const Scene s = parse_scene_text(t.str(), "hard-sphere equation-of-state scene");

  HostParticles p;  // lattice in the box of the centres, Gaussian velocities
  p.dimension = D;
  Rng rng(g.seed);
  const double mass = rho * kPi / 6 * sigma * sigma * sigma;
  for (long q = 0; q < n; ++q) {
    long r = q;
    for (int k = 0; k < D; ++k) {
      p.position.push_back(0.5 * sigma + (r % g.side + 0.5) * pitch);
      r /= g.side;
      p.velocity.push_back(v0 * rng.normal());
    }
    for (int k = 0; k < p.spin_dim(); ++k) p.angular_velocity.push_back(0.0);
    p.radius.push_back(0.5 * sigma);
    p.mass.push_back(mass);
    p.species.push_back(0);
    p.id.push_back(static_cast<int>(q));
  }
  double v2 = 0;  // kinetic energy exactly D/2 N m v0^2
  for (double v : p.velocity) v2 += v * v;
  for (double& v : p.velocity) v *= std::sqrt(D * n * v0 * v0 / v2);
  check_initial_state(s, p);

  auto sim = make_simulation(s, p, "serial");
  const double e0 = sim->ledger().kinetic;
  auto virial = [&](const HostParticles& q) {
    double sum = 0;
    for (long i = 0; i < n * D; ++i) sum += (q.position[i] - 0.5 * L) * q.velocity[i];
    return sum / (sigma * v0);
  };
  const long steps_eq = std::lround(g.t_equil / g.dt), steps = std::lround(g.t_measure / g.dt);
  for (long k = 0; k < steps_eq; ++k) sim->advance();
  const Ledger l0 = sim->ledger();
  const double b0 = virial(sim->snapshot());
  for (long k = 0; k < steps; ++k) sim->advance();
  const Ledger l1 = sim->ledger();
  GasRun run;
  run.n = n;
  run.Lp = Lp;
  run.kT_m = 2.0 * l1.kinetic / (D * n * mass) / (v0 * v0);
  run.t = steps * g.dt;
  run.pairs = l1.collisions - l0.collisions;
  run.walls = l1.wall_collisions - l0.wall_collisions;
  run.virial_change = virial(sim->snapshot()) - b0;
  run.energy_drift = std::abs(l1.kinetic + l1.rotational - e0) / e0;
  run.impulsive = l1.sliding_collisions + l1.sticking_collisions;
  run.processed = l1.collisions + l1.wall_collisions;
  run.max_overlap = l1.max_overlap;
  run.cpu = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
  return run;
}

void check_equation_of_state(const GasCase& g) {
  const GasRun r = run_gas(g);
  const int D = g.dim;
  const Prediction pr = predict(D, r.n, r.Lp, r.kT_m);
  const double c = r.pairs / r.t;  // pair collisions per unit time
  const double deviation = c / pr.rate - 1.0;
  const double tol_stat = 4.0 / std::sqrt(static_cast<double>(r.pairs));
  const double tol_eos = D == 2 ? 0.01 : 0.005;
  const double tol_wall = (D == 2 ? 0.2 : 0.1) * pr.wall_size();
  const double tol = tol_stat + tol_eos + tol_wall;
  // (I): L' F + [virial] / t = d N kT + C sigma <J>, per unit mass
  const double wall_side = r.Lp * (r.walls / r.t) * std::sqrt(kPi * r.kT_m / 2) + r.virial_change / r.t;
  const double pair_side = D * r.n * r.kT_m + c * std::sqrt(kPi * r.kT_m);
  const double identity = wall_side / pair_side - 1.0;
  const double tol_identity = 4.0 * std::sqrt(1.0 / r.walls + 1.0 / r.pairs);
  // wall pressure from the wall collisions (contact theorem) against the EOS
  const double p_wall = (r.walls / r.t) / (2.0 * D * std::pow(r.Lp, D - 1)) * std::sqrt(2 * kPi * r.kT_m);
  std::printf(
      "hard-sphere EOS %d-D eta %.2f: N %ld, L' %.2f sigma, %ld pair + %ld wall collisions in %.0f sigma/v0 (%.1f s): "
      "collisions per particle and sigma/v0 %.4f, predicted %.4f (Enskog at N/V without walls %.4f): ratio %.4f, "
      "tolerance %.4f = %.4f stat + %.4f EOS + %.4f walls; identity (I) %+.4f (tolerance %.4f); "
      "wall pressure / predicted %.4f; bulk eta %.4f\n",
      D, g.phi, r.n, r.Lp, r.pairs, r.walls, r.t, r.cpu, 2 * c / r.n, 2 * pr.rate / r.n, 2 * pr.rate_bulk / r.n,
      c / pr.rate, tol, tol_stat, tol_eos, tol_wall, identity, tol_identity, p_wall / pr.pressure, pr.eta_bulk);
  INFO("N = " << r.n << ", L' = " << r.Lp << " sigma, kT/m = " << r.kT_m << ", t = " << r.t << ", C = " << r.pairs
              << ", W = " << r.walls << ", bulk eta = " << pr.eta_bulk);
  INFO("pair collision rate " << c << " predicted " << pr.rate << " (without walls " << pr.rate_bulk << ")");
  INFO("identity (I): wall side " << wall_side << ", kinetic + pair side " << pair_side);
  // bookkeeping of the elastic smooth gas
  CHECK(r.energy_drift < 1e-12);
  CHECK(r.impulsive == r.processed);  // every collision exchanged momentum
  CHECK(r.max_overlap < 1e-9);
  CHECK(r.pairs > 50000);
  CHECK(std::abs(identity) < tol_identity);
  CHECK(std::abs(deviation) < tol);
}

}  // namespace

TEST_CASE("hard-sphere EOS: the formulas are consistent (virial route, low-density wall terms)", "[hard-sphere][eos]") {
  for (double eta : {0.05, 0.2, 0.4}) {
    // Z - 1 = (pi/2) n sigma^2 g (2-D), (2 pi/3) n sigma^3 g (3-D)
    CHECK(eos_z(2, eta) - 1 == Approx(2 * eta * contact_g(2, eta)).epsilon(1e-14));
    CHECK(eos_z(3, eta) - 1 == Approx(4 * eta * contact_g(3, eta)).epsilon(1e-14));
    // Gamma sigma <J> / (2 d kT) = Z - 1 with <J> = sqrt(pi m kT) (m = kT = 1)
    for (int d : {2, 3}) {
      const double n = eta / particle_volume(d);
      CHECK(enskog_frequency(d, n, 1.0) * std::sqrt(kPi) / (2 * d) == Approx(eos_z(d, eta) - 1).epsilon(1e-14));
    }
  }
  // second virial coefficients: B2 n = 2 eta (discs), 4 eta (spheres)
  CHECK((eos_z(2, 1e-6) - 1) / 1e-6 == Approx(2.0).epsilon(1e-5));
  CHECK((eos_z(3, 1e-6) - 1) / 1e-6 == Approx(4.0).epsilon(1e-5));
  // low-density wall terms: exact Gamma_a = n^2 * (integral over the wall
  // layer of the excluded volume cut off by the wall): (2/3) n^2 sigma^3
  // (discs), (pi/4) n^2 sigma^4 (spheres); Gibbs: gamma = -kT Gamma_a / 2
  const double eta = 1e-4;
  const double n2 = eta / particle_volume(2), n3 = eta / particle_volume(3);
  CHECK(spt_adsorption(3, eta) == Approx(kPi / 4 * n3 * n3).epsilon(1e-3));
  CHECK(spt_wall_tension(3, eta) == Approx(-kPi / 8 * n3 * n3).epsilon(1e-3));
  CHECK(spt_adsorption(2, eta) / (2.0 / 3.0 * n2 * n2) == Approx(3 * kPi / 8).epsilon(1e-3));
  CHECK(spt_wall_tension(2, eta) / (-1.0 / 3.0 * n2 * n2) == Approx(3 * kPi / 8).epsilon(1e-3));
}

// One case per test (ctest runs them two at a time). Durations: ~10 (low
// density) to ~140 (high density) collisions per particle discarded, then
// >= 6.5e4 pair collisions counted. DT and D_nblist: see run_gas.

TEST_CASE("hard-sphere EOS: 2-D elastic discs, area fraction 0.1, collision rate = Enskog-Henderson",
          "[hard-sphere][eos]") {
  check_equation_of_state({2, 0.1, 50, 8.0, 0.15, 20.0, 100.0, 1});
}
TEST_CASE("hard-sphere EOS: 2-D elastic discs, area fraction 0.2, collision rate = Enskog-Henderson",
          "[hard-sphere][eos]") {
  check_equation_of_state({2, 0.2, 50, 6.0, 0.1, 20.0, 50.0, 2});
}
TEST_CASE("hard-sphere EOS: 2-D elastic discs, area fraction 0.3, collision rate = Enskog-Henderson",
          "[hard-sphere][eos]") {
  check_equation_of_state({2, 0.3, 50, 5.0, 0.07, 20.0, 30.0, 3});
}
TEST_CASE("hard-sphere EOS: 2-D elastic discs, area fraction 0.4, collision rate = Enskog-Henderson",
          "[hard-sphere][eos]") {
  check_equation_of_state({2, 0.4, 50, 5.0, 0.06, 20.0, 20.0, 4});
}
TEST_CASE("hard-sphere EOS: 2-D elastic discs, area fraction 0.5, collision rate = Enskog-Henderson",
          "[hard-sphere][eos]") {
  check_equation_of_state({2, 0.5, 50, 5.0, 0.06, 20.0, 15.0, 5});
}
TEST_CASE("hard-sphere EOS: 3-D elastic spheres, volume fraction 0.1, collision rate = Enskog-Carnahan-Starling",
          "[hard-sphere][eos]") {
  check_equation_of_state({3, 0.1, 14, 5.0, 0.1, 10.0, 30.0, 6});
}
TEST_CASE("hard-sphere EOS: 3-D elastic spheres, volume fraction 0.2, collision rate = Enskog-Carnahan-Starling",
          "[hard-sphere][eos]") {
  check_equation_of_state({3, 0.2, 14, 4.0, 0.07, 10.0, 20.0, 7});
}
TEST_CASE("hard-sphere EOS: 3-D elastic spheres, volume fraction 0.3, collision rate = Enskog-Carnahan-Starling",
          "[hard-sphere][eos]") {
  check_equation_of_state({3, 0.3, 14, 3.0, 0.035, 8.0, 12.0, 8});
}
TEST_CASE("hard-sphere EOS: 3-D elastic spheres, volume fraction 0.4, collision rate = Enskog-Carnahan-Starling",
          "[hard-sphere][eos]") {
  check_equation_of_state({3, 0.4, 14, 3.0, 0.035, 6.0, 10.0, 9});
}

// Measured with this file's seeds (g++ 12 -O3 -march=native, Serial backend,
// one thread; about 28 s CPU for the file). Gamma = 2 C / N: pair collisions
// per particle and sigma/v0 (kT/m = v0^2); "no walls" = Enskog at N/V.
//
//  d  eta   N     L'/sigma  C       W      Gamma    predicted  no walls  ratio   tol     (I)      tol    P_wall/pred
//  2  0.1  2500  140.1    65865   3523   0.5267   0.5260     0.5328    1.0012  0.0282  -0.0022  0.069  1.003
//  2  0.2  2500   99.1    78776   3095   1.2604   1.2586     1.2871    1.0014  0.0288  -0.0234  0.073  0.987
//  2  0.3  2500   80.9    87112   3040   2.3207   2.3202     2.4007    1.0002  0.0305  +0.0140  0.074  1.012
//  2  0.4  2500   70.1    97787   3111   3.9154   3.9350     4.1374    0.9950  0.0331  -0.0006  0.073  0.997
//  2  0.5  2500   62.7   122343   3691   6.5250   6.5531     7.0524    0.9957  0.0367  -0.0056  0.067  0.990
//  3  0.1  2744   24.3    65770  12012   1.5979   1.6092     1.7645    0.9930  0.0303  +0.0049  0.040  1.005
//  3  0.2  2744   19.3   110336  14863   4.0170   4.0539     4.7603    0.9909  0.0345  -0.0026  0.035  0.992
//  3  0.3  2744   16.9   127046  15365   7.7134   7.8599    10.0666    0.9814  0.0443  +0.0034  0.034  0.989
//  3  0.4  2744   15.3   186393  21424  13.5719  13.9594    20.0601    0.9722  0.0580  -0.0046  0.029  0.974
//
// Three other seed sets gave rate ratios 0.994-1.007 (2-D) and 0.971-1.001
// (3-D, the same trend with eta as above), identities within 0.029.
