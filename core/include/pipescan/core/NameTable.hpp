#pragma once

// An enum's names in files and on the command line, kept in one table per enum: the name of a
// value, the value of a name, and the list of names for an error message.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace pipescan::core {

template <class Enum>
struct Named {
  Enum value;
  const char* name;
};

/// The name of `value` in `table`, "?" when the table lacks it.
template <class Enum, std::size_t N>
const char* nameOf(const Named<Enum> (&table)[N], Enum value) {
  for (const auto& entry : table)
    if (entry.value == value) return entry.name;
  return "?";
}

/// The value named `name` exactly, nullopt when none is.
template <class Enum, std::size_t N>
std::optional<Enum> valueNamed(const Named<Enum> (&table)[N], std::string_view name) {
  for (const auto& entry : table)
    if (name == entry.name) return entry.value;
  return std::nullopt;
}

/// "a, b or c": the table's names for a message.
template <class Enum, std::size_t N>
std::string nameList(const Named<Enum> (&table)[N]) {
  std::string out;
  for (std::size_t i = 0; i < N; ++i)
    out += (i == 0 ? "" : i + 1 == N ? " or " : ", ") + std::string(table[i].name);
  return out;
}

}  // namespace pipescan::core
