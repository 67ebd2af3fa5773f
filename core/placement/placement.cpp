#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "core/output/output_file.hpp"
#include "core/placement/particles.hpp"

namespace dpm {

// ---- Rng: MT19937-64 (Matsumoto & Nishimura), fully specified -------------
Rng::Rng(std::uint64_t seed) {
  s_[0] = seed;
  for (int i = 1; i < 312; ++i) s_[i] = 6364136223846793005ULL * (s_[i - 1] ^ (s_[i - 1] >> 62)) + i;
  i_ = 312;
}
std::uint64_t Rng::next() {
  static const std::uint64_t mag[2] = {0ULL, 0xB5026F5AA96619E9ULL};
  if (i_ >= 312) {
    for (int k = 0; k < 312; ++k) {
      std::uint64_t x = (s_[k] & 0xFFFFFFFF80000000ULL) | (s_[(k + 1) % 312] & 0x7FFFFFFFULL);
      s_[k] = s_[(k + 156) % 312] ^ (x >> 1) ^ mag[x & 1ULL];
    }
    i_ = 0;
  }
  std::uint64_t x = s_[i_++];
  x ^= (x >> 29) & 0x5555555555555555ULL;
  x ^= (x << 17) & 0x71D67FFFEDA60000ULL;
  x ^= (x << 37) & 0xFFF7EEE000000000ULL;
  x ^= (x >> 43);
  return x;
}
double Rng::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
double Rng::normal() {
  double u1 = uniform();
  while (u1 <= 0.0) u1 = uniform();
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

std::vector<double> draw_diameters(const SpeciesSpec& s, long count, Rng& rng) {
  std::vector<double> d(static_cast<size_t>(count), s.diameter);
  if (s.size_kind != SizeKind::Lognormal) return d;
  const double lnsg = std::log(1.0 + s.geometric_std / s.diameter);
  const double lo = s.diameter - s.geometric_std, hi = s.diameter + s.geometric_std;
  for (auto& x : d) {
    double v;
    do {
      v = s.diameter * std::exp(lnsg * rng.normal());  // eq 4.13
    } while (v < lo || v > hi);
    x = v;
  }
  return d;
}

namespace {

std::string g(double v) {
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

// Uniform grid over the domain holding particle indices, for the fill and
// the t = 0 overlap check.
struct PlacementGrid {
  int dim;
  double cell;
  int n[3];
  std::vector<std::vector<int>> cells;
  PlacementGrid(const Scene& s, double cell_size) : dim(s.dimension), cell(cell_size) {
    double L[3] = {s.domain.width, s.domain.height, s.dimension == 3 ? s.domain.depth : cell_size};
    for (int k = 0; k < 3; ++k) n[k] = std::max(1, static_cast<int>(std::ceil(L[k] / cell)));
    cells.resize(static_cast<size_t>(n[0]) * n[1] * n[2]);
  }
  int coord(double x, int k) const { return std::clamp(static_cast<int>(std::floor(x / cell)), 0, n[k] - 1); }
  size_t index(int i, int j, int l) const { return (static_cast<size_t>(l) * n[1] + j) * n[0] + i; }
  size_t index_of(const double* x) const {
    return index(coord(x[0], 0), coord(x[1], 1), dim == 3 ? coord(x[2], 2) : 0);
  }
  // calls f(j) for each stored particle within reach (reach cells around x)
  template <class F>
  bool any_near(const double* x, int reach, F f) const {
    int c0 = coord(x[0], 0), c1 = coord(x[1], 1), c2 = dim == 3 ? coord(x[2], 2) : 0;
    int r2 = dim == 3 ? reach : 0;
    for (int l = std::max(0, c2 - r2); l <= std::min(n[2] - 1, c2 + r2); ++l)
      for (int j = std::max(0, c1 - reach); j <= std::min(n[1] - 1, c1 + reach); ++j)
        for (int i = std::max(0, c0 - reach); i <= std::min(n[0] - 1, c0 + reach); ++i)
          for (int q : cells[index(i, j, l)])
            if (f(q)) return true;
    return false;
  }
};

// |a - b|^2 over the first `dim` coordinates.
double distance2(const double* a, const double* b, int dim) {
  double d2 = 0.0;
  for (int k = 0; k < dim; ++k) d2 += (a[k] - b[k]) * (a[k] - b[k]);
  return d2;
}

// "file:line" of a species' placement table, for messages.
std::string where(const Scene& s, size_t sp_index) {
  const long line = s.particles.species[sp_index].placement.line;
  return line > 0 ? s.path + ":" + std::to_string(line) : s.path;
}

void check_region(const Scene& s, size_t sp_index, const PlacementSpec& p) {
  const double L[3] = {s.domain.width, s.domain.height, s.domain.depth};
  const char* axis[3] = {"x", "y", "z"};
  for (int k = 0; k < s.dimension; ++k) {
    if (p.region[2 * k] < 0.0 || p.region[2 * k + 1] > L[k] * (1 + 1e-12))
      throw SceneError(where(s, sp_index) + ": key 'particles.species[" + std::to_string(sp_index) +
                       "].placement.region': the " + axis[k] + " range [" + g(p.region[2 * k]) + ", " +
                       g(p.region[2 * k + 1]) + "] lies outside the domain [0, " + g(L[k]) + "] m");
  }
}

}  // namespace

void check_initial_state(const Scene& s, const HostParticles& p) {
  const int D = s.dimension;
  const double L[3] = {s.domain.width, s.domain.height, s.domain.depth};
  const char* axis[3] = {"x", "y", "z"};
  double dmax = 0.0;
  for (long i = 0; i < p.size(); ++i) dmax = std::max(dmax, 2.0 * p.radius[i]);
  // Particles restored from a file (a soft-sphere state) may carry the
  // contact overlaps they had, up to the limit a run tolerates.
  auto tolerance = [&](long i) {
    return s.particles.species[p.species[i]].placement.kind == PlacementKind::File ? s.soft_sphere.max_overlap : 0.0;
  };
  for (long i = 0; i < p.size(); ++i) {
    const double allow = tolerance(i) * 2.0 * p.radius[i];
    for (int k = 0; k < D; ++k) {
      const double x = p.position[i * D + k];
      if (!std::isfinite(x) || x - p.radius[i] < -1e-12 * L[k] - allow || x + p.radius[i] > L[k] * (1 + 1e-12) + allow)
        throw SceneError(where(s, static_cast<size_t>(p.species[i])) + ": key 'particles.species[" +
                         std::to_string(p.species[i]) + "].placement': particle " + std::to_string(p.id[i]) + " at " +
                         axis[k] + " = " + g(x) + " m (radius " + g(p.radius[i]) + " m) lies outside the domain [0, " +
                         g(L[k]) + "] m");
    }
  }
  PlacementGrid grid(s, std::max(dmax, 1e-300));
  for (long i = 0; i < p.size(); ++i) {
    const double* xi = &p.position[i * D];
    long bad = -1;
    double ov = 0.0;
    grid.any_near(xi, 1, [&](int j) {
      const double d2 = distance2(xi, &p.position[j * D], D);
      const double rs = p.radius[i] + p.radius[j];
      const double allow = std::min(tolerance(i), tolerance(j)) * 2.0 * std::min(p.radius[i], p.radius[j]);
      const double lim = rs - allow;
      if (d2 < lim * lim * (1.0 - 1e-9)) {
        bad = j;
        ov = rs - std::sqrt(d2);
        return true;
      }
      return false;
    });
    if (bad >= 0)
      throw SceneError(where(s, static_cast<size_t>(p.species[i])) + ": key 'particles.species[" +
                       std::to_string(p.species[i]) + "].placement': particles " + std::to_string(p.id[bad]) + " and " +
                       std::to_string(p.id[i]) + " overlap at t = 0 by " + g(ov) +
                       " m; increase the lattice spacing or the region, "
                       "or use kind = \"random\"");
    grid.cells[grid.index_of(xi)].push_back(static_cast<int>(i));
  }
}

HostParticles place_particles(const Scene& s) {
  const int D = s.dimension;
  const int R = D == 2 ? 1 : 3;
  HostParticles p;
  p.dimension = D;
  if (!s.has_particles()) return p;  // a single-phase gas scene
  Rng rng(s.seed);
  const double dmax = s.max_diameter();
  PlacementGrid grid(s, dmax);

  auto push = [&](const double* x, const double* v, const double* w, double radius, double density, int sp) {
    for (int k = 0; k < D; ++k) p.position.push_back(x[k]);
    for (int k = 0; k < D; ++k) p.velocity.push_back(v[k]);
    for (int k = 0; k < R; ++k) p.angular_velocity.push_back(w[k]);
    p.radius.push_back(radius);
    p.mass.push_back(density * M_PI / 6.0 * std::pow(2.0 * radius, 3));  // spheres in 2-D and 3-D
    p.species.push_back(sp);
    p.id.push_back(-1);  // new particle: id assigned below
  };

  for (size_t si = 0; si < s.particles.species.size(); ++si) {
    const SpeciesSpec& sp = s.particles.species[si];
    const std::string key = "particles.species[" + std::to_string(si) + "].placement";
    const std::string at = where(s, si);
    double v0[3] = {sp.initial_velocity[0], sp.initial_velocity[1], sp.initial_velocity[2]};
    double w0[3];
    if (D == 2) w0[0] = sp.initial_angular_velocity[2];
    else
      for (int k = 0; k < 3; ++k) w0[k] = sp.initial_angular_velocity[k];

    if (sp.placement.kind == PlacementKind::File) {
      SnapshotData snap = read_snapshot(sp.placement.file, sp.placement.snapshot, sp.name, D);
      if (sp.count > 0 && snap.count() != sp.count)
        throw SceneError(s.path + ": key 'particles.species[" + std::to_string(si) + "].count': the file " +
                         sp.placement.file + " holds " + std::to_string(snap.count()) + " particles of species \"" +
                         sp.name + "\", not " + std::to_string(sp.count));
      if (snap.count() == 0)
        throw SceneError(at + ": key '" + key + ".file': " + sp.placement.file + " holds no particles of species \"" +
                         sp.name + "\"");
      for (long i = 0; i < snap.count(); ++i)
        push(&snap.position[i * D], &snap.velocity[i * D], &snap.angular_velocity[i * R], snap.radius[i], sp.density,
             static_cast<int>(si));
      for (long i = 0; i < snap.count(); ++i) p.id[p.size() - snap.count() + i] = snap.id[i];
      continue;
    }
    check_region(s, si, sp.placement);
    std::vector<double> diam = draw_diameters(sp, sp.count, rng);
    const auto& reg = sp.placement.region;
    if (sp.placement.kind == PlacementKind::Lattice) {
      const double a = sp.placement.spacing > 0.0 ? sp.placement.spacing : 1.05 * sp.max_diameter();
      long n[3] = {1, 1, 1};
      for (int k = 0; k < D; ++k) n[k] = static_cast<long>(std::floor((reg[2 * k + 1] - reg[2 * k]) / a + 1e-9));
      // fill order: x fastest, then depth (z), then height (y): bottom layer first
      const long capacity = n[0] * n[1] * n[2];
      if (capacity < sp.count)
        throw SceneError(at + ": key '" + key + "': a lattice of pitch " + g(a) + " m holds " +
                         std::to_string(capacity) + " particles in this region, fewer than count = " +
                         std::to_string(sp.count) + "; enlarge the region or lower the spacing");
      for (long q = 0; q < sp.count; ++q) {
        long ix = q % n[0];
        long iz = D == 3 ? (q / n[0]) % n[2] : 0;
        long iy = D == 3 ? q / (n[0] * n[2]) : q / n[0];
        double x[3] = {reg[0] + (ix + 0.5) * a, reg[2] + (iy + 0.5) * a, D == 3 ? reg[4] + (iz + 0.5) * a : 0.0};
        push(x, v0, w0, 0.5 * diam[q], sp.density, static_cast<int>(si));
        grid.cells[grid.index_of(x)].push_back(static_cast<int>(p.size() - 1));
      }
    } else {
      const int max_attempts = 2000;
      for (long q = 0; q < sp.count; ++q) {
        const double r = 0.5 * diam[q];
        double lo[3], span[3];
        for (int k = 0; k < D; ++k) {
          lo[k] = reg[2 * k] + r;
          span[k] = reg[2 * k + 1] - reg[2 * k] - 2 * r;
          if (span[k] < 0) throw SceneError(at + ": key '" + key + ".region': narrower than a particle diameter");
        }
        bool placed = false;
        for (int att = 0; att < max_attempts && !placed; ++att) {
          double x[3] = {0, 0, 0};
          for (int k = 0; k < D; ++k) x[k] = lo[k] + span[k] * rng.uniform();
          bool hit = grid.any_near(x, 1, [&](int j) {
            const double rs = r + p.radius[j];
            return distance2(x, &p.position[j * D], D) < rs * rs;
          });
          if (!hit) {
            push(x, v0, w0, r, sp.density, static_cast<int>(si));
            grid.cells[grid.index_of(x)].push_back(static_cast<int>(p.size() - 1));
            placed = true;
          }
        }
        if (!placed)
          throw SceneError(at + ": key '" + key + ".region': could not place particle " + std::to_string(q + 1) +
                           " of " + std::to_string(sp.count) + " of species \"" + sp.name + "\" after " +
                           std::to_string(max_attempts) + " random attempts; a random fill jams near " +
                           (D == 2 ? "50 % area" : "35 % volume") +
                           " fraction: enlarge the region, lower the count, or use kind = \"lattice\"");
      }
    }
  }
  // Particles restored from a file keep their stable ids. New particles are
  // ordered along a cell grid (y, then z, then x) for memory locality and
  // numbered after the largest restored id in that order. The final order is
  // by id, so a restart reproduces the order of the run it came from.
  const long N = p.size();
  int next_id = 0;
  for (long i = 0; i < N; ++i) next_id = std::max(next_id, p.id[i] + 1);
  {
    std::vector<long> fresh;
    for (long i = 0; i < N; ++i)
      if (p.id[i] < 0) fresh.push_back(i);
    std::vector<size_t> key(N, 0);
    for (long i : fresh) {
      const double* x = &p.position[i * D];
      const size_t cx = grid.coord(x[0], 0), cy = grid.coord(x[1], 1), cz = D == 3 ? grid.coord(x[2], 2) : 0;
      key[i] = (cy * grid.n[2] + cz) * grid.n[0] + cx;
    }
    std::stable_sort(fresh.begin(), fresh.end(), [&](long a, long b) { return key[a] < key[b]; });
    for (long i : fresh) p.id[i] = next_id++;
  }
  std::vector<long> order(N);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](long a, long b) { return p.id[a] < p.id[b]; });
  for (long q = 1; q < N; ++q)
    if (p.id[order[q]] == p.id[order[q - 1]])
      throw SceneError(s.path + ": key 'particles.species[" + std::to_string(p.species[order[q]]) +
                       "].placement': particle id " + std::to_string(p.id[order[q]]) +
                       " appears twice (the same file placed twice?)");
  HostParticles out;
  out.dimension = D;
  for (long q = 0; q < N; ++q) {
    const long i = order[q];
    for (int k = 0; k < D; ++k) out.position.push_back(p.position[i * D + k]);
    for (int k = 0; k < D; ++k) out.velocity.push_back(p.velocity[i * D + k]);
    for (int k = 0; k < R; ++k) out.angular_velocity.push_back(p.angular_velocity[i * R + k]);
    out.radius.push_back(p.radius[i]);
    out.mass.push_back(p.mass[i]);
    out.species.push_back(p.species[i]);
    out.id.push_back(p.id[i]);
  }
  bool separate = false;
  for (const SpeciesSpec& sp : s.particles.species)
    separate |= sp.placement.kind == PlacementKind::File && sp.placement.separate;
  if (separate) out.separated = separate_overlaps(s, out);
  check_initial_state(s, out);
  return out;
}

SeparationStats separate_overlaps(const Scene& s, HostParticles& p, long max_sweeps) {
  const int D = s.dimension;
  const long N = p.size();
  const double L[3] = {s.domain.width, s.domain.height, s.domain.depth};
  constexpr double kPush = 1e-9, kAccept = 5e-10;  // relative clearance pushed to, and accepted
  SeparationStats st;
  double dmax = 0.0;
  for (long i = 0; i < N; ++i) dmax = std::max(dmax, 2.0 * p.radius[i]);
  const std::vector<double> start = p.position;
  std::vector<char> moved(static_cast<size_t>(N), 0);
  for (long i = 0; i < N; ++i)
    for (int k = 0; k < D; ++k)
      if (2.0 * p.radius[i] * (1.0 + kPush) >= L[k])
        throw SceneError(where(s, static_cast<size_t>(p.species[i])) + ": key 'particles.species[" +
                         std::to_string(p.species[i]) + "].placement.separate': particle " + std::to_string(p.id[i]) +
                         " is as wide as the domain");
  auto binned = [&] {  // every particle in the cell grid of the largest diameter
    PlacementGrid grid(s, std::max(dmax, 1e-300));
    for (long i = 0; i < N; ++i) grid.cells[grid.index_of(&p.position[i * D])].push_back(static_cast<int>(i));
    return grid;
  };
  auto put_inside = [&](long i) {  // a particle beyond a wall goes to the clearance inside it
    bool out = false;
    const double R = p.radius[i];
    for (int k = 0; k < D; ++k) {
      double& x = p.position[i * D + k];
      if (x < R * (1.0 + kAccept)) x = R * (1.0 + kPush), out = true;
      else if (L[k] - x < R * (1.0 + kAccept)) x = L[k] - R * (1.0 + kPush), out = true;
    }
    return out;
  };
  {  // the largest overlap before any move
    const PlacementGrid grid = binned();
    for (long i = 0; i < N; ++i)
      grid.any_near(&p.position[i * D], 1, [&](int j) {
        if (j == i) return false;
        const double d = std::sqrt(distance2(&p.position[i * D], &p.position[j * D], D));
        st.max_overlap_before = std::max(st.max_overlap_before, p.radius[i] + p.radius[j] - d);
        return false;
      });
  }
  // bottom-up sweeps: the particles in order of height, each pair once from
  // its lower member; the upper one takes the vertical part of the push, so
  // that one sweep lifts a column compressed by its own weight (a
  // gravity-loaded bed) instead of passing the correction up a layer per
  // sweep
  std::vector<long> order(static_cast<size_t>(N)), rank(static_cast<size_t>(N));
  for (st.sweeps = 1; st.sweeps <= max_sweeps; ++st.sweeps) {
    std::iota(order.begin(), order.end(), 0L);
    std::sort(order.begin(), order.end(), [&](long a, long b) {
      const double ya = p.position[a * D + 1], yb = p.position[b * D + 1];
      return ya < yb || (ya == yb && a < b);
    });
    for (long q = 0; q < N; ++q) rank[order[q]] = q;
    const PlacementGrid grid = binned();
    bool any = false;
    for (long q = 0; q < N; ++q) {
      const long i = order[q];
      if (put_inside(i)) {
        any = true;
        moved[i] = 1;
      }
      double* xi = &p.position[i * D];
      grid.any_near(xi, 1, [&](int j) {
        if (rank[j] <= q) return false;  // each pair once, from its lower member
        double* xj = &p.position[static_cast<size_t>(j) * D];
        double d2 = 0.0, n[3] = {0, 0, 0};
        for (int k = 0; k < D; ++k) {
          n[k] = xj[k] - xi[k];
          d2 += n[k] * n[k];
        }
        const double rs = p.radius[i] + p.radius[j];
        const double accept = rs * (1.0 + kAccept);
        if (d2 >= accept * accept) return false;
        const double d = std::sqrt(d2);
        if (d > 0.0)
          for (int k = 0; k < D; ++k) n[k] /= d;
        else n[0] = 0.0, n[1] = 1.0, n[2] = 0.0;  // coincident centres: the upper one up
        // the upper particle takes the share 1/2 + |n_y|/2 of the push: all
        // of it along the vertical, half of it (each its half) across
        const double push = rs * (1.0 + kPush) - d, up = 0.5 + 0.5 * std::fabs(n[1]);
        for (int k = 0; k < D; ++k) {
          xj[k] += up * push * n[k];
          xi[k] -= (1.0 - up) * push * n[k];
        }
        any = true;
        moved[i] = moved[j] = 1;
        return false;
      });
    }
    if (!any) break;
  }
  if (st.sweeps > max_sweeps) {
    throw SceneError(s.path + ": placement.separate could not push the overlapping particles apart in " +
                     std::to_string(max_sweeps) +
                     " sweeps: they do not fit the domain without overlaps (largest overlap at the start " +
                     g(st.max_overlap_before) + " m)");
  }
  for (long i = 0; i < N; ++i) {
    st.max_displacement = std::max(st.max_displacement, std::sqrt(distance2(&p.position[i * D], &start[i * D], D)));
    st.moved += moved[i] ? 1 : 0;
  }
  return st;
}

}  // namespace dpm
