#pragma once
/// \file Strict reading of TOML tables: every key is read through here, so that unknown keys,
/// missing keys and wrong units are reported with the key's full name and the file.
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "core/units.hpp"

namespace breaksim::scene {

/// Wraps one TOML table; `where` prefixes messages (file name and table path).
class TomlReader {
public:
  TomlReader(const toml::table& t, std::string where, std::string prefix = "");

  /// Required / optional quantity in SI: a bare number is SI, a string carries a unit suffix.
  double quantity(const std::string& key, Dimension d);
  std::optional<double> quantity_opt(const std::string& key, Dimension d);
  double number(const std::string& key);
  std::optional<double> number_opt(const std::string& key);
  std::optional<long long> integer_opt(const std::string& key);
  std::string string(const std::string& key);
  std::optional<std::string> string_opt(const std::string& key);
  std::optional<bool> boolean_opt(const std::string& key);
  std::vector<double> number_array(const std::string& key, size_t expected_size);
  /// True if `key` is present (it is then counted as read).
  bool has(const std::string& key) { return get(key) != nullptr; }
  /// A sub-table, if present.
  std::optional<TomlReader> table_opt(const std::string& key);

  /// Throws InputError naming the first key that was never read.
  void reject_unknown() const;
  /// "file: key" prefix for a message about `key`.
  std::string at(const std::string& key) const;

private:
  const toml::node* get(const std::string& key);
  const toml::table* table_;
  std::string where_, prefix_;
  std::set<std::string> used_;
};

/// Largest TOML file read (unit: bytes).
inline constexpr std::size_t kMaxTomlFileBytes = 1 << 20;

/// Reads (at most kMaxTomlFileBytes of a regular file) and parses a TOML file; throws
/// InputError with the file name, line and column on a syntax error.
toml::table parse_toml_file(const std::string& path);
/// Parses TOML text of at most kMaxTomlFileBytes; `where` names it in messages (file-like:
/// "where:line:column: ..."). Throws InputError.
toml::table parse_toml_text(const std::string& text, const std::string& where);

}  // namespace breaksim::scene
