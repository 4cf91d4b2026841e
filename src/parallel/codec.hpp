#pragma once
/// \file Byte encoding of drop specs and lane outputs for messages between processes (the MPI
/// ranks of src/parallel/ranks.*). Numbers travel as their exact bits (CBOR via nlohmann-json,
/// plain structs and arrays of doubles as byte strings), so a lane run from a decoded spec gives
/// the same result as one run from the original. Every rank runs the same binary: plain structs
/// are sent as their memory image. No MPI here, so this is tested without MPI.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "sim/drop.hpp"

namespace breaksim::parallel {

using Bytes = std::vector<std::uint8_t>;

/// The specs of one run_drops call and the thread count asked for (0 = all cores).
Bytes encode_specs(const std::vector<sim::DropSpec>& specs, int threads);
/// Inverse of encode_specs. Throws InputError if `bytes` is not such a message.
void decode_specs(const Bytes& bytes, std::vector<sim::DropSpec>& specs, int& threads);

/// The output of job `job` (an index into the run's job list).
Bytes encode_lane(std::size_t job, const sim::LaneOutput& output);
/// Inverse of encode_lane; returns the job index. Throws InputError if `bytes` is not such a message.
std::size_t decode_lane(const Bytes& bytes, sim::LaneOutput& output);

/// A failed job: `kind` is 'i' (bad input), 'm' (out of memory) or 'e' (any other error).
Bytes encode_error(std::size_t job, char kind, const std::string& message);
/// Inverse of encode_error; returns the job index.
std::size_t decode_error(const Bytes& bytes, char& kind, std::string& message);

}  // namespace breaksim::parallel
