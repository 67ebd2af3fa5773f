// The HDF5 output file of a run (core/output/output_file.hpp).
#include "core/output/output_file.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>

#include "core/gas/gas_solver.hpp"
#include "core/output/hdf5_helpers.hpp"

namespace dpm {

using namespace h5;

namespace {

// Fault injection for the crash-safety test (docs/output.md): with
// DPM_FAULT_KILL_IN_SNAPSHOT=N the process kills itself with SIGKILL in the
// middle of writing snapshot N (its particle data written, its count not
// yet), the worst moment for a crash. Unset in normal use.
long fault_kill_snapshot() {
  const char* s = std::getenv("DPM_FAULT_KILL_IN_SNAPSHOT");
  return s && *s ? std::strtol(s, nullptr, 10) : -1;
}

// The record of `n` particles of `width` values each as the full record of
// the capacity N: `data` itself when n = N, else a copy padded with `fill`
// in `buf` (docs/output.md, "Particle counts").
template <class T>
const T* full_record(const std::vector<T>& data, long n, long N, long width, T fill, std::vector<T>& buf) {
  if (n == N) return data.data();
  buf.assign(static_cast<size_t>(N * width), fill);
  std::copy(data.begin(), data.begin() + n * width, buf.begin());
  return buf.data();
}

}  // namespace

OutputFile::OutputFile(const std::string& dir, const Scene& s, const RunInfo& info, long n,
                       const std::vector<std::string>& series_columns)
    : scene_name_(s.name), dim_(s.dimension), n_(n), series_columns_(series_columns) {
  std::filesystem::create_directories(dir);
  set_names(dir, s);

  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_libver_bounds(fapl, H5F_LIBVER_V18, H5F_LIBVER_LATEST);
  // No sieve buffer: a record is one contiguous write of its own, and with
  // the default 64 KiB buffer every flush wrote each dataset's whole buffer
  // (25 times the records of a small scene's snapshot).
  H5Pset_sieve_buf_size(fapl, 0);
  file_ = H5Fcreate(path_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  H5Pclose(fapl);
  if (file_ < 0) throw std::runtime_error("cannot create output file " + path_);
  write_run_attributes(s, info);
  create_species(s);
  create_snapshots();
  if (s.gas.enabled) create_gas(s);
  create_series();
  create_tracers(s);
  create_statistics(s);
  check(H5Fflush(file_, H5F_SCOPE_GLOBAL), "flush");
  create_xdmf();
}

void OutputFile::set_names(const std::string& dir, const Scene& s) {
  h5_name_ = s.name + ".h5";
  path_ = (std::filesystem::path(dir) / h5_name_).string();
  xdmf_path_ = (std::filesystem::path(dir) / (s.name + ".xdmf")).string();
  snap_cap_ = static_cast<long>(std::floor(s.duration / s.time.output_interval + 1e-9)) + 2;
  series_cap_ = static_cast<long>(std::floor(s.duration / s.time.series_interval + 1e-9)) + 3;
  set_tracer_layout(s);
}

namespace {

// the first extent of a dataset, -1 when it is missing
long first_extent(hid_t file, const char* name) {
  const std::vector<long> e = dataset_extents(file, name);
  return e.empty() ? -1 : e[0];
}

}  // namespace

OutputFile::OutputFile(const std::string& dir, const Scene& s, long n, const std::vector<std::string>& series_columns,
                       const OutputResume& at)
    : scene_name_(s.name), dim_(s.dimension), n_(n), series_columns_(series_columns) {
  set_names(dir, s);
  if (s.gas.enabled) set_gas_layout(s);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const std::string why = "cannot resume into the output file " + path_ + ": ";
  if (!std::filesystem::exists(path_)) throw std::runtime_error(why + "it does not exist");
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_sieve_buf_size(fapl, 0);
  file_ = H5Fopen(path_.c_str(), H5F_ACC_RDWR, fapl);
  H5Pclose(fapl);
  if (file_ < 0) throw std::runtime_error(why + "it cannot be opened for writing as HDF5");
  // the layout this scene writes: the capacities and every column
  bool ok = first_extent(file_, "snapshots/time") == snap_cap_ &&
            first_extent(file_, "snapshots/particle_count") == snap_cap_ && first_extent(file_, "series/count") == 1;
  if (n_ > 0) ok = ok && first_extent(file_, "particles/position") == snap_cap_;
  for (const auto& c : series_columns_) ok = ok && first_extent(file_, ("series/" + c).c_str()) == series_cap_;
  if (gas_) ok = ok && first_extent(file_, "gas/pressure") == snap_cap_;
  ok = ok && tracers_match(s);
  if (ok && n_ > 0) {
    hid_t d = H5Dopen2(file_, "particles/position", H5P_DEFAULT);
    hid_t sp = H5Dget_space(d);
    hsize_t dims[3] = {0, 0, 0};
    ok = H5Sget_simple_extent_ndims(sp) == 3;
    if (ok) H5Sget_simple_extent_dims(sp, dims, nullptr);
    ok = ok && static_cast<long>(dims[1]) == n_ && static_cast<long>(dims[2]) == dim_;
    H5Sclose(sp);
    H5Dclose(d);
  }
  if (!ok) throw std::runtime_error(why + "its layout is not that of this scene (another scene or duration)");
  long written = 0;
  {
    hid_t d = checked(H5Dopen2(file_, "snapshots/count", H5P_DEFAULT), "snapshots/count");
    check(H5Dread(d, H5T_NATIVE_LONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, &written), "snapshots/count");
    H5Dclose(d);
  }
  if (written < at.snapshots)
    throw std::runtime_error(why + "it holds " + std::to_string(written) + " snapshots, the checkpoint " +
                             std::to_string(at.snapshots) + " (is it the file of another run?)");
  snapshots_ = at.snapshots;
  series_rows_ = at.series_rows;
  tracer_rows_ = at.tracer_rows;
  check(H5Fflush(file_, H5F_SCOPE_GLOBAL), "flush");
  write_scalar_long(file_, "series/count", series_rows_);
  if (tracer_cap_ > 0) write_scalar_long(file_, "tracers/count", tracer_rows_);
  write_scalar_long(file_, "snapshots/count", snapshots_);
  check(H5Fflush(file_, H5F_SCOPE_GLOBAL), "flush");
  // the index of the counted snapshots, as the run had written it
  std::vector<double> times(static_cast<size_t>(snap_cap_));
  std::vector<long> counts(static_cast<size_t>(snap_cap_));
  {
    hid_t d = checked(H5Dopen2(file_, "snapshots/time", H5P_DEFAULT), "snapshots/time");
    check(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, times.data()), "snapshots/time");
    H5Dclose(d);
    d = checked(H5Dopen2(file_, "snapshots/particle_count", H5P_DEFAULT), "snapshots/particle_count");
    check(H5Dread(d, H5T_NATIVE_LONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, counts.data()), "snapshots/particle_count");
    H5Dclose(d);
  }
  for (long k = 0; k < snapshots_; ++k)
    if (counts[static_cast<size_t>(k)] < 0 || counts[static_cast<size_t>(k)] > n_)
      throw std::runtime_error(why + "its snapshot " + std::to_string(k) + " holds " +
                               std::to_string(counts[static_cast<size_t>(k)]) +
                               " particles, not between 0 and the particle capacity " + std::to_string(n_));
  create_xdmf();
  for (long k = 0; k < snapshots_; ++k) append_xdmf(k, times[static_cast<size_t>(k)], counts[static_cast<size_t>(k)]);
}

void OutputFile::write_run_attributes(const Scene& s, const RunInfo& info) {
  attr_string(file_, "format", "dpm-1");
  attr_string(file_, "dpm_version", info.version);
  attr_string(file_, "git_hash", info.git_hash);
  attr_string(file_, "scene_name", s.name);
  attr_string(file_, "scene_file", s.path);
  attr_string(file_, "scene_text", s.text);
  attr_string(file_, "kokkos_backend", info.backend);
  attr_long(file_, "threads", info.threads);
  attr_long(file_, "dimension", s.dimension);
  attr_long(file_, "particle_count", n_);
  attr_doubles(file_, "domain", {s.domain.width, s.domain.height, s.domain.depth});
  attr_doubles(file_, "gravity", {s.effects.g()});
}

// /species/name and /species/density, one entry per species
void OutputFile::create_species(const Scene& s) {
  hid_t g = checked(H5Gcreate2(file_, "species", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "species");
  const hsize_t S = s.particles.species.size();
  std::vector<double> dens;
  size_t maxlen = 1;
  for (auto& sp : s.particles.species) {
    dens.push_back(sp.density);
    maxlen = std::max(maxlen, sp.name.size() + 1);
  }
  std::vector<char> names(S * maxlen, '\0');
  for (size_t i = 0; i < S; ++i)
    std::copy(s.particles.species[i].name.begin(), s.particles.species[i].name.end(), &names[i * maxlen]);
  hid_t st = H5Tcopy(H5T_C_S1);
  H5Tset_size(st, maxlen);
  H5Tset_strpad(st, H5T_STR_NULLTERM);
  hid_t sp = H5Screate_simple(1, &S, nullptr);
  hid_t d = H5Dcreate2(g, "name", st, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  H5Dwrite(d, st, H5S_ALL, H5S_ALL, H5P_DEFAULT, names.data());
  H5Dclose(d);
  d = H5Dcreate2(g, "density", H5T_NATIVE_DOUBLE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, dens.data());
  H5Dclose(d);
  H5Sclose(sp);
  H5Tclose(st);
  H5Gclose(g);
}

// /snapshots and /particles, allocated for every snapshot
void OutputFile::create_snapshots() {
  const double nan = std::nan("");
  const long zero = 0;
  const int izero = -1;
  const hsize_t C = static_cast<hsize_t>(snap_cap_), N = static_cast<hsize_t>(n_), D = dim_, R = dim_ == 2 ? 1 : 3;
  hid_t g = checked(H5Gcreate2(file_, "snapshots", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "snapshots");
  H5Dclose(make_dataset(g, "count", H5T_NATIVE_LONG, {1}, &zero));
  H5Dclose(make_dataset(g, "time", H5T_NATIVE_DOUBLE, {C}, &nan));
  H5Dclose(make_dataset(g, "step", H5T_NATIVE_LONG, {C}, &zero));
  H5Dclose(make_dataset(g, "particle_count", H5T_NATIVE_LONG, {C}, &zero));
  H5Gclose(g);
  g = checked(H5Gcreate2(file_, "particles", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "particles");
  H5Dclose(make_dataset(g, "position", H5T_NATIVE_DOUBLE, {C, N, D}, &nan));
  H5Dclose(make_dataset(g, "velocity", H5T_NATIVE_DOUBLE, {C, N, D}, &nan));
  H5Dclose(make_dataset(g, "angular_velocity", H5T_NATIVE_DOUBLE, {C, N, R}, &nan));
  H5Dclose(make_dataset(g, "radius", H5T_NATIVE_DOUBLE, {C, N}, &nan));
  H5Dclose(make_dataset(g, "species", H5T_NATIVE_INT, {C, N}, &izero));
  H5Dclose(make_dataset(g, "id", H5T_NATIVE_INT, {C, N}, &izero));
  H5Gclose(g);
}

// the gas grid (docs/output.md): geometry and flags once, fields per snapshot
void OutputFile::set_gas_layout(const Scene& s) {
  gas_ = true;
  gnx_ = s.gas.nx;
  gny_ = s.gas.ny;
  gdx_ = s.domain.width / gnx_;
  gdy_ = s.domain.height / gny_;
}

void OutputFile::create_gas(const Scene& s) {
  set_gas_layout(s);
  hid_t g = checked(H5Gcreate2(file_, "gas", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "gas");
  {
    hsize_t two = 2;
    hid_t space = H5Screate_simple(1, &two, nullptr);
    const long cells[2] = {gnx_, gny_};
    hid_t a = checked(H5Acreate2(g, "cells", H5T_NATIVE_LONG, space, H5P_DEFAULT, H5P_DEFAULT), "cells");
    check(H5Awrite(a, H5T_NATIVE_LONG, cells), "cells");
    H5Aclose(a);
    H5Sclose(space);
  }
  attr_doubles(g, "cell_size", {gdx_, gdy_});
  attr_doubles(g, "molar_mass", {s.gas.molar_mass});
  attr_doubles(g, "temperature", {s.gas.temperature});
  attr_doubles(g, "reference_pressure", {s.gas.pressure});
  attr_doubles(g, "viscosity", {s.gas.viscosity});
  attr_string(g, "convection", name_of(s.gas.convection));
  const hsize_t NX = gnx_, NY = gny_, C = static_cast<hsize_t>(snap_cap_);
  std::vector<double> xf(NX + 1), yf(NY + 1), xc(NX), yc(NY);
  for (hsize_t i = 0; i <= NX; ++i) xf[i] = i * gdx_;
  for (hsize_t j = 0; j <= NY; ++j) yf[j] = j * gdy_;
  for (hsize_t i = 0; i < NX; ++i) xc[i] = (i + 0.5) * gdx_;
  for (hsize_t j = 0; j < NY; ++j) yc[j] = (j + 0.5) * gdy_;
  write_1d(g, "x_faces", xf);
  write_1d(g, "y_faces", yf);
  write_1d(g, "x_centres", xc);
  write_1d(g, "y_centres", yc);
  const double nan = std::nan("");
  const int izero = -1;
  H5Dclose(make_dataset(g, "flag", H5T_NATIVE_INT, {NY + 2, NX + 2}, &izero));
  H5Dclose(make_dataset(g, "void_fraction", H5T_NATIVE_DOUBLE, {C, NY, NX}, &nan));
  H5Dclose(make_dataset(g, "pressure", H5T_NATIVE_DOUBLE, {C, NY, NX}, &nan));
  H5Dclose(make_dataset(g, "u", H5T_NATIVE_DOUBLE, {C, NY, NX + 1}, &nan));
  H5Dclose(make_dataset(g, "v", H5T_NATIVE_DOUBLE, {C, NY + 1, NX}, &nan));
  H5Dclose(make_dataset(g, "cell_velocity", H5T_NATIVE_DOUBLE, {C, NY, NX, 2}, &nan));
  H5Gclose(g);
}

// /series: the count and one dataset per column
void OutputFile::create_series() {
  const double nan = std::nan("");
  const long zero = 0;
  hid_t g = checked(H5Gcreate2(file_, "series", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "series");
  H5Dclose(make_dataset(g, "count", H5T_NATIVE_LONG, {1}, &zero));
  const hsize_t T = static_cast<hsize_t>(series_cap_);
  for (auto& c : series_columns_) H5Dclose(make_dataset(g, c.c_str(), H5T_NATIVE_DOUBLE, {T}, &nan));
  H5Gclose(g);
}

OutputFile::~OutputFile() {
  if (file_ >= 0) {
    try {
      flush_series();
    } catch (...) {
    }
    H5Fclose(file_);
  }
  if (xdmf_fd_ >= 0) ::close(xdmf_fd_);
}

void OutputFile::append_series(const std::vector<double>& row) {
  if (series_rows_ + static_cast<long>(pending_.size()) >= series_cap_) return;  // capacity is sized from the scene
  pending_.push_back(row);
  if (pending_.size() >= 4096) flush_series();
}

// writes the pending time-series rows (not their count)
void OutputFile::write_pending_series() {
  if (pending_.empty()) return;
  const hsize_t start = static_cast<hsize_t>(series_rows_), cnt = pending_.size();
  std::vector<double> col(cnt);
  for (size_t c = 0; c < series_columns_.size(); ++c) {
    for (size_t r = 0; r < cnt; ++r) col[r] = pending_[r][c];
    std::string name = "series/" + series_columns_[c];
    hid_t d = checked(H5Dopen2(file_, name.c_str(), H5P_DEFAULT), name.c_str());
    hid_t fs = H5Dget_space(d);
    H5Sselect_hyperslab(fs, H5S_SELECT_SET, &start, nullptr, &cnt, nullptr);
    hid_t ms = H5Screate_simple(1, &cnt, nullptr);
    check(H5Dwrite(d, H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, col.data()), name.c_str());
    H5Sclose(ms);
    H5Sclose(fs);
    H5Dclose(d);
  }
  series_rows_ += static_cast<long>(cnt);
  pending_.clear();
}

// the rows, a flush, their count, a flush: a counted row is on disk
void OutputFile::flush_series() {
  if (pending_.empty() && pending_tracer_times_.empty()) return;
  const bool rows = !pending_.empty();
  write_pending_series();
  const bool samples = write_pending_tracers();
  check(H5Fflush(file_, H5F_SCOPE_GLOBAL), "flush");
  if (rows) write_scalar_long(file_, "series/count", series_rows_);
  if (samples) write_scalar_long(file_, "tracers/count", tracer_rows_);
  check(H5Fflush(file_, H5F_SCOPE_GLOBAL), "flush");
}

void OutputFile::write_gas(const GasSolver& gas) {
  if (gas.nx() != gnx_ || gas.ny() != gny_) throw std::runtime_error("gas grid differs from the scene's");
  const int NX = gnx_, NY = gny_;
  if (snapshots_ == 0) {
    std::vector<int> flags(static_cast<size_t>(NX + 2) * (NY + 2));
    for (int j = 0; j <= NY + 1; ++j)
      for (int i = 0; i <= NX + 1; ++i) flags[static_cast<size_t>(j) * (NX + 2) + i] = static_cast<int>(gas.flag(i, j));
    hid_t d = checked(H5Dopen2(file_, "gas/flag", H5P_DEFAULT), "gas/flag");
    check(H5Dwrite(d, H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, flags.data()), "gas/flag");
    H5Dclose(d);
  }
  std::vector<double> eps(static_cast<size_t>(NX) * NY), p(eps.size()), cv(2 * eps.size());
  std::vector<double> u(static_cast<size_t>(NX + 1) * NY), v(static_cast<size_t>(NX) * (NY + 1));
  for (int j = 1; j <= NY; ++j)
    for (int i = 1; i <= NX; ++i) {
      const size_t k = static_cast<size_t>(j - 1) * NX + (i - 1);
      eps[k] = gas.void_fraction_at(i, j);
      p[k] = gas.pressure(i, j);
      cv[2 * k] = gas.u_centre(i, j);
      cv[2 * k + 1] = gas.v_centre(i, j);
    }
  for (int j = 1; j <= NY; ++j)
    for (int i = 0; i <= NX; ++i) u[static_cast<size_t>(j - 1) * (NX + 1) + i] = gas.u(i, j);
  for (int j = 0; j <= NY; ++j)
    for (int i = 1; i <= NX; ++i) v[static_cast<size_t>(j) * NX + (i - 1)] = gas.v(i, j);
  write_record(file_, "gas/void_fraction", H5T_NATIVE_DOUBLE, snapshots_, eps.data());
  write_record(file_, "gas/pressure", H5T_NATIVE_DOUBLE, snapshots_, p.data());
  write_record(file_, "gas/u", H5T_NATIVE_DOUBLE, snapshots_, u.data());
  write_record(file_, "gas/v", H5T_NATIVE_DOUBLE, snapshots_, v.data());
  write_record(file_, "gas/cell_velocity", H5T_NATIVE_DOUBLE, snapshots_, cv.data());
}

void OutputFile::write_snapshot(double time, long step, const HostParticles& p, const GasSolver* gas) {
  if (snapshots_ >= snap_cap_) return;
  const long n = p.size(), R = dim_ == 2 ? 1 : 3;
  if (n > n_)
    throw std::runtime_error("a snapshot of " + std::to_string(n) + " particles does not fit the output file " + path_ +
                             ", whose particle capacity is " + std::to_string(n_));
  const auto len = [](const auto& v) { return static_cast<long>(v.size()); };
  if (len(p.position) != n * dim_ || len(p.velocity) != n * dim_ || len(p.angular_velocity) != n * R ||
      len(p.species) != n || len(p.id) != n)
    throw std::runtime_error("a snapshot's particle arrays do not all hold its " + std::to_string(n) + " particles");
  if (gas_ != (gas != nullptr)) throw std::runtime_error("gas snapshot expected by the file layout");
  const bool rows = !pending_.empty();
  write_pending_series();
  const bool samples = write_pending_tracers();
  const double nan = std::nan("");
  // each record in full, n particles and N - n fill rows (the dataset's fill)
  auto doubles = [&](const char* name, const std::vector<double>& v, long width) {
    write_record(file_, name, H5T_NATIVE_DOUBLE, snapshots_, full_record(v, n, n_, width, nan, fill_double_));
  };
  auto ints = [&](const char* name, const std::vector<int>& v) {
    write_record(file_, name, H5T_NATIVE_INT, snapshots_, full_record(v, n, n_, 1, -1, fill_int_));
  };
  if (n_ > 0) {
    doubles("particles/position", p.position, dim_);
    doubles("particles/velocity", p.velocity, dim_);
  }
  if (gas) write_gas(*gas);
  if (snapshots_ == fault_kill_snapshot()) {
    check(H5Fflush(file_, H5F_SCOPE_GLOBAL), "flush");
    std::raise(SIGKILL);
  }
  if (n_ > 0) {
    doubles("particles/angular_velocity", p.angular_velocity, R);
    doubles("particles/radius", p.radius, 1);
    ints("particles/species", p.species);
    ints("particles/id", p.id);
  }
  write_record(file_, "snapshots/time", H5T_NATIVE_DOUBLE, snapshots_, &time);
  write_record(file_, "snapshots/step", H5T_NATIVE_LONG, snapshots_, &step);
  write_record(file_, "snapshots/particle_count", H5T_NATIVE_LONG, snapshots_, &n);
  check(H5Fflush(file_, H5F_SCOPE_GLOBAL), "flush");  // the data before the counts
  if (rows) write_scalar_long(file_, "series/count", series_rows_);
  if (samples) write_scalar_long(file_, "tracers/count", tracer_rows_);
  ++snapshots_;
  write_scalar_long(file_, "snapshots/count", snapshots_);
  check(H5Fflush(file_, H5F_SCOPE_GLOBAL), "flush");
  append_xdmf(snapshots_ - 1, time, n);  // after the count: the index lists counted snapshots only
}

}  // namespace dpm
