#pragma once
/// \file The random generator every module uses, its uniform draw, and the seed derivations.
///
/// One generator type (std::mt19937_64: the standard fixes its sequence, so the same seed gives
/// the same numbers on every platform) and one way to turn it into a uniform number. Seeds of
/// sub-streams (a lane, a fragment, a validation case) are derived with the named functions
/// below; each keeps the recipe that produced the committed results (pinned state hash, study
/// tables), so they are not merged into one. New code should use derive_seed().
#include <cstdint>
#include <random>

#include "core/hash.hpp"

namespace breaksim {

/// The random generator of every module.
using Rng = std::mt19937_64;

/// Uniform in the open interval (0, 1) from the top 53 bits of one draw: never 0, never 1.
inline double uniform_open01(Rng& rng) {
  const std::uint64_t bits = rng() >> 11;  // 53 bits
  return (static_cast<double>(bits) + 0.5) * 0x1.0p-53;
}

/// Seed of sub-stream `index` of a run seeded with `seed`: both spread by SplitMix64, so that
/// neighbouring seeds and neighbouring indices give unrelated streams. The recipe of a drop's
/// lanes (lane `index` of a drop with seed `seed`); the one to use for new streams.
inline std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t index) { return splitmix64(splitmix64(seed) ^ index); }

/// Seed of the fragmenter for the breakage of body `body_id` in a lane seeded with
/// `lane_seed` (a multiplicative spread of the id, then SplitMix64).
inline std::uint64_t fragment_seed(std::uint64_t lane_seed, std::uint64_t body_id) {
  return splitmix64(lane_seed ^ (0x5bd1e995ULL * (body_id + 1)));
}

/// Seed of the generator that draws a random impact direction for parent `seed` of the
/// fragment study (the seed xor the golden-ratio constant, no spreading).
inline std::uint64_t impact_direction_seed(std::uint64_t seed) { return seed ^ 0x9e3779b97f4a7c15ULL; }

/// Seed of particle `index` of the repeated-impact experiment run with `seed` (a linear
/// combination: distinct for index < 7919, no spreading; Lane spreads it with SplitMix64).
inline std::uint64_t repeated_impact_seed(std::uint64_t seed, std::uint64_t index) { return seed * 7919 + index; }

/// Seed of validation case `index` (an energy) of material `name_hash` (an FNV-1a of the
/// material's name) in a validation run with `seed`.
inline std::uint64_t validation_case_seed(std::uint64_t seed, std::uint64_t index, std::uint64_t name_hash) {
  return (seed * 1000003ULL + index) ^ name_hash;
}

}  // namespace breaksim
