#pragma once
/// \file Small text helpers shared by the modules: number formatting and list splitting.
#include <string>
#include <string_view>
#include <vector>

namespace breaksim {

/// `v` as std::ostream prints it with `significant` significant digits (default notation):
/// the form of the numbers in breaksim's messages and CSV outputs.
std::string format_number(double v, int significant = 10);

/// Splits a comma-separated list into its items, kept as written (not trimmed). Throws
/// InputError naming `what` on an empty list and on an empty (or blank) item, including a
/// leading or trailing comma ("a,,b", "a,", ",a").
std::vector<std::string> split_list(std::string_view text, std::string_view what);

}  // namespace breaksim
