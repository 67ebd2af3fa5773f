// The kernels do not depend on the layout of the particle views: with
// column-major (LayoutLeft) views, the default of a GPU backend, the
// soft-sphere sub-steps (verlet, euler, discrete gradient), the ledger, the
// coupling kernels and the hard-sphere event processing give the bits of
// the row-major (LayoutRight) views the steppers declare
// (kernels/common/particle_views.hpp). Run on the host backends.
#include <catch2/catch.hpp>

#include <random>
#include <vector>

#include "core/steppers/backends.hpp"
#include "kernels/common/binning.hpp"
#include "kernels/common/integrate.hpp"
#include "kernels/coupling/deposition.hpp"
#include "kernels/coupling/drag.hpp"
#include "kernels/coupling/gas_forces.hpp"
#include "kernels/coupling/reaction.hpp"
#include "kernels/hard_sphere/drift.hpp"
#include "kernels/hard_sphere/neighbor_list.hpp"
#include "kernels/hard_sphere/overlap_checks.hpp"
#include "kernels/hard_sphere/prediction.hpp"
#include "kernels/hard_sphere/records.hpp"
#include "kernels/hard_sphere/region_processor.hpp"
#include "kernels/hard_sphere/serial_processor.hpp"
#include "kernels/soft_sphere/contact_forces.hpp"
#include "kernels/soft_sphere/contact_list.hpp"
#include "kernels/soft_sphere/discrete_gradient.hpp"
#include "kernels/soft_sphere/ledger.hpp"
#include "kernels/soft_sphere/verlet_substep.hpp"
#include "tests/support/made_up_gas.hpp"

using namespace dpm;

namespace {

// Particles on a jittered lattice in the box L (no overlaps: the hard-sphere
// processor needs none; the soft-sphere ones touch after a few sub-steps).
template <int D>
struct Cloud {
  std::vector<double> x, v, w, r;
  double L[3] = {0.03, 0.025, 0.012};
  long n() const { return static_cast<long>(r.size()); }
};

template <int D>
Cloud<D> make_cloud(unsigned seed) {
  constexpr int R = SpinDim<D>::value;
  Cloud<D> c;
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double pitch = 1.2e-3;
  int m[3] = {1, 1, 1};
  for (int k = 0; k < D; ++k) m[k] = static_cast<int>(c.L[k] / pitch);
  for (int a = 0; a < m[0]; ++a)
    for (int b = 0; b < m[1]; ++b)
      for (int q = 0; q < m[2]; ++q) {
        const int idx[3] = {a, b, q};
        const double r = 0.45e-3 * (1.0 + 0.1 * u(g));
        for (int k = 0; k < D; ++k) c.x.push_back((idx[k] + 0.5) * pitch + 0.04e-3 * u(g));
        for (int k = 0; k < D; ++k) c.v.push_back(0.3 * u(g));
        for (int k = 0; k < R; ++k) c.w.push_back(40.0 * u(g));
        c.r.push_back(r);
      }
  return c;
}

template <class Space, int D, class Layout>
ParticleViews<Space, D, Layout> views(const Cloud<D>& c) {
  constexpr int R = SpinDim<D>::value;
  ParticleViews<Space, D, Layout> p;
  p.allocate(c.n());
  auto x = Kokkos::create_mirror_view(p.x);
  auto v = Kokkos::create_mirror_view(p.v);
  auto w = Kokkos::create_mirror_view(p.w);
  auto r = Kokkos::create_mirror_view(p.radius);
  auto m = Kokkos::create_mirror_view(p.mass);
  auto s = Kokkos::create_mirror_view(p.species);
  for (long i = 0; i < c.n(); ++i) {
    for (int k = 0; k < D; ++k) x(i, k) = c.x[i * D + k];
    for (int k = 0; k < D; ++k) v(i, k) = c.v[i * D + k];
    for (int k = 0; k < R; ++k) w(i, k) = c.w[i * R + k];
    r(i) = c.r[i];
    m(i) = 2500.0 * M_PI / 6.0 * 8.0 * c.r[i] * c.r[i] * c.r[i];
    s(i) = static_cast<int>(i % 2);
  }
  Kokkos::deep_copy(p.x, x);
  Kokkos::deep_copy(p.v, v);
  Kokkos::deep_copy(p.w, w);
  Kokkos::deep_copy(p.radius, r);
  Kokkos::deep_copy(p.mass, m);
  Kokkos::deep_copy(p.species, s);
  return p;
}

// Every value of a rank-1 or rank-2 view, row by row (the same order for
// any layout).
template <class V>
void append(std::vector<double>& out, const V& view) {
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), view);
  for (size_t i = 0; i < h.extent(0); ++i)
    for (size_t k = 0; k < (V::rank == 2 ? h.extent(1) : 1); ++k) {
      if constexpr (V::rank == 2) out.push_back(static_cast<double>(h(i, k)));
      else out.push_back(static_cast<double>(h(i)));
    }
}
template <class Space, int D, class Layout>
void append_state(std::vector<double>& out, const ParticleViews<Space, D, Layout>& p) {
  append(out, p.x);
  append(out, p.v);
  append(out, p.w);
  append(out, p.f);
  append(out, p.t);
  append(out, p.work);
}

template <class Space>
ContactTables<Space> tables() {
  ContactTables<Space> t;
  t.species = 2;
  t.pair = decltype(t.pair)("pair", 4);
  t.wall = decltype(t.wall)("wall", 2);
  auto hp = Kokkos::create_mirror_view(t.pair);
  auto hw = Kokkos::create_mirror_view(t.wall);
  hp(0) = make_soft_sphere_params(0.9, 0.3, 0.2, 200.0, 57.0);
  hp(1) = hp(2) = make_soft_sphere_params(0.8, 0.2, 0.0, 200.0, 57.0);
  hp(3) = make_soft_sphere_params(0.95, 0.1, 0.4, 200.0, 100.0);
  hw(0) = make_soft_sphere_params(0.7, 0.5, 0.0, 200.0, 57.0);
  hw(1) = make_soft_sphere_params(0.86, 0.15, 0.3, 200.0, 57.0);
  Kokkos::deep_copy(t.pair, hp);
  Kokkos::deep_copy(t.wall, hw);
  return t;
}

// Soft spheres: list, verlet sub-steps with rebuilds, euler sub-steps,
// discrete-gradient sub-steps, the ledger; every state after each.
template <class Space, int D, class Layout>
std::vector<double> soft_sphere_run(const Cloud<D>& c) {
  ParticleViews<Space, D, Layout> p = views<Space, D, Layout>(c);
  const ContactTables<Space> tab = tables<Space>();
  BoxGeometry box;
  for (int k = 0; k < 3; ++k) box.length[k] = k < D ? c.L[k] : 0.0;
  const double skin = 0.2e-3, dt = 2e-5, g = 9.81;
  const CellGrid<D> grid = make_cell_grid<D>(box.length, 2 * 0.5e-3 + skin);
  CellList<Space> cl;
  ContactList<Space, D> nl;
  auto rebuild = [&] {
    bin_particles<Space, D>(p.x, p.size(), grid, cl);
    build_contact_list<Space, D>(p.x, p.radius, p.mass, p.size(), skin, box, grid, cl, nl);
  };
  std::vector<double> out;
  rebuild();
  contact_forces<Space, D>(p, nl, tab, box, 0.0);
  for (int step = 0; step < 40; ++step) {  // verlet
    double d2 = kick_drift<Space, D>(p, nl.x_build, 0.5 * dt, dt, 0.5, false, g);
    for (int s = 0; s < 5; ++s) {
      if (d2 > 0.25 * skin * skin) rebuild();
      contact_pairs<Space, D>(p, nl, tab, box, dt);
      d2 = contact_step<Space, D>(p, nl, dt, g, s == 4);
    }
  }
  append_state(out, p);
  append(out, Kokkos::subview(nl.xi, std::make_pair(0, nl.owned), Kokkos::ALL));  // (the arrays may be longer)
  for (int s = 0; s < 20; ++s) {                                                  // euler
    contact_forces<Space, D>(p, nl, tab, box, dt);
    if (kick_drift<Space, D>(p, nl.x_build, dt, dt, 1.0, true, 0.0) > 0.25 * skin * skin) rebuild();
  }
  append_state(out, p);
  DgState<Space, D> dg;
  dg.x0 = decltype(dg.x0)("x0", p.size());
  dg.v0 = decltype(dg.v0)("v0", p.size());
  dg.w0 = decltype(dg.w0)("w0", p.size());
  dg.xi_new = decltype(dg.xi_new)("xi_new", nl.xi.extent(0));
  dg.f_t = decltype(dg.f_t)("f_t", nl.xi.extent(0));
  for (int s = 0; s < 10; ++s) {  // discrete gradient, a fixed number of iterations
    dg_begin<Space, D>(p, dg, dt, g);
    for (int it = 0; it < 4; ++it) {
      dg_contact_pairs<Space, D>(p, dg, nl, tab, box, dt, it == 0);
      dg_update<Space, D>(p, dg, nl, dt, g);
    }
    dg_finish<Space, D>(p, dg, nl, dt);
    std::swap(nl.xi, dg.xi_new);
  }
  append_state(out, p);
  const LedgerSums l = ledger_sums<Space, D>(p, nl, tab, box, g);
  out.insert(out.end(), {l.kinetic, l.rotational, l.potential, l.elastic, l.work, l.pair_contacts, l.wall_contacts,
                         l.max_overlap});
  return out;
}

// The coupling kernels on a 6 x 5 gas grid with a made-up gas state.
template <class Space, int D, class Layout>
std::vector<double> coupling_run(const Cloud<D>& c) {
  ParticleViews<Space, D, Layout> p = views<Space, D, Layout>(c);
  CouplingGrid g;
  g.nx = 6;
  g.ny = 5;
  g.dx = c.L[0] / g.nx;
  g.dy = c.L[1] / g.ny;
  g.inv_dx = 1.0 / g.dx;
  g.inv_dy = 1.0 / g.dy;
  g.depth = D == 3 ? c.L[2] : 0.0;
  GasFields<Space> f;
  f.allocate(g);
  test::made_up_gas(f);
  CellList<Space> cl;
  const long clipped = bin_and_deposit<Space, D>(p, g, 0.1, f, cl);
  GasLaws laws;
  FaceWeights<Space> fw;
  fw.allocate(p.size());
  Kokkos::View<double*, typename Space::memory_space> K("K", p.size());
  Kokkos::View<double* [D], typename Space::memory_space> fext("fext", p.size());
  drag_coefficients<Space, D>(p, cl, g, laws, f, K, fw);
  spread_reaction<Space>(cl, g, fw, f);
  FusedKick<Space> kick;
  kick.apply = true;
  kick.h = 1e-4;
  kick.g = 9.81;
  kick.work = Kokkos::View<double*, typename Space::memory_space>("gas_work", p.size());
  gas_forces<Space, D>(p, cl, g, laws, f, K, fw, fext, kick);
  std::vector<double> out = {static_cast<double>(clipped)};
  const decltype(K) fields[] = {f.eps, f.solid, f.bu, f.su, f.bv, f.sv, K, kick.work};
  for (const auto& v : fields) append(out, v);
  append(out, fext);
  append(out, p.v);
  return out;
}

// Hard spheres: list, records, first predictions, the serial processor or
// the parallel one over 20 steps, the drift, the checks.
template <class Space, int D, class Layout>
std::vector<double> hard_sphere_run(const Cloud<D>& c, bool parallel) {
  using mem = typename Space::memory_space;
  ParticleViews<Space, D, Layout> p = views<Space, D, Layout>(c);
  const long n = p.size();
  BoxGeometry box;
  for (int k = 0; k < 3; ++k) box.length[k] = k < D ? c.L[k] : 0.0;
  double rmax = 0.0;
  for (double r : c.r) rmax = std::max(rmax, r);
  const double half = 1.5, dt = 2e-4;
  const CellGrid<D> grid = make_cell_grid<D>(box.length, half * 2.0 * rmax * (2.0 / 3.0));
  CellList<Space> cl;
  HardSphereList<Space, D> nl;
  HardSphereRecords<Space, D> recs;
  recs.allocate(n);
  Kokkos::View<double**, mem> diss("diss", n, 2);
  std::vector<HardSphereParams> pair(4), wall(2);
  for (auto& q : pair) q.restitution = 0.9, q.friction = 0.3, q.tangential_restitution = 0.2;
  for (auto& q : wall) q.restitution = 0.8, q.friction = 0.2;
  SerialEventWorkspace ws;
  typename RegionEventProcessor<Kokkos::DefaultHostExecutionSpace, D, decltype(p.w), decltype(p.mass),
                                decltype(nl.offset), decltype(diss)>::Buffers buffers;
  CollisionTally tally;
  std::vector<double> out;
  for (int step = 0; step < 20; ++step) {
    bin_particles<Space, D>(p.x, n, grid, cl);
    build_hard_sphere_list<Space, D>(p.x, p.radius, n, half, rmax, grid, cl, nl);
    gravity_kick<Space, D>(p, 9.81, dt);
    pack_records<Space, D>(p.x, p.v, p.radius, recs, diss);
    const DevicePredictInputs<Space, D> in = predict_inputs<Space, D>(recs, nl, box, dt);
    predict_all<Space, D>(in);
    CollisionLimitHit limit;
    if (parallel) {
      RegionEventProcessor<Kokkos::DefaultHostExecutionSpace, D, decltype(p.w), decltype(p.mass), decltype(nl.offset),
                           decltype(diss)>
          proc(in, p.w, p.mass, p.species, pair, wall, 2, diss, buffers);
      proc.run(100000, 3, tally);
    } else {
      SerialEventProcessor<D, decltype(p.w), decltype(p.mass), decltype(nl.offset), decltype(diss)> proc(
          in, p.w, p.mass, p.species, pair, wall, 2, EventSearch::Calendar, diss, &ws);
      proc.run(100000, tally, limit);
    }
    const StepEnd end = drift_to_end<Space, D>(recs, p.x, p.v, nl.x_build, dt);
    out.push_back(end.max_displacement);
    out.push_back(list_max_overlap<Space, D>(p.x, p.radius, nl, box));
    out.push_back(all_pair_overlap<Space, D>(p.x, p.radius, nl.x_build, 0.0, rmax, grid, cl));
  }
  append(out, p.x);
  append(out, p.v);
  append(out, p.w);
  append(out, diss);
  out.insert(out.end(), {static_cast<double>(tally.pair), static_cast<double>(tally.wall),
                         static_cast<double>(tally.sliding), static_cast<double>(tally.sticking)});
  const OverlapScan o = list_overlaps<Space, D>(p.x, p.radius, nl, box, 1e-6);
  out.insert(out.end(), {o.max_overlap, o.touching_pairs, o.touching_walls});
  return out;
}

// Bit for bit (and the run did something).
void check_same(const char* what, const std::vector<double>& right, const std::vector<double>& left) {
  INFO(what);
  REQUIRE(right.size() == left.size());
  REQUIRE(right.size() > 100);
  long differ = 0, first = -1;
  for (size_t k = 0; k < right.size(); ++k)
    if (!(right[k] == left[k] || (right[k] != right[k] && left[k] != left[k]))) {
      if (first < 0) first = static_cast<long>(k);
      ++differ;
    }
  INFO("first difference at value " << first << " of " << right.size());
  CHECK(differ == 0);
}

template <class Space, int D>
void check_layouts() {
  const Cloud<D> c = make_cloud<D>(D == 2 ? 3 : 4);
  INFO(c.n() << " particles");
  check_same("soft spheres", soft_sphere_run<Space, D, Kokkos::LayoutRight>(c),
             soft_sphere_run<Space, D, Kokkos::LayoutLeft>(c));
  check_same("coupling", coupling_run<Space, D, Kokkos::LayoutRight>(c), coupling_run<Space, D, Kokkos::LayoutLeft>(c));
  check_same("hard spheres, serial processor", hard_sphere_run<Space, D, Kokkos::LayoutRight>(c, false),
             hard_sphere_run<Space, D, Kokkos::LayoutLeft>(c, false));
  check_same("hard spheres, parallel processor", hard_sphere_run<Space, D, Kokkos::LayoutRight>(c, true),
             hard_sphere_run<Space, D, Kokkos::LayoutLeft>(c, true));
}

}  // namespace

TEMPLATE_TEST_CASE("kernels give the same bits with column-major (LayoutLeft) particle views (2-D)", "[kernels]",
                   Kokkos::DefaultExecutionSpace
#if defined(DPM_HAVE_SERIAL_BACKEND)
                   ,
                   Kokkos::Serial
#endif
) {
  check_layouts<TestType, 2>();
}

TEMPLATE_TEST_CASE("kernels give the same bits with column-major (LayoutLeft) particle views (3-D)", "[kernels]",
                   Kokkos::DefaultExecutionSpace
#if defined(DPM_HAVE_SERIAL_BACKEND)
                   ,
                   Kokkos::Serial
#endif
) {
  check_layouts<TestType, 3>();
}
