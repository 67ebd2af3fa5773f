#pragma once
// Minimal HDF5 reading for tests (whole datasets as doubles or longs).
#include <hdf5.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace dpm::test {

inline std::vector<double> read_doubles(const std::string& file, const std::string& name) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) throw std::runtime_error("cannot open " + file);
  hid_t d = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
  if (d < 0) {
    H5Fclose(f);
    throw std::runtime_error("no dataset " + name + " in " + file);
  }
  hid_t s = H5Dget_space(d);
  hssize_t n = H5Sget_simple_extent_npoints(s);
  std::vector<double> v(static_cast<size_t>(n));
  H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(s);
  H5Dclose(d);
  H5Fclose(f);
  return v;
}

inline long read_count(const std::string& file, const std::string& name) {
  auto v = read_doubles(file, name);
  return v.empty() ? -1 : static_cast<long>(v[0]);
}

}  // namespace dpm::test
