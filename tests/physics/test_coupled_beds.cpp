// The homogeneous-inflow bed of thesis ch. 4 (cases/homogeneous_bed.toml)
// with both particle models: in the fluidised bed the time-averaged
// pressure drop from the distributor to the top equals the bed weight per
// cross-section with the virtual depth of eq 3.12 (a check of the two-way
// coupling: the reaction of the drag on the gas carries the bed's weight);
// the energy ledger of eq 4.12 stays constant while the gas feeds the
// collisions.
#include <catch2/catch.hpp>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "core/gas/gas_solver.hpp"
#include "core/placement/particles.hpp"
#include "core/scene/scene.hpp"
#include "core/steppers/simulation.hpp"
#include "kernels/laws/drag.hpp"
#include "kernels/laws/gas.hpp"
#include "tests/support/helpers.hpp"

using namespace dpm;

namespace {

const double kUmf = 1.78;  // m/s, Wen & Yu for 4 mm aluminium in air (thesis ch. 4)

Scene bed(const std::string& model, double duration, const std::vector<std::string>& more = {}) {
  std::vector<std::string> o = {"scene.duration=" + std::to_string(duration), "particles.model=\"" + model + "\""};
  o.insert(o.end(), more.begin(), more.end());
  return parse_scene(dpm::test::source_file("cases/homogeneous_bed.toml"), o);
}

// Mean of a row of cells' pressures.
double row_pressure(const GasSolver& g, int j) {
  double s = 0.0;
  for (int i = 1; i <= g.nx(); ++i) s += g.pressure(i, j);
  return s / g.nx();
}

// The pressure difference from the distributor (y = 0) to the top (y =
// height), each linearly extrapolated from the two nearest rows of cell
// centres.
double distributor_to_top(const GasSolver& g) {
  const int ny = g.ny();
  const double bottom = 1.5 * row_pressure(g, 1) - 0.5 * row_pressure(g, 2);
  const double top = 1.5 * row_pressure(g, ny) - 0.5 * row_pressure(g, ny - 1);
  return bottom - top;
}

void check_pressure_drop(const std::string& model) {
  // 1.5 u_mf for the first 0.3 s, so that the bed is fluidised before the
  // flow drops to 1.2 u_mf (a lattice falling into 1.2 u_mf collapses
  // inelastically in the hard-sphere model, see the scene file); the average
  // over 0.6-2.5 s
  // over 0.6-2.5 s. At 1.2 u_mf the hard-sphere bed is dense: when it
  // falls back after the switch (t ~ 0.55 s) some particles take part in a
  // few thousand collisions within one step, then the bed moves on (the
  // largest count per step in the series rows after that is ~300); the
  // collision limit is raised for that, as its message advises for a bed
  // that is dense but still moving.
  const std::string inflow = std::to_string(1.5 * kUmf), run = std::to_string(1.2 * kUmf);
  const Scene s = bed(model, 2.5,
                      {"gas.boundaries=[{ side = \"bottom\", kind = \"influx\", velocity = " + inflow +
                           ", until = 0.3, inactive_velocity = " + run + " }, { side = \"top\", kind = \"pressure\" }]",
                       "time.output_interval=2.5", "hard_sphere.max_collisions_per_particle=20000"});
  const HostParticles p = place_particles(s);
  auto sim = make_simulation(s, p);
  const GasSolver& g = *sim->gas();
  const long steps = std::lround(s.duration / s.time.dt);
  double sum = 0.0;
  long n = 0;
  for (long k = 1; k <= steps; ++k) {
    sim->advance();
    if (sim->time() < 0.6 - 1e-9 || k % 10) continue;
    sum += distributor_to_top(g);
    ++n;
  }
  // minus the weight of the gas column itself
  const double rho_g = ideal_gas_density(s.gas.pressure, s.gas.molar_mass, s.gas.temperature);
  const double dp = sum / n - rho_g * s.effects.gravity_acceleration * s.domain.height;
  // the bed weight per cross-section: each particle's weight over the
  // virtual depth of its cells (eq 3.12), over the bed width
  double weight = 0.0;
  for (long i = 0; i < p.size(); ++i)
    weight += p.mass[i] * s.effects.gravity_acceleration / (2.0 * std::pow(3.0, -0.75) * 2.0 * p.radius[i]);
  weight /= s.domain.width;
  INFO(model << ": time-averaged pressure drop " << dp << " Pa over " << n << " samples, bed weight " << weight
             << " Pa, ratio " << dp / weight);
  CHECK(dp == Approx(weight).epsilon(0.03));
}

// The ledger of eq 4.12 over 0.1 s of the fluidised bed (after 0.5 s of
// fluidisation), relative to its value.
void check_ledger(const std::string& model, const std::vector<std::string>& more = {}) {
  std::vector<std::string> o = {"time.output_interval=0.6"};
  o.insert(o.end(), more.begin(), more.end());
  const Scene s = bed(model, 0.6, o);
  auto sim = make_simulation(s, place_particles(s));
  const long start = std::lround(0.5 / s.time.dt), steps = std::lround(s.duration / s.time.dt);
  for (long k = 0; k < start; ++k) sim->advance();
  const Ledger l0 = sim->ledger();
  double worst = 0.0;
  for (long k = start; k < steps; ++k) {
    sim->advance();
    if (k % 20 == 0) worst = std::max(worst, std::fabs(sim->ledger().total - l0.total));
  }
  const Ledger l1 = sim->ledger();
  worst = std::max(worst, std::fabs(l1.total - l0.total));
  INFO(model << ": total " << l0.total << " J, largest change " << worst << " J (" << worst / std::fabs(l0.total)
             << " relative); over the 0.1 s the gas gave " << l1.from_gas - l0.from_gas
             << " J and collisions dissipated " << l1.dissipated - l0.dissipated << " J ("
             << l1.collisions - l0.collisions << " collisions)");
  // the gas did work and collisions dissipated it: the ledger is not trivially constant
  CHECK(std::fabs(l1.from_gas - l0.from_gas) > 1e-3 * std::fabs(l0.total));
  CHECK(l1.dissipated - l0.dissipated > 1e-4 * std::fabs(l0.total));
  CHECK(worst < 1e-6 * std::fabs(l0.total));
}

}  // namespace

TEST_CASE("minimum fluidisation: a slow ramp of the gas gives Wen and Yu's u_mf within 10 % (3-D bed)",
          "[coupling][bed][umf]") {
  // 2,500 glass spheres of 2 mm poured into a box 40 mm wide and 20 mm
  // (10 D) deep, settled for 0.4 s without gas, then the influx ramped
  // linearly from 0 to 2 m/s (about 1.9 u_mf) over 1.6 s. The pressure drop
  // over the bed rises through the fixed bed (Ergun) to the bed weight and
  // stays there (the plateau, its mean between 1.4 and 1.85 u_mf, is
  // checked against the weight). u_mf is where the fixed-bed curve (a U +
  // b U^2, fitted to the points below 0.8 of the plateau) reaches the bed
  // weight per area, the balance Wen and Yu's correlation is built on.
  // Measured: +3.3 % (1.099 m/s; +5.9 % with the measured plateau, 4.5 %
  // above the weight, in place of the weight). A bed only 12 mm (6 D) deep
  // gave +9.4 % (+11.0 % with its plateau): its front and back walls loosen
  // the packing near them (void fraction 0.42-0.44), which raises u_mf, and
  // Wen and Yu's correlation is for beds without such walls. Round-off-level
  // changes of the packing move these estimates by about 2 %. (The 2-D analogue
  // of this bed measures 15 % below Wen and Yu: its settled void fraction
  // from eq 3.8 is 0.36-0.38 against 0.42 of a 3-D random packing.)
  const double d = 2e-3, rho_p = 2500.0;
  std::ostringstream o;
  o << "[scene]\nname = \"umf\"\ndimension = 3\nduration = 2.0\nseed = 3\n"
    << "[domain]\nwidth = 0.04\nheight = 0.12\ndepth = 0.02\n"
    << "[time]\ndt = 1.0e-4\noutput_interval = 2.0\n"
    << "[particles]\nmodel = \"soft-sphere\"\n"
    << "[[particles.species]]\nname = \"glass\"\ndensity = " << rho_p << "\ndiameter = " << d << "\ncount = 2500\n"
    << "placement = { kind = \"random\", region = [0.0, 0.04, 0.0, 0.1, 0.0, 0.02] }\n"
    << "[collisions]\nrestitution = 0.9\nfriction = 0.3\n[soft_sphere]\nnormal_stiffness = 1000.0\n"
    << "[gas]\ncells = [8, 24]\nboundaries = [\n"
    << "  { side = \"bottom\", kind = \"influx\", velocity = 0.0, from = 0.4, until = 2.0, ramp_to = 2.0 },\n"
    << "  { side = \"top\", kind = \"pressure\" } ]\n";
  const Scene s = parse_scene_text(o.str(), "umf.toml");
  const HostParticles p = place_particles(s);
  auto sim = make_simulation(s, p);
  const GasSolver& g = *sim->gas();
  const double rho_g = ideal_gas_density(s.gas.pressure, s.gas.molar_mass, s.gas.temperature);
  std::vector<double> U, dp;
  const long steps = std::lround(s.duration / s.time.dt);
  for (long k = 1; k <= steps; ++k) {
    sim->advance();
    if (k % 10 || sim->time() < 0.4 + 1e-9) continue;
    U.push_back(g.influx_velocity(0, sim->time()));
    dp.push_back(distributor_to_top(g) - rho_g * s.effects.gravity_acceleration * s.domain.height);
  }
  const double umf_wy =
      wen_yu_minimum_fluidisation_velocity(d, rho_p, rho_g, s.gas.viscosity, s.effects.gravity_acceleration);
  double plateau = 0.0;
  int np = 0;
  for (size_t k = 0; k < U.size(); ++k)
    if (U[k] > 1.4 * umf_wy && U[k] < 1.85 * umf_wy) {
      plateau += dp[k];
      ++np;
    }
  REQUIRE(np > 10);
  plateau /= np;
  // least squares of dp = a U + b U^2 over the fixed bed
  double s11 = 0, s12 = 0, s22 = 0, r1 = 0, r2 = 0;
  for (size_t k = 0; k < U.size(); ++k) {
    if (!(dp[k] < 0.8 * plateau) || U[k] > umf_wy * 1.4) continue;
    const double u = U[k];
    s11 += u * u;
    s12 += u * u * u;
    s22 += u * u * u * u;
    r1 += u * dp[k];
    r2 += u * u * dp[k];
  }
  const double det = s11 * s22 - s12 * s12;
  const double a = (r1 * s22 - r2 * s12) / det, b = (s11 * r2 - s12 * r1) / det;
  double weight = 0.0;
  for (long i = 0; i < p.size(); ++i) weight += p.mass[i] * s.effects.gravity_acceleration;
  weight /= s.domain.width * s.domain.depth;
  const double umf = b != 0.0 ? (-a + std::sqrt(a * a + 4.0 * b * weight)) / (2.0 * b) : weight / a;
  INFO("u_mf " << umf << " m/s, Wen-Yu " << umf_wy << " m/s; plateau " << plateau << " Pa, bed weight " << weight
               << " Pa; fixed bed a = " << a << ", b = " << b);
  CHECK(plateau == Approx(weight).epsilon(0.05));  // fluidised: the drop carries the bed
  CHECK(umf == Approx(umf_wy).epsilon(0.10));
}

TEST_CASE("homogeneous bed, hard spheres: the pressure drop equals the bed weight at 1.2 u_mf", "[coupling][bed]") {
  check_pressure_drop("hard-sphere");
}

TEST_CASE("homogeneous bed, soft spheres: the pressure drop equals the bed weight at 1.2 u_mf", "[coupling][bed]") {
  check_pressure_drop("soft-sphere");
}

TEST_CASE("homogeneous bed, hard spheres: the energy ledger (eq 4.12) is constant to 1e-6", "[coupling][bed][ledger]") {
  check_ledger("hard-sphere");
}

TEST_CASE("homogeneous bed, soft spheres: the energy ledger (eq 4.12) is constant to 1e-6", "[coupling][bed][ledger]") {
  // the discrete-gradient integrator, whose contact ledger closes to its
  // iteration tolerance (docs/scenes.md); with "verlet" the contact work
  // closes to O(DT_contact^2), measured 1.5e-6 here
  check_ledger("soft-sphere", {"time.integrator=\"discrete-gradient\""});
}
