#pragma once
// Small wrappers of the HDF5 C API for dpm's output files
// (core/output/output_file.hpp): checked calls, attributes, datasets
// allocated at creation, records written in place.
#include <hdf5.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace dpm::h5 {

struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

void check(herr_t e, const char* what);
hid_t checked(hid_t id, const char* what);
void attr_string(hid_t obj, const char* name, const std::string& value);
void attr_doubles(hid_t obj, const char* name, const std::vector<double>& v);
void attr_long(hid_t obj, const char* name, long v);
// contiguous dataset, allocated at creation, filled with `fill`
hid_t make_dataset(hid_t loc, const char* name, hid_t type, std::vector<hsize_t> dims, const void* fill);
// a rank-1 dataset holding v
void write_1d(hid_t loc, const char* name, const std::vector<double>& v);
// writes `data` at [index, ...] of a dataset whose first dimension is the
// record (`records` consecutive records from there)
void write_record(hid_t file, const char* name, hid_t type, long index, const void* data, long records = 1);
void write_scalar_long(hid_t file, const char* name, long v);
// the extents of a dataset (its shape), empty when it is missing
std::vector<long> dataset_extents(hid_t file, const char* name);

}  // namespace dpm::h5
