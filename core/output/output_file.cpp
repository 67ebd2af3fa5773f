#include "core/output/output_file.hpp"

#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/gas/gas_solver.hpp"

namespace dpm {
namespace {

// Fault injection for the crash-safety test (docs/output.md): with
// DPM_FAULT_KILL_IN_SNAPSHOT=N the process kills itself with SIGKILL in the
// middle of writing snapshot N (its particle data written, its count not
// yet), the worst moment for a crash. Unset in normal use.
long fault_kill_snapshot() {
  const char* s = std::getenv("DPM_FAULT_KILL_IN_SNAPSHOT");
  return s && *s ? std::strtol(s, nullptr, 10) : -1;
}

struct H5Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

void check(herr_t e, const char* what) {
  if (e < 0) throw H5Error(std::string("HDF5 error: ") + what);
}
hid_t checked(hid_t id, const char* what) {
  if (id < 0) throw H5Error(std::string("HDF5 error: ") + what);
  return id;
}

void attr_string(hid_t obj, const char* name, const std::string& value) {
  hid_t type = checked(H5Tcopy(H5T_C_S1), "type");
  H5Tset_size(type, value.empty() ? 1 : value.size());
  H5Tset_strpad(type, H5T_STR_NULLTERM);
  hid_t space = H5Screate(H5S_SCALAR);
  hid_t a = checked(H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT), name);
  check(H5Awrite(a, type, value.empty() ? "" : value.c_str()), name);
  H5Aclose(a);
  H5Sclose(space);
  H5Tclose(type);
}
void attr_doubles(hid_t obj, const char* name, const std::vector<double>& v) {
  hsize_t n = v.size();
  hid_t space = H5Screate_simple(1, &n, nullptr);
  hid_t a = checked(H5Acreate2(obj, name, H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT), name);
  check(H5Awrite(a, H5T_NATIVE_DOUBLE, v.data()), name);
  H5Aclose(a);
  H5Sclose(space);
}
void attr_long(hid_t obj, const char* name, long v) {
  hid_t space = H5Screate(H5S_SCALAR);
  hid_t a = checked(H5Acreate2(obj, name, H5T_NATIVE_LONG, space, H5P_DEFAULT, H5P_DEFAULT), name);
  check(H5Awrite(a, H5T_NATIVE_LONG, &v), name);
  H5Aclose(a);
  H5Sclose(space);
}

// contiguous dataset, allocated at creation, filled with `fill`
hid_t make_dataset(hid_t loc, const char* name, hid_t type, std::vector<hsize_t> dims, const void* fill) {
  hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_layout(dcpl, H5D_CONTIGUOUS);
  H5Pset_alloc_time(dcpl, H5D_ALLOC_TIME_EARLY);
  H5Pset_fill_time(dcpl, H5D_FILL_TIME_ALLOC);
  H5Pset_fill_value(dcpl, type, fill);
  hid_t d = checked(H5Dcreate2(loc, name, type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), name);
  H5Pclose(dcpl);
  H5Sclose(space);
  return d;
}

// writes `data` at [index, ...] of a dataset whose first dimension is the record
void write_record(hid_t file, const char* name, hid_t type, long index, const void* data) {
  hid_t d = checked(H5Dopen2(file, name, H5P_DEFAULT), name);
  hid_t fs = H5Dget_space(d);
  int rank = H5Sget_simple_extent_ndims(fs);
  std::vector<hsize_t> dims(rank), start(rank, 0), count(rank);
  H5Sget_simple_extent_dims(fs, dims.data(), nullptr);
  start[0] = static_cast<hsize_t>(index);
  count[0] = 1;
  for (int k = 1; k < rank; ++k) count[k] = dims[k];
  check(H5Sselect_hyperslab(fs, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr), name);
  hid_t ms = H5Screate_simple(rank, count.data(), nullptr);
  check(H5Dwrite(d, type, ms, fs, H5P_DEFAULT, data), name);
  H5Sclose(ms);
  H5Sclose(fs);
  H5Dclose(d);
}
void write_scalar_long(hid_t file, const char* name, long v) {
  hid_t d = checked(H5Dopen2(file, name, H5P_DEFAULT), name);
  check(H5Dwrite(d, H5T_NATIVE_LONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, &v), name);
  H5Dclose(d);
}

}  // namespace

OutputFile::OutputFile(const std::string& dir, const Scene& s, const RunInfo& info, long n,
                       const std::vector<std::string>& series_columns)
    : dim_(s.dimension), n_(n), series_columns_(series_columns) {
  std::filesystem::create_directories(dir);
  h5_name_ = s.name + ".h5";
  path_ = (std::filesystem::path(dir) / h5_name_).string();
  xdmf_path_ = (std::filesystem::path(dir) / (s.name + ".xdmf")).string();
  snap_cap_ = static_cast<long>(std::floor(s.duration / s.time.output_interval + 1e-9)) + 2;
  series_cap_ = static_cast<long>(std::floor(s.duration / s.time.series_interval + 1e-9)) + 3;

  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_libver_bounds(fapl, H5F_LIBVER_V18, H5F_LIBVER_LATEST);
  file_ = H5Fcreate(path_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  H5Pclose(fapl);
  if (file_ < 0) throw std::runtime_error("cannot create output file " + path_);

  attr_string(file_, "format", "dpm-1");
  attr_string(file_, "dpm_version", info.version);
  attr_string(file_, "git_hash", info.git_hash);
  attr_string(file_, "scene_name", s.name);
  attr_string(file_, "scene_file", s.path);
  attr_string(file_, "scene_text", s.text);
  attr_string(file_, "kokkos_backend", info.backend);
  attr_long(file_, "threads", info.threads);
  attr_long(file_, "dimension", s.dimension);
  attr_long(file_, "particle_count", n);
  attr_doubles(file_, "domain", {s.domain.width, s.domain.height, s.domain.depth});
  attr_doubles(file_, "gravity", {s.effects.g()});

  const double nan = std::nan("");
  const long zero = 0;
  const int izero = -1;
  const hsize_t C = static_cast<hsize_t>(snap_cap_), N = static_cast<hsize_t>(n), D = dim_, R = dim_ == 2 ? 1 : 3;
  {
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
  {
    hid_t g = checked(H5Gcreate2(file_, "snapshots", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "snapshots");
    H5Dclose(make_dataset(g, "count", H5T_NATIVE_LONG, {1}, &zero));
    H5Dclose(make_dataset(g, "time", H5T_NATIVE_DOUBLE, {C}, &nan));
    H5Dclose(make_dataset(g, "step", H5T_NATIVE_LONG, {C}, &zero));
    H5Gclose(g);
  }
  {
    hid_t g = checked(H5Gcreate2(file_, "particles", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "particles");
    H5Dclose(make_dataset(g, "position", H5T_NATIVE_DOUBLE, {C, N, D}, &nan));
    H5Dclose(make_dataset(g, "velocity", H5T_NATIVE_DOUBLE, {C, N, D}, &nan));
    H5Dclose(make_dataset(g, "angular_velocity", H5T_NATIVE_DOUBLE, {C, N, R}, &nan));
    H5Dclose(make_dataset(g, "radius", H5T_NATIVE_DOUBLE, {C, N}, &nan));
    H5Dclose(make_dataset(g, "species", H5T_NATIVE_INT, {C, N}, &izero));
    H5Dclose(make_dataset(g, "id", H5T_NATIVE_INT, {C, N}, &izero));
    H5Gclose(g);
  }
  if (s.gas.enabled) {
    // the gas grid (docs/output.md): geometry and flags once, fields per snapshot
    gas_ = true;
    gnx_ = s.gas.nx;
    gny_ = s.gas.ny;
    gdx_ = s.domain.width / gnx_;
    gdy_ = s.domain.height / gny_;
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
    const hsize_t NX = gnx_, NY = gny_;
    std::vector<double> xf(NX + 1), yf(NY + 1);
    for (hsize_t i = 0; i <= NX; ++i) xf[i] = i * gdx_;
    for (hsize_t j = 0; j <= NY; ++j) yf[j] = j * gdy_;
    auto write_1d = [&](const char* name, const std::vector<double>& v) {
      hsize_t n1 = v.size();
      hid_t sp = H5Screate_simple(1, &n1, nullptr);
      hid_t d = checked(H5Dcreate2(g, name, H5T_NATIVE_DOUBLE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), name);
      check(H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), name);
      H5Dclose(d);
      H5Sclose(sp);
    };
    write_1d("x_faces", xf);
    write_1d("y_faces", yf);
    std::vector<double> xc(NX), yc(NY);
    for (hsize_t i = 0; i < NX; ++i) xc[i] = (i + 0.5) * gdx_;
    for (hsize_t j = 0; j < NY; ++j) yc[j] = (j + 0.5) * gdy_;
    write_1d("x_centres", xc);
    write_1d("y_centres", yc);
    H5Dclose(make_dataset(g, "flag", H5T_NATIVE_INT, {NY + 2, NX + 2}, &izero));
    H5Dclose(make_dataset(g, "void_fraction", H5T_NATIVE_DOUBLE, {C, NY, NX}, &nan));
    H5Dclose(make_dataset(g, "pressure", H5T_NATIVE_DOUBLE, {C, NY, NX}, &nan));
    H5Dclose(make_dataset(g, "u", H5T_NATIVE_DOUBLE, {C, NY, NX + 1}, &nan));
    H5Dclose(make_dataset(g, "v", H5T_NATIVE_DOUBLE, {C, NY + 1, NX}, &nan));
    H5Dclose(make_dataset(g, "cell_velocity", H5T_NATIVE_DOUBLE, {C, NY, NX, 2}, &nan));
    H5Gclose(g);
  }
  {
    hid_t g = checked(H5Gcreate2(file_, "series", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "series");
    H5Dclose(make_dataset(g, "count", H5T_NATIVE_LONG, {1}, &zero));
    const hsize_t T = static_cast<hsize_t>(series_cap_);
    for (auto& c : series_columns_) H5Dclose(make_dataset(g, c.c_str(), H5T_NATIVE_DOUBLE, {T}, &nan));
    H5Gclose(g);
  }
  check(H5Fflush(file_, H5F_SCOPE_GLOBAL), "flush");
  write_xdmf();
}

OutputFile::~OutputFile() {
  if (file_ >= 0) {
    try {
      flush_series();
    } catch (...) {
    }
    H5Fclose(file_);
  }
}

void OutputFile::append_series(const std::vector<double>& row) {
  if (series_rows_ + static_cast<long>(pending_.size()) >= series_cap_) return;  // capacity is sized from the scene
  pending_.push_back(row);
  if (pending_.size() >= 4096) flush_series();
}

void OutputFile::flush_series() {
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
  write_scalar_long(file_, "series/count", series_rows_);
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
  if (p.size() != n_) throw std::runtime_error("snapshot particle count changed");
  if (gas_ != (gas != nullptr)) throw std::runtime_error("gas snapshot expected by the file layout");
  flush_series();
  if (n_ > 0) {
    write_record(file_, "particles/position", H5T_NATIVE_DOUBLE, snapshots_, p.position.data());
    write_record(file_, "particles/velocity", H5T_NATIVE_DOUBLE, snapshots_, p.velocity.data());
  }
  if (gas) write_gas(*gas);
  if (snapshots_ == fault_kill_snapshot()) {
    check(H5Fflush(file_, H5F_SCOPE_GLOBAL), "flush");
    std::raise(SIGKILL);
  }
  if (n_ > 0) {
    write_record(file_, "particles/angular_velocity", H5T_NATIVE_DOUBLE, snapshots_, p.angular_velocity.data());
    write_record(file_, "particles/radius", H5T_NATIVE_DOUBLE, snapshots_, p.radius.data());
    write_record(file_, "particles/species", H5T_NATIVE_INT, snapshots_, p.species.data());
    write_record(file_, "particles/id", H5T_NATIVE_INT, snapshots_, p.id.data());
  }
  write_record(file_, "snapshots/time", H5T_NATIVE_DOUBLE, snapshots_, &time);
  write_record(file_, "snapshots/step", H5T_NATIVE_LONG, snapshots_, &step);
  check(H5Fflush(file_, H5F_SCOPE_GLOBAL), "flush");  // data before the count
  ++snapshots_;
  write_scalar_long(file_, "snapshots/count", snapshots_);
  check(H5Fflush(file_, H5F_SCOPE_GLOBAL), "flush");
  snap_times_.push_back(time);
  write_xdmf();
}

void OutputFile::write_xdmf() const {
  const long C = snap_cap_, N = n_, D = dim_, R = dim_ == 2 ? 1 : 3;
  std::ostringstream x;
  x.precision(17);
  auto slab = [&](const std::string& ds, long k, long cols, long col, const char* type) {
    // one snapshot k (and one column `col` if cols > 0) of a [C, N(, cols)] dataset
    std::ostringstream o;
    const long ncols = cols > 0 ? cols : 0;
    const long width = ds == "particles/angular_velocity" ? R : D;
    o << "<DataItem ItemType=\"HyperSlab\" Dimensions=\"" << N << (cols < 0 ? " " + std::to_string(width) : "")
      << "\" Type=\"HyperSlab\">\n";
    if (cols < 0) {
      o << "<DataItem Dimensions=\"3 3\" Format=\"XML\">" << k << " 0 0 1 1 1 1 " << N << " " << width
        << "</DataItem>\n";
      o << "<DataItem Dimensions=\"" << C << " " << N << " " << width << "\" NumberType=\"" << type
        << "\" Precision=\"8\" Format=\"HDF\">" << h5_name_ << ":/" << ds << "</DataItem>\n";
    } else if (ncols > 0) {
      o << "<DataItem Dimensions=\"3 3\" Format=\"XML\">" << k << " 0 " << col << " 1 1 1 1 " << N << " 1"
        << "</DataItem>\n";
      o << "<DataItem Dimensions=\"" << C << " " << N << " " << ncols << "\" NumberType=\"" << type
        << "\" Precision=\"8\" Format=\"HDF\">" << h5_name_ << ":/" << ds << "</DataItem>\n";
    } else {
      o << "<DataItem Dimensions=\"3 2\" Format=\"XML\">" << k << " 0 1 1 1 " << N << "</DataItem>\n";
      o << "<DataItem Dimensions=\"" << C << " " << N << "\" NumberType=\"" << type << "\" Precision=\""
        << (std::string(type) == "Int" ? 4 : 8) << "\" Format=\"HDF\">" << h5_name_ << ":/" << ds << "</DataItem>\n";
    }
    o << "</DataItem>\n";
    return o.str();
  };
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"2.0\">\n<Domain>\n";
  if (N > 0) x << "<Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (size_t k = 0; k < snap_times_.size() && N > 0; ++k) {
    x << "<Grid Name=\"snapshot_" << k << "\" GridType=\"Uniform\">\n<Time Value=\"" << snap_times_[k] << "\"/>\n"
      << "<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << N << "\" NodesPerElement=\"1\"/>\n"
      << "<Geometry GeometryType=\"" << (D == 2 ? "XY" : "XYZ") << "\">\n"
      << slab("particles/position", static_cast<long>(k), -1, 0, "Float") << "</Geometry>\n";
    if (D == 3) {
      x << "<Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n"
        << slab("particles/velocity", static_cast<long>(k), -1, 0, "Float") << "</Attribute>\n"
        << "<Attribute Name=\"angular_velocity\" AttributeType=\"Vector\" Center=\"Node\">\n"
        << slab("particles/angular_velocity", static_cast<long>(k), -1, 0, "Float") << "</Attribute>\n";
    } else {
      const char* comp[2] = {"velocity_x", "velocity_y"};
      for (int c = 0; c < 2; ++c)
        x << "<Attribute Name=\"" << comp[c] << "\" AttributeType=\"Scalar\" Center=\"Node\">\n"
          << slab("particles/velocity", static_cast<long>(k), D, c, "Float") << "</Attribute>\n";
      x << "<Attribute Name=\"angular_velocity\" AttributeType=\"Scalar\" Center=\"Node\">\n"
        << slab("particles/angular_velocity", static_cast<long>(k), 1, 0, "Float") << "</Attribute>\n";
    }
    x << "<Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\">\n"
      << slab("particles/radius", static_cast<long>(k), 0, 0, "Float") << "</Attribute>\n"
      << "<Attribute Name=\"species\" AttributeType=\"Scalar\" Center=\"Node\">\n"
      << slab("particles/species", static_cast<long>(k), 0, 0, "Int") << "</Attribute>\n"
      << "<Attribute Name=\"id\" AttributeType=\"Scalar\" Center=\"Node\">\n"
      << slab("particles/id", static_cast<long>(k), 0, 0, "Int") << "</Attribute>\n"
      << "</Grid>\n";
  }
  if (N > 0) x << "</Grid>\n";
  if (gas_) {
    // the gas grid: a 2-D co-rectilinear mesh of (ny + 1) x (nx + 1) nodes,
    // cell-centred void fraction, pressure and velocity components
    const long NX = gnx_, NY = gny_;
    auto cell_slab = [&](const std::string& ds, long k, long comps, long comp) {
      std::ostringstream o;
      o << "<DataItem ItemType=\"HyperSlab\" Dimensions=\"" << NY << " " << NX << "\" Type=\"HyperSlab\">\n";
      if (comps == 0) {
        o << "<DataItem Dimensions=\"3 3\" Format=\"XML\">" << k << " 0 0 1 1 1 1 " << NY << " " << NX
          << "</DataItem>\n<DataItem Dimensions=\"" << C << " " << NY << " " << NX;
      } else {
        o << "<DataItem Dimensions=\"3 4\" Format=\"XML\">" << k << " 0 0 " << comp << " 1 1 1 1 1 " << NY << " " << NX
          << " 1</DataItem>\n<DataItem Dimensions=\"" << C << " " << NY << " " << NX << " " << comps;
      }
      o << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h5_name_ << ":/" << ds
        << "</DataItem>\n</DataItem>\n";
      return o.str();
    };
    x << "<Grid Name=\"gas\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (size_t k = 0; k < snap_times_.size(); ++k) {
      const long kk = static_cast<long>(k);
      x << "<Grid Name=\"gas_" << k << "\" GridType=\"Uniform\">\n<Time Value=\"" << snap_times_[k] << "\"/>\n"
        << "<Topology TopologyType=\"2DCoRectMesh\" Dimensions=\"" << NY + 1 << " " << NX + 1 << "\"/>\n"
        << "<Geometry GeometryType=\"ORIGIN_DXDY\">\n"
        << "<DataItem Dimensions=\"2\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">0 0</DataItem>\n"
        << "<DataItem Dimensions=\"2\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">" << gdy_ << " " << gdx_
        << "</DataItem>\n</Geometry>\n";
      x << "<Attribute Name=\"void_fraction\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
        << cell_slab("gas/void_fraction", kk, 0, 0) << "</Attribute>\n"
        << "<Attribute Name=\"pressure\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
        << cell_slab("gas/pressure", kk, 0, 0) << "</Attribute>\n"
        << "<Attribute Name=\"gas_velocity_x\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
        << cell_slab("gas/cell_velocity", kk, 2, 0) << "</Attribute>\n"
        << "<Attribute Name=\"gas_velocity_y\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
        << cell_slab("gas/cell_velocity", kk, 2, 1) << "</Attribute>\n"
        << "</Grid>\n";
    }
    x << "</Grid>\n";
  }
  x << "</Domain>\n</Xdmf>\n";
  const std::string tmp = xdmf_path_ + ".tmp";
  {
    std::ofstream f(tmp);
    f << x.str();
  }
  std::rename(tmp.c_str(), xdmf_path_.c_str());
}

SnapshotData read_snapshot(const std::string& file, long index, const std::string& species_name, int dimension) {
  auto fail = [&](const std::string& m) -> SceneError { return SceneError(file + ": " + m); };
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) throw fail("cannot open as an HDF5 file written by dpm");
  SnapshotData out;
  try {
    long dim = 0, count = 0, n = 0;
    hid_t a = H5Aopen(f, "dimension", H5P_DEFAULT);
    if (a < 0) throw fail("not a dpm output file (no 'dimension' attribute)");
    H5Aread(a, H5T_NATIVE_LONG, &dim);
    H5Aclose(a);
    if (dim != dimension)
      throw fail("holds a " + std::to_string(dim) + "-D run, the scene is " + std::to_string(dimension) + "-D");
    a = H5Aopen(f, "particle_count", H5P_DEFAULT);
    H5Aread(a, H5T_NATIVE_LONG, &n);
    H5Aclose(a);
    hid_t d = H5Dopen2(f, "snapshots/count", H5P_DEFAULT);
    if (d < 0) throw fail("no snapshots/count dataset");
    H5Dread(d, H5T_NATIVE_LONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, &count);
    H5Dclose(d);
    if (count <= 0) throw fail("holds no snapshot");
    if (index < 0) index = count - 1;
    if (index >= count)
      throw fail("snapshot " + std::to_string(index) + " requested, the file holds " + std::to_string(count));
    // species index of the wanted name
    int want = -1;
    {
      hid_t sd = H5Dopen2(f, "species/name", H5P_DEFAULT);
      hid_t st = H5Dget_type(sd);
      size_t len = H5Tget_size(st);
      hid_t ss = H5Dget_space(sd);
      hsize_t S = 0;
      H5Sget_simple_extent_dims(ss, &S, nullptr);
      std::vector<char> buf(S * len);
      H5Dread(sd, st, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data());
      for (hsize_t i = 0; i < S; ++i)
        if (std::string(&buf[i * len], strnlen(&buf[i * len], len)) == species_name) want = static_cast<int>(i);
      H5Sclose(ss);
      H5Tclose(st);
      H5Dclose(sd);
    }
    const int R = dim == 2 ? 1 : 3;
    auto read = [&](const char* name, hid_t type, long cols, void* buf) {
      hid_t ds = H5Dopen2(f, name, H5P_DEFAULT);
      hid_t fs = H5Dget_space(ds);
      hsize_t start[3] = {static_cast<hsize_t>(index), 0, 0},
              cnt[3] = {1, static_cast<hsize_t>(n), static_cast<hsize_t>(cols)};
      int rank = cols > 0 ? 3 : 2;
      H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, nullptr, cnt, nullptr);
      hid_t ms = H5Screate_simple(rank, cnt, nullptr);
      herr_t e = H5Dread(ds, type, ms, fs, H5P_DEFAULT, buf);
      H5Sclose(ms);
      H5Sclose(fs);
      H5Dclose(ds);
      if (e < 0) throw fail(std::string("cannot read ") + name);
    };
    std::vector<double> pos(n * dim), vel(n * dim), w(n * R), rad(n);
    std::vector<int> sp(n), id(n);
    read("particles/position", H5T_NATIVE_DOUBLE, dim, pos.data());
    read("particles/velocity", H5T_NATIVE_DOUBLE, dim, vel.data());
    read("particles/angular_velocity", H5T_NATIVE_DOUBLE, R, w.data());
    read("particles/radius", H5T_NATIVE_DOUBLE, 0, rad.data());
    read("particles/species", H5T_NATIVE_INT, 0, sp.data());
    read("particles/id", H5T_NATIVE_INT, 0, id.data());
    {
      hid_t ds = H5Dopen2(f, "snapshots/time", H5P_DEFAULT);
      hid_t fs = H5Dget_space(ds);
      hsize_t st = static_cast<hsize_t>(index), c1 = 1;
      H5Sselect_hyperslab(fs, H5S_SELECT_SET, &st, nullptr, &c1, nullptr);
      hid_t ms = H5Screate_simple(1, &c1, nullptr);
      H5Dread(ds, H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, &out.time);
      H5Sclose(ms);
      H5Sclose(fs);
      H5Dclose(ds);
    }
    out.dimension = dimension;
    for (long i = 0; i < n; ++i) {
      if (sp[i] != want) continue;
      for (int k = 0; k < dim; ++k) out.position.push_back(pos[i * dim + k]);
      for (int k = 0; k < dim; ++k) out.velocity.push_back(vel[i * dim + k]);
      for (int k = 0; k < R; ++k) out.angular_velocity.push_back(w[i * R + k]);
      out.radius.push_back(rad[i]);
      out.species.push_back(sp[i]);
      out.id.push_back(id[i]);
    }
  } catch (...) {
    H5Fclose(f);
    throw;
  }
  H5Fclose(f);
  return out;
}

}  // namespace dpm
