// Placing the particles of a scene (core/placement/particles.hpp): each
// species on a lattice, by a random non-overlapping fill, or from a file
// written by dpm; then stable ids, the id order, the optional separation of
// overlapping restored particles, and the check of the initial state.
#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include "core/common/format.hpp"
#include "core/output/snapshot_reader.hpp"
#include "core/placement/particles.hpp"
#include "core/placement/placement_grid.hpp"

namespace dpm {

namespace {

void check_region(const Scene& s, size_t sp_index, const PlacementSpec& p) {
  const double L[3] = {s.domain.width, s.domain.height, s.domain.depth};
  const char* axis[3] = {"x", "y", "z"};
  for (int k = 0; k < s.dimension; ++k) {
    if (p.region[2 * k] < 0.0 || p.region[2 * k + 1] > L[k] * (1 + 1e-12))
      throw SceneError(placement_where(s, sp_index) + ": key 'particles.species[" + std::to_string(sp_index) +
                       "].placement.region': the " + axis[k] + " range [" + fmt(p.region[2 * k]) + ", " +
                       fmt(p.region[2 * k + 1]) + "] lies outside the domain [0, " + fmt(L[k]) + "] m");
  }
}

// The particles of every species in scene order; new ones with id -1.
class Placer {
 public:
  explicit Placer(const Scene& s)
      : s_(s), D_(s.dimension), R_(s.dimension == 2 ? 1 : 3), rng_(s.seed), grid_(s, s.max_diameter()) {
    p_.dimension = D_;
  }

  void species(size_t si) {
    const SpeciesSpec& sp = s_.particles.species[si];
    double v0[3] = {sp.initial_velocity[0], sp.initial_velocity[1], sp.initial_velocity[2]};
    double w0[3];
    if (D_ == 2) w0[0] = sp.initial_angular_velocity[2];
    else
      for (int k = 0; k < 3; ++k) w0[k] = sp.initial_angular_velocity[k];
    if (sp.placement.kind == PlacementKind::File) return from_file(si);
    if (sp.count == 0) return;  // a species that only a feed brings in
    check_region(s_, si, sp.placement);
    const std::vector<double> diam = draw_diameters(sp, sp.count, rng_);
    if (sp.placement.kind == PlacementKind::Lattice) lattice(si, diam, v0, w0);
    else random_fill(si, diam, v0, w0);
  }
  // New particles are ordered along a cell grid (y, then z, then x) for
  // memory locality and numbered after the largest restored id in that
  // order; restored particles keep theirs.
  void number_new_particles() {
    const long N = p_.size();
    int next_id = 0;
    for (long i = 0; i < N; ++i) next_id = std::max(next_id, p_.id[i] + 1);
    std::vector<long> fresh;
    for (long i = 0; i < N; ++i)
      if (p_.id[i] < 0) fresh.push_back(i);
    // the cells of the largest diameter (those of grid_ unless it had to
    // coarsen them), in doubles: any domain, no overflow
    const double cell = s_.max_diameter(), L[3] = {s_.domain.width, s_.domain.height, s_.domain.depth};
    auto coord = [&](const double* x, int k) {
      if (k >= D_) return 0.0;
      const double c = std::floor(x[k] / cell), top = std::max(1.0, std::ceil(L[k] / cell)) - 1.0;
      return !(c >= 0.0) ? 0.0 : std::min(c, top);
    };
    std::vector<std::array<double, 3>> key(N);
    for (long i : fresh) {
      const double* x = &p_.position[i * D_];
      key[i] = {coord(x, 1), coord(x, 2), coord(x, 0)};
    }
    std::stable_sort(fresh.begin(), fresh.end(), [&](long a, long b) { return key[a] < key[b]; });
    for (long i : fresh) p_.id[i] = next_id++;
  }
  // The particles in id order, so that a restart reproduces the order of the
  // run it came from.
  HostParticles by_id() const {
    const long N = p_.size();
    std::vector<long> order(N);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](long a, long b) { return p_.id[a] < p_.id[b]; });
    for (long q = 1; q < N; ++q)
      if (p_.id[order[q]] == p_.id[order[q - 1]])
        throw SceneError(s_.path + ": key 'particles.species[" + std::to_string(p_.species[order[q]]) +
                         "].placement': particle id " + std::to_string(p_.id[order[q]]) +
                         " appears twice (the same file placed twice?)");
    HostParticles out;
    out.dimension = D_;
    for (long q = 0; q < N; ++q) {
      const long i = order[q];
      for (int k = 0; k < D_; ++k) out.position.push_back(p_.position[i * D_ + k]);
      for (int k = 0; k < D_; ++k) out.velocity.push_back(p_.velocity[i * D_ + k]);
      for (int k = 0; k < R_; ++k) out.angular_velocity.push_back(p_.angular_velocity[i * R_ + k]);
      out.radius.push_back(p_.radius[i]);
      out.mass.push_back(p_.mass[i]);
      out.species.push_back(p_.species[i]);
      out.id.push_back(p_.id[i]);
    }
    return out;
  }

 private:
  void push(const double* x, const double* v, const double* w, double radius, double density, int sp) {
    for (int k = 0; k < D_; ++k) p_.position.push_back(x[k]);
    for (int k = 0; k < D_; ++k) p_.velocity.push_back(v[k]);
    for (int k = 0; k < R_; ++k) p_.angular_velocity.push_back(w[k]);
    p_.radius.push_back(radius);
    p_.mass.push_back(density * M_PI / 6.0 * std::pow(2.0 * radius, 3));  // spheres in 2-D and 3-D
    p_.species.push_back(sp);
    p_.id.push_back(-1);  // new particle: id assigned by number_new_particles
  }
  std::string key(size_t si) const { return "particles.species[" + std::to_string(si) + "].placement"; }

  void from_file(size_t si) {
    const SpeciesSpec& sp = s_.particles.species[si];
    SnapshotData snap = read_snapshot(sp.placement.file, sp.placement.snapshot, sp.name, D_);
    if (sp.count > 0 && snap.count() != sp.count)
      throw SceneError(s_.path + ": key 'particles.species[" + std::to_string(si) + "].count': the file " +
                       sp.placement.file + " holds " + std::to_string(snap.count()) + " particles of species \"" +
                       sp.name + "\", not " + std::to_string(sp.count));
    if (snap.count() == 0)
      throw SceneError(placement_where(s_, si) + ": key '" + key(si) + ".file': " + sp.placement.file +
                       " holds no particles of species \"" + sp.name + "\"");
    for (long i = 0; i < snap.count(); ++i)
      push(&snap.position[i * D_], &snap.velocity[i * D_], &snap.angular_velocity[i * R_], snap.radius[i], sp.density,
           static_cast<int>(si));
    for (long i = 0; i < snap.count(); ++i) p_.id[p_.size() - snap.count() + i] = snap.id[i];
  }

  // fill order: x fastest, then depth (z), then height (y): bottom layer first
  void lattice(size_t si, const std::vector<double>& diam, const double* v0, const double* w0) {
    const SpeciesSpec& sp = s_.particles.species[si];
    const auto& reg = sp.placement.region;
    const double a = sp.placement.spacing > 0.0 ? sp.placement.spacing : 1.05 * sp.max_diameter();
    // sites per axis in doubles (a pitch of 1e-300 m gives 1e303 of them),
    // then at most count: the fill below never gets further along an axis
    double sites[3] = {1, 1, 1};
    for (int k = 0; k < D_; ++k) sites[k] = std::floor((reg[2 * k + 1] - reg[2 * k]) / a + 1e-9);
    const double capacity = sites[0] * sites[1] * sites[2];
    if (capacity < static_cast<double>(sp.count))
      throw SceneError(placement_where(s_, si) + ": key '" + key(si) + "': a lattice of pitch " + fmt(a) + " m holds " +
                       fmt(capacity) + " particles in this region, fewer than count = " + std::to_string(sp.count) +
                       "; enlarge the region or lower the spacing");
    long n[3];
    for (int k = 0; k < 3; ++k) n[k] = static_cast<long>(std::min(sites[k], static_cast<double>(sp.count)));
    for (long q = 0; q < sp.count; ++q) {
      long ix = q % n[0];
      long iz = D_ == 3 ? (q / n[0]) % n[2] : 0;
      long iy = D_ == 3 ? q / (n[0] * n[2]) : q / n[0];
      double x[3] = {reg[0] + (ix + 0.5) * a, reg[2] + (iy + 0.5) * a, D_ == 3 ? reg[4] + (iz + 0.5) * a : 0.0};
      push(x, v0, w0, 0.5 * diam[q], sp.density, static_cast<int>(si));
      grid_.cells[grid_.index_of(x)].push_back(static_cast<int>(p_.size() - 1));
    }
  }

  // random positions in the region, a particle rejected where it overlaps
  // one placed before
  void random_fill(size_t si, const std::vector<double>& diam, const double* v0, const double* w0) {
    const SpeciesSpec& sp = s_.particles.species[si];
    const auto& reg = sp.placement.region;
    const int max_attempts = 2000;
    for (long q = 0; q < sp.count; ++q) {
      const double r = 0.5 * diam[q];
      double lo[3], span[3];
      for (int k = 0; k < D_; ++k) {
        lo[k] = reg[2 * k] + r;
        span[k] = reg[2 * k + 1] - reg[2 * k] - 2 * r;
        if (span[k] < 0)
          throw SceneError(placement_where(s_, si) + ": key '" + key(si) +
                           ".region': narrower than a particle diameter");
      }
      bool placed = false;
      for (int att = 0; att < max_attempts && !placed; ++att) {
        double x[3] = {0, 0, 0};
        for (int k = 0; k < D_; ++k) x[k] = lo[k] + span[k] * rng_.uniform();
        bool hit = grid_.any_near(x, 1, [&](int j) {
          const double rs = r + p_.radius[j];
          return distance2(x, &p_.position[j * D_], D_) < rs * rs;
        });
        if (!hit) {
          push(x, v0, w0, r, sp.density, static_cast<int>(si));
          grid_.cells[grid_.index_of(x)].push_back(static_cast<int>(p_.size() - 1));
          placed = true;
        }
      }
      if (!placed)
        throw SceneError(placement_where(s_, si) + ": key '" + key(si) + ".region': could not place particle " +
                         std::to_string(q + 1) + " of " + std::to_string(sp.count) + " of species \"" + sp.name +
                         "\" after " + std::to_string(max_attempts) + " random attempts; a random fill jams near " +
                         (D_ == 2 ? "50 % area" : "35 % volume") +
                         " fraction: enlarge the region, lower the count, or use kind = \"lattice\"");
    }
  }

  const Scene& s_;
  const int D_, R_;
  Rng rng_;
  PlacementGrid grid_;
  HostParticles p_;
};

}  // namespace

HostParticles place_particles(const Scene& s) {
  if (!s.has_particles()) {  // a single-phase gas scene
    HostParticles p;
    p.dimension = s.dimension;
    return p;
  }
  Placer placer(s);
  for (size_t si = 0; si < s.particles.species.size(); ++si) placer.species(si);
  placer.number_new_particles();
  HostParticles out = placer.by_id();
  bool separate = false;
  for (const SpeciesSpec& sp : s.particles.species)
    separate |= sp.placement.kind == PlacementKind::File && sp.placement.separate;
  if (separate) out.separated = separate_overlaps(s, out);
  check_initial_state(s, out);
  return out;
}

}  // namespace dpm
