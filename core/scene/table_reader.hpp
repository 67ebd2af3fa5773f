#pragma once
// Reading one table of a scene file (docs/scenes.md): every key is read
// through a TableReader, which checks its type and range and records that it
// was read, so that every key left unread at finish() is reported as
// unknown. Failures are SceneErrors naming the file, the line and the key.
// The TOML library (toml++) stays inside core/scene/table_reader.cpp and
// core/scene/parse_scene.cpp; the table parsers (core/scene/read_*.cpp) see
// only this interface.
#include <algorithm>
#include <initializer_list>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/common/errors.hpp"
#include "core/scene/choices.hpp"

namespace dpm {

class TableReader {
 public:
  // An opaque TOML node (a toml::node of toml++).
  struct Node;

  // `table` is a TOML table; `prefix` its dotted key ("" for the root),
  // `file` the scene's label for messages.
  TableReader(const Node* table, std::string prefix, std::string file);

  // Fails with "file:line: key 'prefix.key': msg", the line that of the key
  // when it is present, else that of the table (none for the root).
  [[noreturn]] void fail(const std::string& key, const std::string& msg) const;
  // The same at the line of entry `index` of the array `key`.
  [[noreturn]] void fail_at_entry(const std::string& key, std::size_t index, const std::string& msg) const;
  std::string full(const std::string& key) const { return prefix_.empty() ? key : prefix_ + "." + key; }
  const std::string& prefix() const { return prefix_; }  // this table's dotted key
  const std::string& file() const { return file_; }
  long line() const;                           // the table's line (0: unknown)
  long line_of(const std::string& key) const;  // a key's line (0: absent)

  bool has(const std::string& key) const;
  // A number within [lo, hi] (lo excluded with lo_open); `def` when absent,
  // required when there is no default.
  double number(const std::string& key, std::optional<double> def, double lo, double hi, bool lo_open = false,
                const char* unit = "");
  long integer(const std::string& key, std::optional<long> def, long lo, long hi);
  bool boolean(const std::string& key, bool def);
  // A non-empty string, or one of `choices` when given.
  std::string string(const std::string& key, std::optional<std::string> def,
                     const std::vector<std::string>& choices = {});
  // One of the spellings of Choices<E> (core/scene/choices.hpp), or of
  // `only` of them when given, as its enum.
  template <class E>
  E choice(const std::string& key, std::optional<E> def, std::initializer_list<E> only = {}) {
    std::vector<std::string> names;
    for (const Choice<E>& c : Choices<E>::all)
      if (only.size() == 0 || std::find_if(only.begin(), only.end(), [&](E v) { return v == c.value; }) != only.end())
        names.emplace_back(c.name);
    const std::string v = string(key, def ? std::optional<std::string>(name_of(*def)) : std::nullopt, names);
    for (const Choice<E>& c : Choices<E>::all)
      if (v == c.name) return c.value;
    return Choices<E>::all[0].value;  // unreachable: string() checked the spelling
  }
  // An array of count_a or count_b numbers.
  std::vector<double> numbers(const std::string& key, std::size_t count_a, std::size_t count_b);
  // The length of the array `key` (1 when it is not an array; 0 when absent).
  std::size_t array_size(const std::string& key) const;
  std::vector<long> integers(const std::string& key, std::size_t count, long lo, long hi);
  // An array of two strings.
  std::optional<std::vector<std::string>> string_pair(const std::string& key);
  // The sub-table `key` as a reader with prefix full(key) (nothing when
  // absent and not required).
  std::optional<TableReader> table(const std::string& key, bool required);
  // The array of tables `key` ([[key]] or inline tables) as readers with
  // prefixes full(key)[k] (none when absent); fails with `what` when `key` is
  // not a non-empty array of tables.
  std::vector<TableReader> tables(const std::string& key, const std::string& what);
  // Fails for every key that was not read.
  void finish() const;

 private:
  const Node* node(const std::string& key);
  const Node* peek(const std::string& key) const;
  [[noreturn]] void fail_node(const std::string& key, const std::string& msg, const Node* n) const;
  const Node* t_;
  std::string prefix_;
  std::string file_;
  std::set<std::string> used_;
};

}  // namespace dpm
