// [fragmenter] tables (internal/fragmenter_settings.hpp) and the `fragment` command's settings file.
#include "scene/internal/fragmenter_settings.hpp"

#include "core/error.hpp"
#include "scene/fragment_job.hpp"

namespace breaksim::scene {

void read_fragmenter_settings(TomlReader& r, fragmenter::FragmenterSettings& s,
                              const std::map<std::string, std::string>& elsewhere) {
  using FS = fragmenter::FragmenterSettings;
  for (const fragmenter::FragmenterField& f : fragmenter::fragmenter_fields()) {
    const std::string key = f.name;
    if (const auto it = elsewhere.find(key); it != elsewhere.end()) {
      if (r.has(key)) throw InputError(r.at(key) + ": " + it->second);
      continue;
    }
    if (const auto* m = std::get_if<double FS::*>(&f.member)) {
      const std::optional<double> v =
          f.dimension == Dimension::Dimensionless ? r.number_opt(key) : r.quantity_opt(key, f.dimension);
      if (v) s.** m = *v;
    } else if (const auto* im = std::get_if<int FS::*>(&f.member)) {
      if (auto v = r.integer_opt(key)) {
        if (!fragmenter::in_range(f, static_cast<double>(*v))) throw InputError(r.at(key) + ": " + f.range);
        s.** im = static_cast<int>(*v);
      }
    } else if (const auto* bm = std::get_if<bool FS::*>(&f.member)) {
      if (auto v = r.boolean_opt(key)) s.** bm = *v;
    }
  }
  r.reject_unknown();
}

namespace {
fragmenter::FragmenterSettings settings_of(const toml::table& t, const std::string& path) {
  TomlReader top(t, path);
  fragmenter::FragmenterSettings s;
  auto fr = top.table_opt("fragmenter");
  top.reject_unknown();
  if (!fr) throw InputError(path + ": expected a [fragmenter] table (the fragmenter's settings, docs/fragmenter.md)");
  read_fragmenter_settings(*fr, s, {{"d_min", "set by --d-min (the fragment command's minimum fragment size)"}});
  fragmenter::validate_settings(s, path, "fragmenter.");
  return s;
}
}  // namespace

fragmenter::FragmenterSettings load_fragmenter_settings(const std::string& path) {
  return settings_of(parse_toml_file(path), path);
}

fragmenter::FragmenterSettings parse_fragmenter_settings(const std::string& toml_text, const std::string& where) {
  return settings_of(parse_toml_text(toml_text, where), where);
}

}  // namespace breaksim::scene
