#pragma once
/// \file Reading a [fragmenter] table (scene files, the `fragment` command's settings file)
/// through the fragmenter's field table, fragmenter::fragmenter_fields().
#include <map>
#include <string>

#include "fragmenter/settings.hpp"
#include "scene/internal/toml_reader.hpp"

namespace breaksim::scene {

/// Reads every field of fragmenter::fragmenter_fields() present in `r` into `s`; integers are
/// range-checked here (so that they fit), the rest by fragmenter::validate_settings afterwards.
/// A key of `elsewhere` is rejected with its message (the setting is given elsewhere); unknown
/// keys are rejected. Throws InputError naming the file and the key.
void read_fragmenter_settings(TomlReader& r, fragmenter::FragmenterSettings& s,
                              const std::map<std::string, std::string>& elsewhere);

}  // namespace breaksim::scene
