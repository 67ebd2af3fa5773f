// One snapshot of a dpm output file (core/output/snapshot_reader.hpp). The
// file comes from outside: every object, its type and its shape are checked
// against the layout of docs/output.md before it is read, and every value
// that enters the placement must be usable, so that a truncated, foreign or
// damaged file ends in a SceneError that names the object, never in a read
// past a buffer or an allocation the machine cannot hold.
#include "core/output/snapshot_reader.hpp"

#include <hdf5.h>

#include <climits>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <system_error>

#include "core/common/errors.hpp"
#include "core/common/format.hpp"
#include "core/common/machine_memory.hpp"

namespace dpm {

namespace {

// Closes an HDF5 handle at the end of its scope.
struct Handle {
  hid_t id;
  herr_t (*close)(hid_t);
  Handle(hid_t i, herr_t (*c)(hid_t)) : id(i), close(c) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() {
    if (id >= 0) close(id);
  }
};

class Reader {
 public:
  Reader(hid_t f, std::string file) : f_(f), file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw SceneError(file_ + ": " + what +
                     " (placement kind = \"file\" reads files written by dpm run, docs/output.md)");
  }

  // A scalar integer attribute of the root.
  long attribute(const char* name) const {
    if (H5Aexists(f_, name) <= 0) fail("not a dpm output file (no '" + std::string(name) + "' attribute)");
    Handle a(H5Aopen(f_, name, H5P_DEFAULT), H5Aclose);
    if (a.id < 0) fail("cannot open the attribute '" + std::string(name) + "'");
    Handle t(H5Aget_type(a.id), H5Tclose);
    Handle s(H5Aget_space(a.id), H5Sclose);
    if (t.id < 0 || s.id < 0 || H5Tget_class(t.id) != H5T_INTEGER || H5Sget_simple_extent_npoints(s.id) != 1)
      fail("the attribute '" + std::string(name) + "' is not one integer");
    long v = 0;
    if (H5Aread(a.id, H5T_NATIVE_LONG, &v) < 0) fail("cannot read the attribute '" + std::string(name) + "'");
    return v;
  }

  // Opens dataset `name`, checks its type class and rank, returns its dims.
  std::vector<hsize_t> shape(const char* name, H5T_class_t cls, int rank, Handle& ds) const {
    if (!exists(name)) fail("no dataset '" + std::string(name) + "'");
    ds.id = H5Dopen2(f_, name, H5P_DEFAULT);
    if (ds.id < 0) fail("cannot open the dataset '" + std::string(name) + "'");
    Handle t(H5Dget_type(ds.id), H5Tclose);
    Handle s(H5Dget_space(ds.id), H5Sclose);
    if (t.id < 0 || s.id < 0) fail("cannot read the type of '" + std::string(name) + "'");
    const char* want = cls == H5T_FLOAT ? "floating-point numbers" : cls == H5T_INTEGER ? "integers" : "strings";
    if (H5Tget_class(t.id) != cls) fail("the dataset '" + std::string(name) + "' does not hold " + want);
    const int r = H5Sget_simple_extent_ndims(s.id);
    if (r != rank)
      fail("the dataset '" + std::string(name) + "' has rank " + std::to_string(r) + ", expected " +
           std::to_string(rank));
    std::vector<hsize_t> dims(static_cast<size_t>(rank));
    if (H5Sget_simple_extent_dims(s.id, dims.data(), nullptr) != rank)
      fail("cannot read the shape of '" + std::string(name) + "'");
    return dims;
  }

  // The first `used` rows of record `index` of a particle dataset [C, n(,
  // cols)] into `buf` (n the extent, the file's particle capacity).
  template <class T>
  void rows(const char* name, hid_t type, H5T_class_t cls, long index, long n, long used, long cols,
            std::vector<T>& buf) const {
    Handle ds(-1, H5Dclose);
    const int rank = cols > 0 ? 3 : 2;
    const std::vector<hsize_t> dims = shape(name, cls, rank, ds);
    const hsize_t want[3] = {static_cast<hsize_t>(index) + 1, static_cast<hsize_t>(n), static_cast<hsize_t>(cols)};
    if (dims[0] < want[0] || dims[1] != want[1] || (rank == 3 && dims[2] != want[2])) {
      std::ostringstream o;
      o << "the dataset '" << name << "' has shape [" << dims[0] << ", " << dims[1];
      if (rank == 3) o << ", " << dims[2];
      o << "], expected [snapshots >= " << want[0] << ", particle_count = " << n;
      if (rank == 3) o << ", " << cols;
      o << "]";
      fail(o.str());
    }
    buf.assign(static_cast<size_t>(used * (cols > 0 ? cols : 1)), T{});
    Handle fs(H5Dget_space(ds.id), H5Sclose);
    const hsize_t start[3] = {static_cast<hsize_t>(index), 0, 0},
                  cnt[3] = {1, static_cast<hsize_t>(used), static_cast<hsize_t>(cols)};
    Handle ms(H5Screate_simple(rank, cnt, nullptr), H5Sclose);
    if (fs.id < 0 || ms.id < 0 || H5Sselect_hyperslab(fs.id, H5S_SELECT_SET, start, nullptr, cnt, nullptr) < 0 ||
        (used > 0 && H5Dread(ds.id, type, ms.id, fs.id, H5P_DEFAULT, buf.data()) < 0))
      fail("cannot read snapshot " + std::to_string(index) + " of '" + std::string(name) + "'");
  }

  // Element `index` of the 1-D dataset ds (`name`, for the message) into v.
  void read_element(const Handle& ds, long index, hid_t type, void* v, const char* name) const {
    Handle fs(H5Dget_space(ds.id), H5Sclose);
    const hsize_t st = static_cast<hsize_t>(index), c1 = 1;
    Handle ms(H5Screate_simple(1, &c1, nullptr), H5Sclose);
    if (fs.id < 0 || ms.id < 0 || H5Sselect_hyperslab(fs.id, H5S_SELECT_SET, &st, nullptr, &c1, nullptr) < 0 ||
        H5Dread(ds.id, type, ms.id, fs.id, H5P_DEFAULT, v) < 0)
      fail(std::string("cannot read '") + name + "'");
  }

  // The particles of snapshot `index`, snapshots/particle_count[index]:
  // between 0 and the extent n of the particle datasets. Files written
  // before that dataset existed hold n particles in every snapshot.
  long particle_count(long index, long n) const {
    if (!exists("snapshots/particle_count")) return n;
    Handle ds(-1, H5Dclose);
    const std::vector<hsize_t> dims = shape("snapshots/particle_count", H5T_INTEGER, 1, ds);
    if (dims[0] <= static_cast<hsize_t>(index))
      fail("the dataset 'snapshots/particle_count' has shape [" + std::to_string(dims[0]) +
           "], expected [snapshots >= " + std::to_string(index + 1) + "]");
    long v = 0;
    read_element(ds, index, H5T_NATIVE_LONG, &v, "snapshots/particle_count");
    if (v < 0 || v > n)
      fail("snapshot " + std::to_string(index) + " holds " + std::to_string(v) +
           " particles by 'snapshots/particle_count', not between 0 and the attribute 'particle_count' = " +
           std::to_string(n) + " (the particle capacity)");
    return v;
  }

  // The number of snapshots written (snapshots/count).
  long snapshots() const {
    Handle ds(-1, H5Dclose);
    const std::vector<hsize_t> dims = shape("snapshots/count", H5T_INTEGER, 1, ds);
    if (dims[0] != 1) fail("the dataset 'snapshots/count' does not hold one integer");
    long c = 0;
    if (H5Dread(ds.id, H5T_NATIVE_LONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, &c) < 0) fail("cannot read 'snapshots/count'");
    return c;
  }

  double time(long index) const {
    Handle ds(-1, H5Dclose);
    const std::vector<hsize_t> dims = shape("snapshots/time", H5T_FLOAT, 1, ds);
    if (dims[0] <= static_cast<hsize_t>(index))
      fail("the dataset 'snapshots/time' holds " + std::to_string(dims[0]) + " entries, not snapshot " +
           std::to_string(index));
    double v = 0.0;
    read_element(ds, index, H5T_NATIVE_DOUBLE, &v, "snapshots/time");
    return v;
  }

  // The index of species `name` in species/name (fixed-length strings), -1
  // when absent.
  int species_index(const std::string& name) const {
    Handle ds(-1, H5Dclose);
    const std::vector<hsize_t> dims = shape("species/name", H5T_STRING, 1, ds);
    Handle st(H5Dget_type(ds.id), H5Tclose);
    if (st.id < 0 || H5Tis_variable_str(st.id) != 0)
      fail("the dataset 'species/name' does not hold fixed-length strings");
    const size_t len = H5Tget_size(st.id);
    const hsize_t S = dims[0];
    // a name is at most what a scene file can hold; dpm writes one per species
    if (len == 0 || len > (1u << 20) || S > (1u << 20))
      fail("the dataset 'species/name' holds " + std::to_string(S) + " names of " + std::to_string(len) +
           " bytes, not a list of species names");
    std::vector<char> buf(static_cast<size_t>(S) * len);
    if (S > 0 && H5Dread(ds.id, st.id, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0)
      fail("cannot read 'species/name'");
    for (hsize_t i = 0; i < S; ++i)
      if (std::string(&buf[i * len], strnlen(&buf[i * len], len)) == name) return static_cast<int>(i);
    return -1;
  }

 private:
  // Whether the path exists, each of its groups included.
  bool exists(const std::string& path) const {
    for (size_t at = path.find('/');; at = path.find('/', at + 1)) {
      const std::string part = at == std::string::npos ? path : path.substr(0, at);
      if (H5Lexists(f_, part.c_str(), H5P_DEFAULT) <= 0) return false;
      if (at == std::string::npos) return true;
    }
  }

  hid_t f_;
  std::string file_;
};

SnapshotData read_open(const Reader& r, long index, const std::string& species_name, int dimension) {
  const long dim = r.attribute("dimension");
  if (dim != 2 && dim != 3) r.fail("the attribute 'dimension' is " + std::to_string(dim) + ", not 2 or 3");
  if (dim != dimension)
    r.fail("holds a " + std::to_string(dim) + "-D run, the scene is " + std::to_string(dimension) + "-D");
  const long n = r.attribute("particle_count");
  const long count = r.snapshots();
  if (count <= 0) r.fail("holds no snapshot");
  if (index < 0) index = count - 1;
  if (index >= count)
    r.fail("snapshot " + std::to_string(index) + " requested, the file holds " + std::to_string(count));
  const int R = dim == 2 ? 1 : 3;
  // the reading buffers and the particles kept, before any of it is allocated
  const double per_particle = 2.0 * ((2 * dim + R + 1) * sizeof(double) + 2 * sizeof(int));
  const double machine = static_cast<double>(machine_memory_bytes());
  if (n < 0 || (machine > 0 && n * per_particle > machine))
    r.fail("the attribute 'particle_count' is " + std::to_string(n) + ": reading that many particles needs " +
           human_bytes(std::max(0.0, n * per_particle)) + ", this machine has " + describe_machine_memory());
  const int want = r.species_index(species_name);
  // the snapshot's particles, the first `used` rows of its records (the
  // rows after them are fill, docs/output.md "Particle counts")
  const long used = r.particle_count(index, n);
  std::vector<double> pos, vel, w, rad;
  std::vector<int> sp, id;
  r.rows("particles/position", H5T_NATIVE_DOUBLE, H5T_FLOAT, index, n, used, dim, pos);
  r.rows("particles/velocity", H5T_NATIVE_DOUBLE, H5T_FLOAT, index, n, used, dim, vel);
  r.rows("particles/angular_velocity", H5T_NATIVE_DOUBLE, H5T_FLOAT, index, n, used, R, w);
  r.rows("particles/radius", H5T_NATIVE_DOUBLE, H5T_FLOAT, index, n, used, 0, rad);
  r.rows("particles/species", H5T_NATIVE_INT, H5T_INTEGER, index, n, used, 0, sp);
  r.rows("particles/id", H5T_NATIVE_INT, H5T_INTEGER, index, n, used, 0, id);
  SnapshotData out;
  out.time = r.time(index);
  out.dimension = dimension;
  for (long i = 0; i < used; ++i) {
    if (sp[i] != want || want < 0) continue;
    auto bad = [&](const std::string& what) {
      r.fail("particle " + std::to_string(id[i]) + " of snapshot " + std::to_string(index) + " has " + what);
    };
    if (id[i] < 0 || id[i] == INT_MAX) bad("the id " + std::to_string(id[i]) + " (ids lie in [0, 2^31 - 2])");
    if (!(std::isfinite(rad[i]) && rad[i] > 0.0)) bad("the radius " + fmt(rad[i]) + " (a radius is positive)");
    for (long k = 0; k < dim; ++k)
      if (!std::isfinite(pos[i * dim + k]) || !std::isfinite(vel[i * dim + k]))
        bad("a position or velocity that is not a finite number");
    for (long k = 0; k < R; ++k)
      if (!std::isfinite(w[i * R + k])) bad("an angular velocity that is not a finite number");
    for (long k = 0; k < dim; ++k) out.position.push_back(pos[i * dim + k]);
    for (long k = 0; k < dim; ++k) out.velocity.push_back(vel[i * dim + k]);
    for (long k = 0; k < R; ++k) out.angular_velocity.push_back(w[i * R + k]);
    out.radius.push_back(rad[i]);
    out.species.push_back(sp[i]);
    out.id.push_back(id[i]);
  }
  return out;
}

}  // namespace

SnapshotData read_snapshot(const std::string& file, long index, const std::string& species_name, int dimension) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  // a FIFO or a device could block the reader or never end
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw SceneError(file + ": " + (std::filesystem::exists(file, ec) ? "not a regular file" : "no such file"));
  if (H5Fis_hdf5(file.c_str()) <= 0) throw SceneError(file + ": not an HDF5 file (or a truncated one)");
  Handle f(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (f.id < 0) throw SceneError(file + ": cannot open as an HDF5 file written by dpm (truncated or damaged?)");
  return read_open(Reader(f.id, file), index, species_name, dimension);
}

}  // namespace dpm
