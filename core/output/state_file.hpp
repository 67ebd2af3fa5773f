#pragma once
// The checkpoint file of a run (docs/output.md, "Checkpoints and resume"):
// named arrays and scalars in an HDF5 file, everything the run's future
// depends on. StateWriter builds the file in memory, writes it to PATH.tmp,
// syncs it and renames it over PATH, so that a crash or a full disk while a
// checkpoint is written leaves the previous checkpoint intact. Names are paths ("gas/pressure");
// the groups are made on the way.
#include <cstdint>
#include <string>
#include <vector>

namespace dpm {

// The element types a state array holds.
enum class StateType { F64, F32, I32, I64, U8 };

template <class T>
struct StateTypeOf;
template <>
struct StateTypeOf<double> {
  static constexpr StateType value = StateType::F64;
};
template <>
struct StateTypeOf<float> {
  static constexpr StateType value = StateType::F32;
};
template <>
struct StateTypeOf<int> {
  static constexpr StateType value = StateType::I32;
};
template <>
struct StateTypeOf<long> {
  static constexpr StateType value = StateType::I64;
};
template <>
struct StateTypeOf<unsigned char> {
  static constexpr StateType value = StateType::U8;
};

class StateWriter {
 public:
  explicit StateWriter(const std::string& path);
  ~StateWriter();  // an uncommitted file is removed
  StateWriter(const StateWriter&) = delete;
  StateWriter& operator=(const StateWriter&) = delete;

  // an array of dims[0] x dims[1] x ... elements, row-major
  void put_raw(const std::string& name, StateType type, const void* data, const std::vector<std::uint64_t>& dims);
  template <class T>
  void put(const std::string& name, const std::vector<T>& v) {
    put_raw(name, StateTypeOf<T>::value, v.data(), {v.size()});
  }
  void put(const std::string& name, const std::vector<bool>& v);
  void put(const std::string& name, double v) { put_raw(name, StateType::F64, &v, {1}); }
  void put(const std::string& name, long v) { put_raw(name, StateType::I64, &v, {1}); }
  void put(const std::string& name, int v) { put(name, static_cast<long>(v)); }
  void put(const std::string& name, bool v) { put(name, static_cast<long>(v)); }
  void put(const std::string& name, const std::string& text);
  void put(const std::string& name, const char* text) { put(name, std::string(text)); }
  // Flushes, closes and renames PATH.tmp to PATH. Throws std::runtime_error
  // naming the file and the error (a full disk, a folder that cannot be
  // written).
  void commit();
  const std::string& path() const { return path_; }
  std::uint64_t bytes() const { return bytes_; }  // of the file, after commit()

 private:
  std::string path_, tmp_;
  long file_ = -1;
  bool committed_ = false;
  std::uint64_t bytes_ = 0;
};

class StateReader {
 public:
  // Throws std::runtime_error when the file cannot be opened as a checkpoint.
  explicit StateReader(const std::string& path);
  ~StateReader();
  StateReader(const StateReader&) = delete;
  StateReader& operator=(const StateReader&) = delete;

  bool has(const std::string& name) const;
  std::vector<std::uint64_t> dims(const std::string& name) const;
  // reads the whole array into data, which holds `count` elements (checked
  // against the array's size and type); throws std::runtime_error naming
  // the array otherwise
  void get_raw(const std::string& name, StateType type, void* data, std::uint64_t count) const;
  template <class T>
  std::vector<T> vec(const std::string& name) const {
    std::uint64_t n = 1;
    for (auto d : dims(name)) n *= d;
    std::vector<T> v(n);
    get_raw(name, StateTypeOf<T>::value, v.data(), n);
    return v;
  }
  template <class T>
  void get(const std::string& name, std::vector<T>& v) const {
    v = vec<T>(name);
  }
  void get(const std::string& name, std::vector<bool>& v) const;
  void get(const std::string& name, double& v) const { get_raw(name, StateType::F64, &v, 1); }
  void get(const std::string& name, long& v) const { get_raw(name, StateType::I64, &v, 1); }
  void get(const std::string& name, int& v) const;
  void get(const std::string& name, bool& v) const;
  void get(const std::string& name, std::string& text) const;
  double number(const std::string& name) const {
    double v;
    get(name, v);
    return v;
  }
  long integer(const std::string& name) const {
    long v;
    get(name, v);
    return v;
  }
  std::string text(const std::string& name) const {
    std::string v;
    get(name, v);
    return v;
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  long file_ = -1;
};

}  // namespace dpm
