#include "scene/internal/toml_reader.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "core/output_dir.hpp"

namespace breaksim::scene {

TomlReader::TomlReader(const toml::table& t, std::string where, std::string prefix)
    : table_(&t), where_(std::move(where)), prefix_(std::move(prefix)) {}

std::string TomlReader::at(const std::string& key) const { return where_ + ": " + prefix_ + key; }

const toml::node* TomlReader::get(const std::string& key) {
  used_.insert(key);
  return table_->get(key);
}

std::optional<double> TomlReader::quantity_opt(const std::string& key, Dimension d) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (auto v = n->value<double>(); v && (n->is_floating_point() || n->is_integer())) {
    if (!std::isfinite(*v)) throw InputError(at(key) + ": not finite");
    return *v;
  }
  if (auto s = n->value<std::string>()) return parse_quantity(*s, d, at(key));
  throw InputError(at(key) + ": expected a number or a quantity string like \"5.47 mm\" (SI unit " + si_unit(d) + ")");
}

double TomlReader::quantity(const std::string& key, Dimension d) {
  auto v = quantity_opt(key, d);
  if (!v) throw InputError(at(key) + ": missing (unit " + si_unit(d) + ")");
  return *v;
}

std::optional<double> TomlReader::number_opt(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (n->is_floating_point() || n->is_integer()) {
    const double v = *n->value<double>();
    if (!std::isfinite(v)) throw InputError(at(key) + ": not finite");
    return v;
  }
  if (auto s = n->value<std::string>()) return parse_quantity(*s, Dimension::Dimensionless, at(key));
  throw InputError(at(key) + ": expected a number");
}

double TomlReader::number(const std::string& key) {
  auto v = number_opt(key);
  if (!v) throw InputError(at(key) + ": missing");
  return *v;
}

std::optional<long long> TomlReader::integer_opt(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (!n->is_integer()) throw InputError(at(key) + ": expected an integer");
  return *n->value<long long>();
}

std::optional<std::string> TomlReader::string_opt(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (!n->is_string()) throw InputError(at(key) + ": expected a string");
  return *n->value<std::string>();
}

std::string TomlReader::string(const std::string& key) {
  auto v = string_opt(key);
  if (!v) throw InputError(at(key) + ": missing");
  return *v;
}

std::optional<bool> TomlReader::boolean_opt(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (!n->is_boolean()) throw InputError(at(key) + ": expected true or false");
  return *n->value<bool>();
}

std::vector<double> TomlReader::number_array(const std::string& key, size_t expected) {
  const toml::node* n = get(key);
  if (!n) throw InputError(at(key) + ": missing");
  const toml::array* a = n->as_array();
  if (!a) throw InputError(at(key) + ": expected an array of numbers");
  if (a->size() != expected) {
    throw InputError(at(key) + ": expected " + std::to_string(expected) + " numbers, got " + std::to_string(a->size()));
  }
  std::vector<double> out;
  for (const auto& e : *a) {
    if (!(e.is_floating_point() || e.is_integer())) throw InputError(at(key) + ": every entry must be a number");
    out.push_back(*e.value<double>());
  }
  return out;
}

std::optional<TomlReader> TomlReader::table_opt(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  const toml::table* t = n->as_table();
  if (!t) throw InputError(at(key) + ": expected a table");
  return TomlReader(*t, where_, prefix_ + key + ".");
}

void TomlReader::reject_unknown() const {
  for (const auto& [k, v] : *table_) {
    const std::string key(k.str());
    if (!used_.count(key)) throw InputError(at(key) + ": unknown key");
  }
}

toml::table parse_toml_file(const std::string& path) {
  // Bounded read: a folder, a device such as /dev/zero or a huge file is refused up front.
  return parse_toml_text(read_file_bounded(path, kMaxTomlFileBytes), path);
}

toml::table parse_toml_text(const std::string& text, const std::string& where) {
  if (text.size() > kMaxTomlFileBytes) throw InputError(where + ": text too large");
  try {
    return toml::parse(text, where);
  } catch (const toml::parse_error& e) {
    std::ostringstream msg;
    msg << where << ":" << e.source().begin.line << ":" << e.source().begin.column << ": " << e.description();
    throw InputError(msg.str());
  }
}

}  // namespace breaksim::scene
