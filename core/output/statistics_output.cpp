// The [[statistics]] of a run in its output file (core/output/output_file.hpp,
// docs/output.md): the averages over the samples from the running sums of
// kernels/statistics/eulerian.hpp.
#include <algorithm>
#include <cmath>
#include <string>

#include "core/output/hdf5_helpers.hpp"
#include "core/output/output_file.hpp"

namespace dpm {

using namespace h5;

namespace {

// writes a whole dataset created by create_statistics
void write_whole(hid_t g, const char* name, hid_t type, const void* data) {
  hid_t d = checked(H5Dopen2(g, name, H5P_DEFAULT), name);
  check(H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), name);
  H5Dclose(d);
}

// kind = "tracking" (kernels/statistics/tracking.hpp): the occupancy and the
// number-weighted means per cell, the speed histogram and the speeds' mean
// and spread over every cell (integer counts: exact in any order)
void write_tracking(hid_t g, const StatisticsResult& r) {
  const StatisticsSpec& sp = r.spec;
  const double nan = std::nan("");
  const size_t C = static_cast<size_t>(sp.nx) * sp.ny, B = sp.bins, Q = B + 6;
  std::vector<double> occ(C), count(C), speed(C), vel(2 * C);
  std::vector<long> hist(B, 0);
  long above = 0;
  double all = 0.0, s1 = 0.0, s2 = 0.0;
  for (size_t c = 0; c < C; ++c) {
    const double* q = &r.sums[c * Q];
    count[c] = q[0];
    occ[c] = q[0] / (static_cast<double>(r.samples) * static_cast<double>(r.particles));
    vel[2 * c] = q[0] > 0 ? q[1] / q[0] : nan;
    vel[2 * c + 1] = q[0] > 0 ? q[2] / q[0] : nan;
    speed[c] = q[0] > 0 ? q[3] / q[0] : nan;
    for (size_t b = 0; b < B; ++b) hist[b] += static_cast<long>(q[5 + b]);
    above += static_cast<long>(q[5 + B]);
    all += q[0];
    s1 += q[3];
    s2 += q[4];
  }
  const double mean = all > 0 ? s1 / all : nan;
  const double sd = all > 0 ? std::sqrt(std::max(0.0, s2 / all - mean * mean)) : nan;
  write_whole(g, "occupancy", H5T_NATIVE_DOUBLE, occ.data());
  write_whole(g, "particle_samples", H5T_NATIVE_DOUBLE, count.data());
  write_whole(g, "mean_speed", H5T_NATIVE_DOUBLE, speed.data());
  write_whole(g, "velocity", H5T_NATIVE_DOUBLE, vel.data());
  write_whole(g, "speed_histogram", H5T_NATIVE_LONG, hist.data());
  write_whole(g, "speed_above", H5T_NATIVE_LONG, &above);
  write_whole(g, "speed_mean", H5T_NATIVE_DOUBLE, &mean);
  write_whole(g, "speed_std", H5T_NATIVE_DOUBLE, &sd);
}

}  // namespace

// Every dataset of the statistics, allocated with the file (NaN until the
// run writes them), so that writing them changes no structure of the file
// (docs/output.md, "Reading a running simulation, and kill -9").
void OutputFile::create_statistics(const Scene& s) {
  if (s.statistics.empty()) return;
  hid_t top = checked(H5Gcreate2(file_, "statistics", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "statistics");
  const double nan = std::nan("");
  const long zero = 0;
  for (const StatisticsSpec& sp : s.statistics) {
    const hsize_t NX = sp.nx, NY = sp.ny, S = s.species_count();
    hid_t g = checked(H5Gcreate2(top, sp.name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), sp.name.c_str());
    attr_string(g, "kind", name_of(sp.kind));
    attr_doubles(g, "start", {sp.start});
    attr_doubles(g, "interval", {sp.interval});
    H5Dclose(make_dataset(g, "samples", H5T_NATIVE_LONG, {1}, &zero));
    H5Dclose(make_dataset(g, "sample_times", H5T_NATIVE_DOUBLE, {2}, &nan));
    if (sp.kind == StatisticsKind::Frame) {
      attr_doubles(g, "region", {sp.x0, sp.x1, sp.y0, sp.y1});
      attr_string(g, "species", s.particles.species[sp.species].name);
      const hsize_t B = sp.bins;
      std::vector<double> edges(B + 1);
      for (hsize_t k = 0; k <= B; ++k) edges[k] = static_cast<double>(k) / B;
      write_1d(g, "bin_edges", edges);
      // with `cells`: one histogram per cell, [ny, nx, bins] and [ny, nx]
      const std::vector<hsize_t> per = sp.per_cell ? std::vector<hsize_t>{NY, NX} : std::vector<hsize_t>{1};
      const std::vector<hsize_t> hist = sp.per_cell ? std::vector<hsize_t>{NY, NX, B} : std::vector<hsize_t>{B};
      H5Dclose(make_dataset(g, "histogram", H5T_NATIVE_LONG, hist, &zero));
      H5Dclose(make_dataset(g, "empty_frames", H5T_NATIVE_LONG, per, &zero));
      H5Dclose(make_dataset(g, "mean_fraction", H5T_NATIVE_DOUBLE, per, &nan));
      H5Dclose(make_dataset(g, "fraction_std", H5T_NATIVE_DOUBLE, per, &nan));
      H5Gclose(g);
      continue;
    }
    if (sp.kind == StatisticsKind::Segregation) {
      attr_doubles(g, "region", {sp.x0, sp.x1, sp.y0, sp.y1});
      attr_string(g, "jetsam", s.particles.species[sp.jetsam].name);
      attr_string(g, "flotsam", s.particles.species[sp.flotsam].name);
      const hsize_t B = sp.bins;
      std::vector<double> edges(B + 1);
      for (hsize_t k = 0; k <= B; ++k) edges[k] = -1.0 + 2.0 * static_cast<double>(k) / B;
      write_1d(g, "bin_edges", edges);
      H5Dclose(make_dataset(g, "histogram", H5T_NATIVE_LONG, {B}, &zero));
      H5Dclose(make_dataset(g, "empty_frames", H5T_NATIVE_LONG, {1}, &zero));
      H5Dclose(make_dataset(g, "mean_index", H5T_NATIVE_DOUBLE, {1}, &nan));
      H5Dclose(make_dataset(g, "index_std", H5T_NATIVE_DOUBLE, {1}, &nan));
      H5Dclose(make_dataset(g, "mean_heights", H5T_NATIVE_DOUBLE, {2}, &nan));
      H5Gclose(g);
      continue;
    }
    if (sp.kind == StatisticsKind::Particle) {
      const hsize_t N = static_cast<hsize_t>(n_), D = s.dimension;  // (a file placement's count: the file's)
      const int minus = -1;
      H5Dclose(make_dataset(g, "id", H5T_NATIVE_INT, {N}, &minus));
      H5Dclose(make_dataset(g, "mean_velocity", H5T_NATIVE_DOUBLE, {N, D}, &nan));
      H5Dclose(make_dataset(g, "mean_speed", H5T_NATIVE_DOUBLE, {N}, &nan));
      H5Dclose(make_dataset(g, "mean_position", H5T_NATIVE_DOUBLE, {N, D}, &nan));
      H5Gclose(g);
      continue;
    }
    if (sp.kind == StatisticsKind::Tracking) {
      attr_doubles(g, "region", {sp.x0, sp.x1, sp.y0, sp.y1});
      attr_doubles(g, "speed_max", {sp.speed_max});
      const hsize_t B = sp.bins;
      std::vector<double> edges(B + 1);
      for (hsize_t k = 0; k <= B; ++k) edges[k] = sp.speed_max * static_cast<double>(k) / B;
      write_1d(g, "speed_bin_edges", edges);
      const long tracked = sp.ids.empty() ? n_ : static_cast<long>(sp.ids.size());
      H5Dclose(make_dataset(g, "tracked", H5T_NATIVE_LONG, {1}, &tracked));
      if (!sp.ids.empty()) {
        hid_t d = make_dataset(g, "ids", H5T_NATIVE_LONG, {sp.ids.size()}, &zero);
        check(H5Dwrite(d, H5T_NATIVE_LONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, sp.ids.data()), "ids");
        H5Dclose(d);
      }
      for (const char* f : {"occupancy", "particle_samples", "mean_speed"})
        H5Dclose(make_dataset(g, f, H5T_NATIVE_DOUBLE, {NY, NX}, &nan));
      H5Dclose(make_dataset(g, "velocity", H5T_NATIVE_DOUBLE, {NY, NX, 2}, &nan));
      H5Dclose(make_dataset(g, "speed_histogram", H5T_NATIVE_LONG, {B}, &zero));
      H5Dclose(make_dataset(g, "speed_above", H5T_NATIVE_LONG, {1}, &zero));
      H5Dclose(make_dataset(g, "speed_mean", H5T_NATIVE_DOUBLE, {1}, &nan));
      H5Dclose(make_dataset(g, "speed_std", H5T_NATIVE_DOUBLE, {1}, &nan));
      H5Gclose(g);
      continue;
    }
    attr_doubles(g, "region", {sp.x0, sp.x1, sp.y0, sp.y1});
    for (const char* f : {"solids_fraction", "occupancy", "granular_temperature", "particle_samples"})
      H5Dclose(make_dataset(g, f, H5T_NATIVE_DOUBLE, {NY, NX}, &nan));
    for (const char* f : {"velocity", "mass_flux"}) H5Dclose(make_dataset(g, f, H5T_NATIVE_DOUBLE, {NY, NX, 2}, &nan));
    H5Dclose(make_dataset(g, "species_solids_fraction", H5T_NATIVE_DOUBLE, {S, NY, NX}, &nan));
    H5Dclose(make_dataset(g, "species_mass_flux", H5T_NATIVE_DOUBLE, {S, NY, NX, 2}, &nan));
    if (sp.gas_grid) {
      H5Dclose(make_dataset(g, "void_fraction", H5T_NATIVE_DOUBLE, {NY, NX}, &nan));
      H5Dclose(make_dataset(g, "gas_velocity", H5T_NATIVE_DOUBLE, {NY, NX, 2}, &nan));
    }
    H5Gclose(g);
  }
  H5Gclose(top);
}

void OutputFile::write_statistics(const std::vector<StatisticsResult>& stats) {
  if (stats.empty()) return;
  const double nan = std::nan("");
  for (const StatisticsResult& r : stats) {
    const StatisticsSpec& sp = r.spec;
    const double n = static_cast<double>(r.samples);
    const std::string name = "statistics/" + sp.name;
    hid_t g = checked(H5Gopen2(file_, name.c_str(), H5P_DEFAULT), name.c_str());
    const double times[2] = {r.samples > 0 ? r.first : nan, r.samples > 0 ? r.last : nan};
    write_whole(g, "sample_times", H5T_NATIVE_DOUBLE, times);
    if (sp.kind == StatisticsKind::Frame || sp.kind == StatisticsKind::Segregation) {
      const bool frame = sp.kind == StatisticsKind::Frame;
      const size_t cells = r.empty_frames.size();
      std::vector<double> mean(cells), sd(cells);
      for (size_t c = 0; c < cells; ++c) {
        const long framed = r.samples - r.empty_frames[c];
        mean[c] = framed > 0 ? r.fraction_sums[c] / framed : nan;
        sd[c] = framed > 0 ? std::sqrt(std::max(0.0, r.fraction_squares[c] / framed - mean[c] * mean[c])) : nan;
      }
      write_whole(g, "histogram", H5T_NATIVE_LONG, r.histogram.data());
      write_whole(g, "empty_frames", H5T_NATIVE_LONG, r.empty_frames.data());
      write_whole(g, frame ? "mean_fraction" : "mean_index", H5T_NATIVE_DOUBLE, mean.data());
      write_whole(g, frame ? "fraction_std" : "index_std", H5T_NATIVE_DOUBLE, sd.data());
      if (!frame) {
        const long framed = r.samples - r.empty_frames[0];
        const double h[2] = {framed > 0 ? r.height_sums[0] / framed : nan,
                             framed > 0 ? r.height_sums[1] / framed : nan};
        write_whole(g, "mean_heights", H5T_NATIVE_DOUBLE, h);
      }
      H5Gclose(g);
      continue;
    }
    if (sp.kind == StatisticsKind::Particle) {
      const int D = r.dimension, W = 2 * D + 1;
      const size_t N = r.ids.size();
      std::vector<double> mv(N * D), ms(N), mx(N * D);
      for (size_t i = 0; i < N; ++i) {
        for (int d = 0; d < D; ++d) {
          mv[i * D + d] = r.particle_sums[i * W + d] / n;
          mx[i * D + d] = r.particle_sums[i * W + D + 1 + d] / n;
        }
        ms[i] = r.particle_sums[i * W + D] / n;
      }
      write_whole(g, "id", H5T_NATIVE_INT, r.ids.data());
      write_whole(g, "mean_velocity", H5T_NATIVE_DOUBLE, mv.data());
      write_whole(g, "mean_speed", H5T_NATIVE_DOUBLE, ms.data());
      write_whole(g, "mean_position", H5T_NATIVE_DOUBLE, mx.data());
      H5Gclose(g);
      continue;
    }
    if (sp.kind == StatisticsKind::Tracking) {
      write_tracking(g, r);
      H5Gclose(g);
      continue;
    }
    const size_t NX = sp.nx, NY = sp.ny, S = r.species;
    const size_t C = NX * NY;
    const int Q = 7 + 3 * r.species, D = r.dimension;
    const double dx = (sp.x1 - sp.x0) / sp.nx, dy = (sp.y1 - sp.y0) / sp.ny;
    const double cell = D == 3 ? dx * dy * r.depth : dx * dy;  // the cell's area (2-D) or volume (3-D)
    std::vector<double> frac(C), occ(C), temp(C), vel(2 * C), flux(2 * C), count(C);
    std::vector<double> sfrac(S * C), sflux(S * C * 2);
    for (size_t c = 0; c < C; ++c) {
      const double* q = &r.sums[c * Q];
      count[c] = q[0];
      frac[c] = q[1] / (n * cell);
      occ[c] = q[0] / (n * static_cast<double>(r.particles));
      const double m = q[2];
      const double ux = m > 0 ? q[3] / m : nan, uy = m > 0 ? q[4] / m : nan, uz = m > 0 ? q[5] / m : nan;
      vel[2 * c] = ux;
      vel[2 * c + 1] = uy;
      temp[c] = m > 0 ? (q[6] / m - ux * ux - uy * uy - (D == 3 ? uz * uz : 0.0)) / D : nan;
      flux[2 * c] = q[3] / (n * cell);
      flux[2 * c + 1] = q[4] / (n * cell);
      for (size_t s = 0; s < S; ++s) {
        sfrac[s * C + c] = q[7 + 3 * s] / (n * cell);
        sflux[(s * C + c) * 2] = q[7 + 3 * s + 1] / (n * cell);
        sflux[(s * C + c) * 2 + 1] = q[7 + 3 * s + 2] / (n * cell);
      }
    }
    write_whole(g, "solids_fraction", H5T_NATIVE_DOUBLE, frac.data());
    write_whole(g, "occupancy", H5T_NATIVE_DOUBLE, occ.data());
    write_whole(g, "velocity", H5T_NATIVE_DOUBLE, vel.data());
    write_whole(g, "granular_temperature", H5T_NATIVE_DOUBLE, temp.data());
    write_whole(g, "mass_flux", H5T_NATIVE_DOUBLE, flux.data());
    write_whole(g, "species_solids_fraction", H5T_NATIVE_DOUBLE, sfrac.data());
    write_whole(g, "species_mass_flux", H5T_NATIVE_DOUBLE, sflux.data());
    write_whole(g, "particle_samples", H5T_NATIVE_DOUBLE, count.data());
    if (!r.gas_eps.empty()) {
      std::vector<double> eps(C), gv(2 * C);
      for (size_t c = 0; c < C; ++c) {
        eps[c] = r.gas_eps[c] / n;
        gv[2 * c] = r.gas_u[c] / n;
        gv[2 * c + 1] = r.gas_v[c] / n;
      }
      write_whole(g, "void_fraction", H5T_NATIVE_DOUBLE, eps.data());
      write_whole(g, "gas_velocity", H5T_NATIVE_DOUBLE, gv.data());
    }
    H5Gclose(g);
  }
  // the data before the counts: a counted average is complete
  check(H5Fflush(file_, H5F_SCOPE_GLOBAL), "flush");
  for (const StatisticsResult& r : stats) {
    const std::string name = "statistics/" + r.spec.name + "/samples";
    write_scalar_long(file_, name.c_str(), r.samples);
  }
  check(H5Fflush(file_, H5F_SCOPE_GLOBAL), "flush");
}

}  // namespace dpm
