// One snapshot of a dpm output file (core/output/snapshot_reader.hpp).
#include "core/output/snapshot_reader.hpp"

#include <hdf5.h>

#include <cstring>

#include "core/common/errors.hpp"

namespace dpm {

namespace {

// The open file's layout: dimension, particle count and snapshots written;
// `index` resolved (-1: the last).
struct FileLayout {
  long dim = 0, count = 0, n = 0;
};

FileLayout read_layout(hid_t f, const std::string& file, int dimension, long& index) {
  auto fail = [&](const std::string& m) { return SceneError(file + ": " + m); };
  FileLayout l;
  hid_t a = H5Aopen(f, "dimension", H5P_DEFAULT);
  if (a < 0) throw fail("not a dpm output file (no 'dimension' attribute)");
  H5Aread(a, H5T_NATIVE_LONG, &l.dim);
  H5Aclose(a);
  if (l.dim != dimension)
    throw fail("holds a " + std::to_string(l.dim) + "-D run, the scene is " + std::to_string(dimension) + "-D");
  a = H5Aopen(f, "particle_count", H5P_DEFAULT);
  H5Aread(a, H5T_NATIVE_LONG, &l.n);
  H5Aclose(a);
  hid_t d = H5Dopen2(f, "snapshots/count", H5P_DEFAULT);
  if (d < 0) throw fail("no snapshots/count dataset");
  H5Dread(d, H5T_NATIVE_LONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, &l.count);
  H5Dclose(d);
  if (l.count <= 0) throw fail("holds no snapshot");
  if (index < 0) index = l.count - 1;
  if (index >= l.count)
    throw fail("snapshot " + std::to_string(index) + " requested, the file holds " + std::to_string(l.count));
  return l;
}

// The index of species `name` in /species/name, -1 when absent.
int species_index(hid_t f, const std::string& name) {
  int want = -1;
  hid_t sd = H5Dopen2(f, "species/name", H5P_DEFAULT);
  hid_t st = H5Dget_type(sd);
  size_t len = H5Tget_size(st);
  hid_t ss = H5Dget_space(sd);
  hsize_t S = 0;
  H5Sget_simple_extent_dims(ss, &S, nullptr);
  std::vector<char> buf(S * len);
  H5Dread(sd, st, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data());
  for (hsize_t i = 0; i < S; ++i)
    if (std::string(&buf[i * len], strnlen(&buf[i * len], len)) == name) want = static_cast<int>(i);
  H5Sclose(ss);
  H5Tclose(st);
  H5Dclose(sd);
  return want;
}

// Snapshot `index` of a particle dataset [C, n(, cols)] into buf.
void read_rows(hid_t f, const std::string& file, const char* name, hid_t type, long index, long n, long cols,
               void* buf) {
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
  if (e < 0) throw SceneError(file + ": " + std::string("cannot read ") + name);
}

double read_time(hid_t f, long index) {
  double t = 0.0;
  hid_t ds = H5Dopen2(f, "snapshots/time", H5P_DEFAULT);
  hid_t fs = H5Dget_space(ds);
  hsize_t st = static_cast<hsize_t>(index), c1 = 1;
  H5Sselect_hyperslab(fs, H5S_SELECT_SET, &st, nullptr, &c1, nullptr);
  hid_t ms = H5Screate_simple(1, &c1, nullptr);
  H5Dread(ds, H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, &t);
  H5Sclose(ms);
  H5Sclose(fs);
  H5Dclose(ds);
  return t;
}

SnapshotData read_open(hid_t f, const std::string& file, long index, const std::string& species_name, int dimension) {
  const FileLayout l = read_layout(f, file, dimension, index);
  const int want = species_index(f, species_name);
  const long n = l.n, dim = l.dim;
  const int R = dim == 2 ? 1 : 3;
  std::vector<double> pos(n * dim), vel(n * dim), w(n * R), rad(n);
  std::vector<int> sp(n), id(n);
  read_rows(f, file, "particles/position", H5T_NATIVE_DOUBLE, index, n, dim, pos.data());
  read_rows(f, file, "particles/velocity", H5T_NATIVE_DOUBLE, index, n, dim, vel.data());
  read_rows(f, file, "particles/angular_velocity", H5T_NATIVE_DOUBLE, index, n, R, w.data());
  read_rows(f, file, "particles/radius", H5T_NATIVE_DOUBLE, index, n, 0, rad.data());
  read_rows(f, file, "particles/species", H5T_NATIVE_INT, index, n, 0, sp.data());
  read_rows(f, file, "particles/id", H5T_NATIVE_INT, index, n, 0, id.data());
  SnapshotData out;
  out.time = read_time(f, index);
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
  return out;
}

}  // namespace

SnapshotData read_snapshot(const std::string& file, long index, const std::string& species_name, int dimension) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) throw SceneError(file + ": cannot open as an HDF5 file written by dpm");
  try {
    SnapshotData out = read_open(f, file, index, species_name, dimension);
    H5Fclose(f);
    return out;
  } catch (...) {
    H5Fclose(f);
    throw;
  }
}

}  // namespace dpm
