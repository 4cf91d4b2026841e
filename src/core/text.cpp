#include "core/text.hpp"

#include <cctype>
#include <sstream>

#include "core/error.hpp"

namespace breaksim {
namespace {

bool blank(std::string_view s) {
  for (char c : s) {
    if (!std::isspace(static_cast<unsigned char>(c))) return false;
  }
  return true;
}

}  // namespace

std::string format_number(double v, int significant) {
  std::ostringstream s;
  s.precision(significant);
  s << v;
  return s.str();
}

std::vector<std::string> split_list(std::string_view text, std::string_view what) {
  if (blank(text)) throw InputError(std::string(what) + ": empty list");
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    const std::string_view item = text.substr(start, comma == std::string_view::npos ? text.npos : comma - start);
    if (blank(item)) throw InputError(std::string(what) + ": malformed list '" + std::string(text) + "' (empty item)");
    out.emplace_back(item);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

}  // namespace breaksim
