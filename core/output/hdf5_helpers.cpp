// HDF5 wrappers (core/output/hdf5_helpers.hpp).
#include "core/output/hdf5_helpers.hpp"

namespace dpm::h5 {

void check(herr_t e, const char* what) {
  if (e < 0) throw Error(std::string("HDF5 error: ") + what);
}
hid_t checked(hid_t id, const char* what) {
  if (id < 0) throw Error(std::string("HDF5 error: ") + what);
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
void write_record(hid_t file, const char* name, hid_t type, long index, const void* data, long records) {
  hid_t d = checked(H5Dopen2(file, name, H5P_DEFAULT), name);
  hid_t fs = H5Dget_space(d);
  int rank = H5Sget_simple_extent_ndims(fs);
  std::vector<hsize_t> dims(rank), start(rank, 0), count(rank);
  H5Sget_simple_extent_dims(fs, dims.data(), nullptr);
  start[0] = static_cast<hsize_t>(index);
  count[0] = static_cast<hsize_t>(records);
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

std::vector<long> dataset_extents(hid_t file, const char* name) {
  if (H5Lexists(file, name, H5P_DEFAULT) <= 0) return {};
  hid_t d = H5Dopen2(file, name, H5P_DEFAULT);
  if (d < 0) return {};
  hid_t sp = H5Dget_space(d);
  hsize_t dims[8] = {0};
  const int rank = H5Sget_simple_extent_ndims(sp);
  std::vector<long> out;
  if (rank >= 1 && rank <= 8) {
    H5Sget_simple_extent_dims(sp, dims, nullptr);
    out.assign(dims, dims + rank);
  }
  H5Sclose(sp);
  H5Dclose(d);
  return out;
}

void write_1d(hid_t loc, const char* name, const std::vector<double>& v) {
  hsize_t n1 = v.size();
  hid_t sp = H5Screate_simple(1, &n1, nullptr);
  hid_t d = checked(H5Dcreate2(loc, name, H5T_NATIVE_DOUBLE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), name);
  check(H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), name);
  H5Dclose(d);
  H5Sclose(sp);
}

}  // namespace dpm::h5
