#pragma once
// The bridge between toml++ and TableReader's opaque nodes: only the two
// TUs that parse TOML (core/scene/table_reader.cpp, core/scene/parse_scene.cpp)
// include it.
#include <toml++/toml.h>

#include "core/scene/table_reader.hpp"

namespace dpm {

inline const toml::node* toml_node(const TableReader::Node* n) { return reinterpret_cast<const toml::node*>(n); }
inline const TableReader::Node* reader_node(const toml::node* n) {
  return reinterpret_cast<const TableReader::Node*>(n);
}

}  // namespace dpm
