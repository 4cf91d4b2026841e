#pragma once
/// \file Deterministic hashing for seeds and state hashes (no platform-dependent std::hash).
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace breaksim {

/// SplitMix64 finaliser: spreads a seed (or a seed combined with an index) over 64 bits.
inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// FNV-1a over bytes; add_word() folds a whole 64-bit word in one step.
struct Fnv1a {
  std::uint64_t h = 1469598103934665603ULL;
  void bytes(const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ c[i]) * 1099511628211ULL;
  }
  void add(double v) { bytes(&v, sizeof v); }
  void add(std::int64_t v) { bytes(&v, sizeof v); }
  void add(std::string_view s) { bytes(s.data(), s.size()); }
  void add_word(std::uint64_t w) { h = (h ^ w) * 1099511628211ULL; }
};

}  // namespace breaksim
