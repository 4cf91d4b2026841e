#pragma once
/// \file One name table per enum: the names read from files and options and written to outputs.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace breaksim {

/// One enumerator and its name in files and outputs.
template <class E>
struct EnumName {
  E value;
  const char* name;
};

/// The name of `v` in `table` (every enumerator is listed; "?" would mean a missing entry).
template <class E, std::size_t N>
constexpr const char* enum_name(const std::array<EnumName<E>, N>& table, E v) {
  for (const EnumName<E>& e : table)
    if (e.value == v) return e.name;
  return "?";
}

/// The enumerator named `name`, if any.
template <class E, std::size_t N>
std::optional<E> enum_from_name(const std::array<EnumName<E>, N>& table, std::string_view name) {
  for (const EnumName<E>& e : table)
    if (name == e.name) return e.value;
  return std::nullopt;
}

/// The names as a message lists them: "a" or "b" (or "a", "b" or "c").
template <class E, std::size_t N>
std::string enum_choices(const std::array<EnumName<E>, N>& table) {
  std::string out;
  for (std::size_t k = 0; k < N; ++k) {
    if (k > 0) out += k + 1 == N ? " or " : ", ";
    out += std::string("\"") + table[k].name + "\"";
  }
  return out;
}

/// The names in table order (e.g. for an option's allowed values).
template <class E, std::size_t N>
std::vector<std::string> enum_names(const std::array<EnumName<E>, N>& table) {
  std::vector<std::string> out;
  for (const EnumName<E>& e : table) out.emplace_back(e.name);
  return out;
}

}  // namespace breaksim
