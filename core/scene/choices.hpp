#pragma once
// The spellings of a scene's choices: each enum has one table of
// {value, name} entries (Choices<E>::all, next to the enum's spec), from
// which the parser takes the allowed strings, and name_of() the spelling
// that `dpm check` and the output print. Host-only, no Kokkos.
#include <array>
#include <string>
#include <vector>

namespace dpm {

template <class E>
struct Choice {
  E value;
  const char* name;
};

// Specialised for every enum a scene chooses: static constexpr
// std::array<Choice<E>, N> all.
template <class E>
struct Choices;

template <class E>
const char* name_of(E value) {
  for (const Choice<E>& c : Choices<E>::all)
    if (c.value == value) return c.name;
  return "?";
}

template <class E>
std::vector<std::string> names_of() {
  std::vector<std::string> out;
  for (const Choice<E>& c : Choices<E>::all) out.emplace_back(c.name);
  return out;
}

}  // namespace dpm
