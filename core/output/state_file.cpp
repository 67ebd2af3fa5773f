// The checkpoint file (core/output/state_file.hpp).
#include "core/output/state_file.hpp"

#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace dpm {

namespace {

hid_t h5_type(StateType t) {
  switch (t) {
    case StateType::F64: return H5T_NATIVE_DOUBLE;
    case StateType::F32: return H5T_NATIVE_FLOAT;
    case StateType::I32: return H5T_NATIVE_INT;
    case StateType::I64: return H5T_NATIVE_LONG;
    case StateType::U8: return H5T_NATIVE_UCHAR;
  }
  return H5T_NATIVE_DOUBLE;
}

std::size_t type_size(StateType t) {
  switch (t) {
    case StateType::F64: return 8;
    case StateType::F32: return 4;
    case StateType::I32: return 4;
    case StateType::I64: return 8;
    case StateType::U8: return 1;
  }
  return 8;
}

// fsync of a file or a folder; false (errno set) when it fails
bool sync_path(const std::string& p, bool dir) {
  const int fd = ::open(p.c_str(), (dir ? O_RDONLY | O_DIRECTORY : O_RDWR) | O_CLOEXEC);
  if (fd < 0) return false;
  const int rc = ::fsync(fd);
  const int e = errno;
  ::close(fd);
  errno = e;
  return rc == 0;
}

}  // namespace

StateWriter::StateWriter(const std::string& path) : path_(path), tmp_(path + ".tmp") {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  // The file is built in memory (HDF5's core driver, no backing store) and
  // written with plain writes at commit(): a full disk is then an error of
  // write(2) that the run reports, never an HDF5 file it cannot close.
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_fapl_core(fapl, 1 << 20, 0);
  const hid_t f = H5Fcreate(tmp_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  H5Pclose(fapl);
  if (f < 0) throw std::runtime_error("cannot create the checkpoint " + path_ + " in memory");
  file_ = static_cast<long>(f);
}

StateWriter::~StateWriter() {
  if (file_ >= 0) H5Fclose(static_cast<hid_t>(file_));
  if (!committed_) std::remove(tmp_.c_str());
}

void StateWriter::put_raw(const std::string& name, StateType type, const void* data,
                          const std::vector<std::uint64_t>& dims) {
  std::vector<hsize_t> d(dims.begin(), dims.end());
  std::uint64_t n = 1;
  for (auto k : dims) n *= k;
  const hid_t f = static_cast<hid_t>(file_);
  hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  hid_t space = H5Screate_simple(static_cast<int>(d.size()), d.data(), nullptr);
  hid_t ds = H5Dcreate2(f, name.c_str(), h5_type(type), space, lcpl, H5P_DEFAULT, H5P_DEFAULT);
  H5Pclose(lcpl);
  herr_t rc = ds < 0 ? -1 : 0;
  if (ds >= 0 && n > 0) rc = H5Dwrite(ds, h5_type(type), H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
  if (ds >= 0) H5Dclose(ds);
  H5Sclose(space);
  if (rc < 0) throw std::runtime_error("cannot store '" + name + "' in the checkpoint " + path_);
}

void StateWriter::put(const std::string& name, const std::vector<bool>& v) {
  std::vector<unsigned char> b(v.begin(), v.end());
  put(name, b);
}

void StateWriter::put(const std::string& name, const std::string& text) {
  std::vector<unsigned char> b(text.begin(), text.end());
  put(name, b);
}

void StateWriter::commit() {
  const hid_t f = static_cast<hid_t>(file_);
  if (H5Fflush(f, H5F_SCOPE_GLOBAL) < 0) throw std::runtime_error("cannot finish the checkpoint " + path_);
  const ssize_t size = H5Fget_file_image(f, nullptr, 0);
  std::vector<unsigned char> image(size > 0 ? static_cast<std::size_t>(size) : 0);
  if (size <= 0 || H5Fget_file_image(f, image.data(), image.size()) != size)
    throw std::runtime_error("cannot finish the checkpoint " + path_);
  H5Fclose(f);
  file_ = -1;
  const auto dir = std::filesystem::path(path_).parent_path();
  std::error_code ec;
  if (!dir.empty()) std::filesystem::create_directories(dir, ec);
  const int fd = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot write the checkpoint " + tmp_ + ": " + std::strerror(errno));
  std::size_t done = 0;
  int error = 0;
  while (done < image.size()) {
    const ssize_t w = ::write(fd, image.data() + done, image.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      error = w < 0 ? errno : ENOSPC;
      break;
    }
    done += static_cast<std::size_t>(w);
  }
  if (error == 0 && ::fsync(fd) != 0) error = errno;
  if (::close(fd) != 0 && error == 0) error = errno;
  if (error != 0)
    throw std::runtime_error("cannot write the checkpoint " + tmp_ + " (" + std::to_string(image.size()) +
                             " bytes): " + std::strerror(error));
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0)
    throw std::runtime_error("cannot rename the checkpoint " + tmp_ + " to " + path_ + ": " + std::strerror(errno));
  committed_ = true;
  bytes_ = image.size();
  sync_path(dir.empty() ? "." : dir.string(), true);  // the rename on disk (best effort)
}

StateReader::StateReader(const std::string& path) : path_(path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) throw std::runtime_error(path + " cannot be opened as an HDF5 file");
  file_ = static_cast<long>(f);
}

StateReader::~StateReader() {
  if (file_ >= 0) H5Fclose(static_cast<hid_t>(file_));
}

bool StateReader::has(const std::string& name) const {
  const hid_t f = static_cast<hid_t>(file_);
  // every component of the path must exist (H5Lexists fails on a missing group)
  std::size_t pos = 0;
  while (true) {
    pos = name.find('/', pos + 1);
    const std::string part = name.substr(0, pos);
    if (H5Lexists(f, part.c_str(), H5P_DEFAULT) <= 0) return false;
    if (pos == std::string::npos) return true;
  }
}

std::vector<std::uint64_t> StateReader::dims(const std::string& name) const {
  if (!has(name)) throw std::runtime_error("the checkpoint " + path_ + " has no '" + name + "'");
  const hid_t ds = H5Dopen2(static_cast<hid_t>(file_), name.c_str(), H5P_DEFAULT);
  if (ds < 0) throw std::runtime_error("the checkpoint " + path_ + ": '" + name + "' is not an array");
  const hid_t space = H5Dget_space(ds);
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> d(rank > 0 ? rank : 0);
  if (rank > 0) H5Sget_simple_extent_dims(space, d.data(), nullptr);
  H5Sclose(space);
  H5Dclose(ds);
  return std::vector<std::uint64_t>(d.begin(), d.end());
}

void StateReader::get_raw(const std::string& name, StateType type, void* data, std::uint64_t count) const {
  std::uint64_t n = 1;
  for (auto d : dims(name)) n *= d;
  if (n != count)
    throw std::runtime_error("the checkpoint " + path_ + ": '" + name + "' holds " + std::to_string(n) +
                             " values where this run has " + std::to_string(count));
  const hid_t ds = H5Dopen2(static_cast<hid_t>(file_), name.c_str(), H5P_DEFAULT);
  const hid_t ft = H5Dget_type(ds);
  const bool same = H5Tget_class(ft) == H5Tget_class(h5_type(type)) && H5Tget_size(ft) == type_size(type);
  H5Tclose(ft);
  herr_t rc = same ? 0 : -1;
  if (same && n > 0) rc = H5Dread(ds, h5_type(type), H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
  H5Dclose(ds);
  if (rc < 0) throw std::runtime_error("the checkpoint " + path_ + ": cannot read '" + name + "'");
}

void StateReader::get(const std::string& name, std::vector<bool>& v) const {
  const auto b = vec<unsigned char>(name);
  v.assign(b.begin(), b.end());
}

void StateReader::get(const std::string& name, int& v) const { v = static_cast<int>(integer(name)); }
void StateReader::get(const std::string& name, bool& v) const { v = integer(name) != 0; }

void StateReader::get(const std::string& name, std::string& text) const {
  const auto b = vec<unsigned char>(name);
  text.assign(b.begin(), b.end());
}

}  // namespace dpm
