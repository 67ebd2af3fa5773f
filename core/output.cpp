#include "output.hpp"

#include <csignal>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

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
  snap_cap_ = static_cast<long>(std::floor(s.duration / s.output_interval + 1e-9)) + 2;
  series_cap_ = static_cast<long>(std::floor(s.duration / s.series_interval + 1e-9)) + 3;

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
  attr_doubles(file_, "domain", {s.width, s.height, s.depth});
  attr_doubles(file_, "gravity", {s.gravity ? s.gravity_acceleration : 0.0});

  const double nan = std::nan("");
  const long zero = 0;
  const int izero = -1;
  const hsize_t C = static_cast<hsize_t>(snap_cap_), N = static_cast<hsize_t>(n), D = dim_, R = dim_ == 2 ? 1 : 3;
  {
    hid_t g = checked(H5Gcreate2(file_, "species", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "species");
    const hsize_t S = s.species.size();
    std::vector<double> dens;
    size_t maxlen = 1;
    for (auto& sp : s.species) {
      dens.push_back(sp.density);
      maxlen = std::max(maxlen, sp.name.size() + 1);
    }
    std::vector<char> names(S * maxlen, '\0');
    for (size_t i = 0; i < S; ++i) std::copy(s.species[i].name.begin(), s.species[i].name.end(), &names[i * maxlen]);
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

void OutputFile::write_snapshot(double time, long step, const HostParticles& p) {
  if (snapshots_ >= snap_cap_) return;
  if (p.size() != n_) throw std::runtime_error("snapshot particle count changed");
  flush_series();
  write_record(file_, "particles/position", H5T_NATIVE_DOUBLE, snapshots_, p.position.data());
  write_record(file_, "particles/velocity", H5T_NATIVE_DOUBLE, snapshots_, p.velocity.data());
  if (snapshots_ == fault_kill_snapshot()) {
    check(H5Fflush(file_, H5F_SCOPE_GLOBAL), "flush");
    std::raise(SIGKILL);
  }
  write_record(file_, "particles/angular_velocity", H5T_NATIVE_DOUBLE, snapshots_, p.angular_velocity.data());
  write_record(file_, "particles/radius", H5T_NATIVE_DOUBLE, snapshots_, p.radius.data());
  write_record(file_, "particles/species", H5T_NATIVE_INT, snapshots_, p.species.data());
  write_record(file_, "particles/id", H5T_NATIVE_INT, snapshots_, p.id.data());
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
      o << "<DataItem Dimensions=\"" << C << " " << N << "\" NumberType=\"" << type
        << "\" Precision=\"" << (std::string(type) == "Int" ? 4 : 8) << "\" Format=\"HDF\">" << h5_name_ << ":/"
        << ds << "</DataItem>\n";
    }
    o << "</DataItem>\n";
    return o.str();
  };
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"2.0\">\n<Domain>\n"
    << "<Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (size_t k = 0; k < snap_times_.size(); ++k) {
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
  x << "</Grid>\n</Domain>\n</Xdmf>\n";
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
      hsize_t start[3] = {static_cast<hsize_t>(index), 0, 0}, cnt[3] = {1, static_cast<hsize_t>(n), static_cast<hsize_t>(cols)};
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
