// The gas solver's set-up, its initial state and its public interface
// (core/gas/gas_solver.hpp); the step itself is in
// core/gas/pressure_correction.cpp.
#include "core/gas/gas_solver.hpp"

#include <algorithm>
#include <stdexcept>

#include "core/common/format.hpp"
#include "core/gas/gas_state.hpp"
#include "core/output/state_file.hpp"
#include "kernels/laws/gas.hpp"
#include "kernels/laws/void_fraction.hpp"

namespace dpm {

void FaceField::allocate(int n) {
  for (auto* a : {&velocity, &velocity_old, &mass_flux, &mass_flux_old, &explicit_terms, &pressure_slope, &prescribed,
                  &exchange, &source})
    a->assign(n, 0.0);
  upwind_lower.assign(n, 1);
  reversals.assign(n, 0);
  kind.assign(n, FaceKind::None);
  copy_from.assign(n, -1);
}

GasSolver::Impl::Impl(const GasSpec& s, double w, double h, double dt_, double grav, bool par)
    : spec(s), width(w), height(h), dt(dt_), gravity(grav),
      compressibility(gas_compressibility(s.molar_mass, s.temperature)), viscosity(s.viscosity),
      tvd(s.convection == GasConvection::VanLeer), parallel(par && static_cast<long>(s.nx) * s.ny >= kGasParallelCells),
      reference_pressure(s.pressure) {
  grid.nx = s.nx;
  grid.ny = s.ny;
  grid.dx = w / s.nx;
  grid.dy = h / s.ny;
  if (grid.nx < 2 || grid.ny < 2) throw std::invalid_argument("gas grid needs at least 2 x 2 cells");
  if (dt > gas_viscous_dt_limit(s, w, h))
    throw std::invalid_argument("gas: dt = " + fmt(dt) + " s exceeds the explicit viscous limit " +
                                fmt(gas_viscous_dt_limit(s, w, h)) + " s");
  const int NC = grid.cells(), nx = grid.nx, ny = grid.ny;
  flag.assign(NC, CellFlag::NoSlip);
  segment.assign(NC, -1);
  void_fraction.assign(NC, 1.0);
  for (auto* a : {&exchange, &source[0], &source[1], &pressure, &density, &mass_density, &mass_density_old,
                  &mass_residual, &normal_stress[0], &normal_stress[1]})
    a->assign(NC, 0.0);
  unknown.assign(NC, -1);
  for (int d = 0; d < 2; ++d) face[d].allocate(grid.faces(d));
  shear_stress.assign(grid.nodes(), 0.0);
  row_worst.assign(ny + 2, 0.0);
  row_courant.assign(ny + 2, 0.0);
  row_worst_at.assign(ny + 2, 0);
  row_flips.assign(ny + 2, 0);
  row_held.assign(ny + 2, 0);
  set_flags();
  set_face_kinds();
  for (int j = 1; j <= ny; ++j)
    for (int i = 1; i <= nx; ++i) unknown[C(i, j)] = (j - 1) * nx + (i - 1);
  system = std::make_unique<PressureSystem>(spec, nx, ny, unknown, symmetric);
  initialize();
}

// At rest: hydrostatic pressure for the current void fractions, zero
// velocities except at influx faces.
void GasSolver::Impl::initialize() {
  have_previous = false;
  system->reset();
  time = 0.0;
  steps = 0;
  totals = GasTotals{};
  last = GasStepStats{};
  ghost_scalars();
  // discrete hydrostatic balance of the v equation at rest,
  // eps_f (p_j+1 - p_j) / dy = -g (eps rho)_f with (eps rho)_f the mean of
  // the two cells, from p = reference in a (virtual) ghost row above the
  // top; in gauge pressures q = p - pref:
  // q_j (eps_f - a eps_j) = q_j+1 (eps_f + a eps_j+1) + a pref (eps_j + eps_j+1), a = psi g dy / 2
  const double a = 0.5 * compressibility * gravity * grid.dy;
  for (int i = 1; i <= grid.nx; ++i) {
    double above = 0.0;
    double eps_above = void_fraction[C(i, grid.ny)];
    for (int j = grid.ny; j >= 1; --j) {
      const double e = void_fraction[C(i, j)], ef = 0.5 * (e + eps_above);
      above = (above * (ef + a * eps_above) + a * reference_pressure * (e + eps_above)) / (ef - a * e);
      pressure[C(i, j)] = above;
      eps_above = e;
    }
  }
  ghost_pressure();
  mass_density_old = mass_density;
  set_influx(0.0);
  for (int d = 0; d < 2; ++d) {
    FaceField& F = face[d];
    std::fill(F.velocity.begin(), F.velocity.end(), 0.0);
    for (size_t f = 0; f < F.velocity.size(); ++f)
      if (F.kind[f] == FaceKind::Influx) F.velocity[f] = F.prescribed[f];
  }
  ghost_velocities(face[0].velocity, face[1].velocity);
  mass_fluxes_all(face[0].velocity, face[1].velocity, mass_density, face[0].mass_flux, face[1].mass_flux);
}

double GasSolver::Impl::mass() const {
  double m = 0.0;
  for (int j = 1; j <= grid.ny; ++j)
    for (int i = 1; i <= grid.nx; ++i) m += mass_density[C(i, j)];
  return m * grid.dx * grid.dy;
}

// ---- the public interface ---------------------------------------------------

GasSolver::GasSolver(const GasSpec& spec, double width, double height, double dt, double gravity, bool parallel)
    : m_(std::make_unique<Impl>(spec, width, height, dt, gravity, parallel)) {}
GasSolver::~GasSolver() = default;

int GasSolver::nx() const { return m_->grid.nx; }
int GasSolver::ny() const { return m_->grid.ny; }
double GasSolver::dx() const { return m_->grid.dx; }
double GasSolver::dy() const { return m_->grid.dy; }
double GasSolver::dt() const { return m_->dt; }
double GasSolver::gravity() const { return m_->gravity; }
const GasSpec& GasSolver::spec() const { return m_->spec; }
const GasGrid& GasSolver::grid() const { return m_->grid; }
CellFlag GasSolver::flag(int i, int j) const { return m_->flag[m_->C(i, j)]; }

double& GasSolver::void_fraction(int i, int j) { return m_->void_fraction[m_->C(i, j)]; }
double& GasSolver::exchange_coefficient(int i, int j) { return m_->exchange[m_->C(i, j)]; }
double& GasSolver::source_x(int i, int j) { return m_->source[0][m_->C(i, j)]; }
double& GasSolver::source_y(int i, int j) { return m_->source[1][m_->C(i, j)]; }

double* GasSolver::void_fraction_field() { return m_->void_fraction.data(); }
double* GasSolver::face_exchange_field(int axis) { return m_->face[axis].exchange.data(); }
double* GasSolver::face_source_field(int axis) { return m_->face[axis].source.data(); }
const double* GasSolver::density_field() const { return m_->density.data(); }
const double* GasSolver::velocity_field(int axis) const { return m_->face[axis].velocity.data(); }
const double* GasSolver::gauge_pressure_field() const { return m_->pressure.data(); }

void GasSolver::initialize() { m_->initialize(); }
void GasSolver::step() { m_->step(); }
double GasSolver::time() const { return m_->time; }
long GasSolver::step_count() const { return m_->steps; }

double GasSolver::pressure(int i, int j) const { return m_->reference_pressure + m_->pressure[m_->C(i, j)]; }
double GasSolver::density(int i, int j) const { return m_->density[m_->C(i, j)]; }
double GasSolver::void_fraction_at(int i, int j) const { return m_->void_fraction[m_->C(i, j)]; }
double GasSolver::u(int i, int j) const { return m_->face[0].velocity[m_->U(i, j)]; }
double GasSolver::v(int i, int j) const { return m_->face[1].velocity[m_->V(i, j)]; }
double GasSolver::dpdx(int i, int j) const {
  return (m_->pressure[m_->C(i + 1, j)] - m_->pressure[m_->C(i, j)]) / m_->grid.dx;
}
double GasSolver::dpdy(int i, int j) const {
  return (m_->pressure[m_->C(i, j + 1)] - m_->pressure[m_->C(i, j)]) / m_->grid.dy;
}
double GasSolver::u_centre(int i, int j) const { return 0.5 * (u(i - 1, j) + u(i, j)); }
double GasSolver::v_centre(int i, int j) const { return 0.5 * (v(i, j - 1) + v(i, j)); }
double GasSolver::node_u(int i, int j) const { return 0.5 * (u(i, j) + u(i, j + 1)); }
double GasSolver::node_v(int i, int j) const { return 0.5 * (v(i, j) + v(i + 1, j)); }
double GasSolver::node_dpdx(int i, int j) const { return 0.5 * (dpdx(i, j) + dpdx(i, j + 1)); }
double GasSolver::node_dpdy(int i, int j) const { return 0.5 * (dpdy(i, j) + dpdy(i + 1, j)); }
double GasSolver::node_void_fraction(int i, int j) const {
  return 0.25 * (void_fraction_at(i, j) + void_fraction_at(i + 1, j) + void_fraction_at(i, j + 1) +
                 void_fraction_at(i + 1, j + 1));
}

void GasSolver::set_pressure(int i, int j, double p) {
  m_->pressure[m_->C(i, j)] = p - m_->reference_pressure;
  m_->have_previous = false;
  m_->ghost_pressure();
  m_->mass_density_old = m_->mass_density;
}
void GasSolver::set_u(int i, int j, double value) { m_->face[0].velocity[m_->U(i, j)] = value; }
void GasSolver::set_v(int i, int j, double value) { m_->face[1].velocity[m_->V(i, j)] = value; }

double GasSolver::pressure_at(double x, double y) const {
  const GasGrid& g = m_->grid;
  const GridWeights w =
      grid_weights(centre_axis_weight(x, g.dx, 1.0 / g.dx, g.nx), centre_axis_weight(y, g.dy, 1.0 / g.dy, g.ny));
  return w.w[0][0] * pressure(w.i, w.j) + w.w[1][0] * pressure(w.i + 1, w.j) + w.w[1][1] * pressure(w.i + 1, w.j + 1) +
         w.w[0][1] * pressure(w.i, w.j + 1);
}
double GasSolver::gas_mass() const { return m_->mass(); }
const GasStepStats& GasSolver::last_step() const { return m_->last; }
const GasTotals& GasSolver::totals() const { return m_->totals; }
double GasSolver::influx_velocity(std::size_t segment, double t) const {
  return m_->spec.boundaries.at(segment).influx_velocity(t, m_->dt);
}

std::size_t GasSolver::bytes() const {
  const Impl& m = *m_;
  std::size_t b = 0;
  for (auto* a : {&m.void_fraction, &m.exchange, &m.source[0], &m.source[1], &m.pressure, &m.density, &m.mass_density,
                  &m.mass_density_old, &m.mass_residual, &m.normal_stress[0], &m.normal_stress[1], &m.shear_stress})
    b += a->size() * sizeof(double);
  for (const FaceField& F : m.face)
    for (auto* a : {&F.velocity, &F.velocity_old, &F.mass_flux, &F.mass_flux_old, &F.explicit_terms, &F.pressure_slope,
                    &F.prescribed, &F.exchange, &F.source})
      b += a->size() * sizeof(double);
  b += m.flag.size() * (sizeof(CellFlag) + 2 * sizeof(int)) +
       (m.face[0].kind.size() + m.face[1].kind.size()) * (1 + sizeof(int));
  return b + m.system->bytes();
}

// ---- checkpoints (docs/output.md) -------------------------------------------

namespace {

// The fields of the solver that carry state from one step to the next, by
// name: scratch that a step rewrites before it reads it is saved too (it is
// small), so that nothing depends on knowing which is which.
template <class Impl, class F>
void for_each_field(Impl& m, F&& f) {
  f("gas/void_fraction", m.void_fraction);
  f("gas/exchange", m.exchange);
  f("gas/pressure", m.pressure);
  f("gas/density", m.density);
  f("gas/source_x", m.source[0]);
  f("gas/source_y", m.source[1]);
  f("gas/mass_density", m.mass_density);
  f("gas/mass_density_old", m.mass_density_old);
  f("gas/mass_residual", m.mass_residual);
  f("gas/normal_stress_x", m.normal_stress[0]);
  f("gas/normal_stress_y", m.normal_stress[1]);
  f("gas/shear_stress", m.shear_stress);
  f("gas/pressure_previous", m.pressure_previous);
  for (int d = 0; d < 2; ++d) {
    auto& q = m.face[d];
    const std::string p = d == 0 ? "gas/u_faces/" : "gas/v_faces/";
    f(p + "velocity", q.velocity);
    f(p + "velocity_old", q.velocity_old);
    f(p + "mass_flux", q.mass_flux);
    f(p + "mass_flux_old", q.mass_flux_old);
    f(p + "explicit_terms", q.explicit_terms);
    f(p + "pressure_slope", q.pressure_slope);
    f(p + "prescribed", q.prescribed);
    f(p + "exchange", q.exchange);
    f(p + "source", q.source);
  }
}

}  // namespace

void GasSolver::save_state(StateWriter& w) const {
  const Impl& m = *m_;
  for_each_field(m, [&](const std::string& name, const std::vector<double>& v) { w.put(name, v); });
  for (int d = 0; d < 2; ++d) {
    const std::string p = d == 0 ? "gas/u_faces/" : "gas/v_faces/";
    w.put(p + "upwind_lower", m.face[d].upwind_lower);
    w.put(p + "reversals", m.face[d].reversals);
  }
  w.put("gas/time", m.time);
  w.put("gas/steps", m.steps);
  w.put("gas/have_previous", m.have_previous);
  const GasTotals& t = m.totals;
  w.put("gas/totals_counts", std::vector<long>{t.steps, t.iterations, t.linear_iterations, t.factorizations,
                                               t.held_faces, t.held_steps, t.reversals});
  w.put("gas/totals_masses", std::vector<double>{t.inflow_mass, t.outflow_mass});
  const GasStepStats& l = m.last;
  w.put("gas/last_counts", std::vector<long>{l.iterations, l.linear_iterations});
  w.put("gas/last_values", std::vector<double>{l.initial_residual, l.residual, l.inflow, l.outflow, l.courant});
  m.system->save(w);
}

void GasSolver::restore_state(const StateReader& r) {
  Impl& m = *m_;
  for_each_field(m, [&](const std::string& name, std::vector<double>& v) {
    const std::size_t n = v.size();
    r.get(name, v);
    // (the predictor's previous level is empty before the first step)
    if (v.size() != n && !(name == "gas/pressure_previous"))
      throw std::runtime_error("the checkpoint " + r.path() + ": '" + name + "' holds " + std::to_string(v.size()) +
                               " values, this scene's grid " + std::to_string(n));
  });
  for (int d = 0; d < 2; ++d) {
    const std::string p = d == 0 ? "gas/u_faces/" : "gas/v_faces/";
    const std::size_t n = m.face[d].upwind_lower.size();
    r.get(p + "upwind_lower", m.face[d].upwind_lower);
    r.get(p + "reversals", m.face[d].reversals);
    if (m.face[d].upwind_lower.size() != n || m.face[d].reversals.size() != n)
      throw std::runtime_error("the checkpoint " + r.path() + " holds another gas grid");
  }
  r.get("gas/time", m.time);
  r.get("gas/steps", m.steps);
  r.get("gas/have_previous", m.have_previous);
  const auto tc = r.vec<long>("gas/totals_counts");
  const auto tm = r.vec<double>("gas/totals_masses");
  const auto lc = r.vec<long>("gas/last_counts");
  const auto lv = r.vec<double>("gas/last_values");
  if (tc.size() != 7 || tm.size() != 2 || lc.size() != 2 || lv.size() != 5)
    throw std::runtime_error("the checkpoint " + r.path() + " holds gas counters of another layout");
  GasTotals& t = m.totals;
  t.steps = tc[0];
  t.iterations = tc[1];
  t.linear_iterations = tc[2];
  t.factorizations = tc[3];
  t.held_faces = tc[4];
  t.held_steps = tc[5];
  t.reversals = tc[6];
  t.inflow_mass = tm[0];
  t.outflow_mass = tm[1];
  GasStepStats& l = m.last;
  l.iterations = static_cast<int>(lc[0]);
  l.linear_iterations = lc[1];
  l.initial_residual = lv[0];
  l.residual = lv[1];
  l.inflow = lv[2];
  l.outflow = lv[3];
  l.courant = lv[4];
  m.system->restore(r);
}

}  // namespace dpm
