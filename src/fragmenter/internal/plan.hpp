#pragma once
/// \file Internal to the fragmenter (src/fragmenter only, and its tests): the plan's walk along
/// the target's mass axis (retained fraction q from the coarse end), shared by the plane cuts
/// and by plan_fragments(). Unit sizes (parent sieve size 1), volumes in L^3.
#include <vector>

#include "core/random.hpp"
#include "fragmenter/fragmenter.hpp"
#include "fragmenter/internal/region.hpp"

namespace breaksim::fragmenter::detail {

/// Length on the mass axis of the piece starting at retained fraction q whose volume is that of
/// a cell of the size at `at` (0..1) of its own extent: D V0 = k(s) s^3, s = x(q + at D), at
/// most `room` (bisection to 1e-9 of room).
double piece_length(const Quantiles& Q, const ShapeFactors& kf, double V0, double q, double at, double room);

/// The walk of plan_fragments over [q_start, q_end) of the mass axis: a piece starting at q gets
/// its extent D first (the volume of a cell of the size at its middle, or, with
/// uniform_in_piece false, at the point where its size is taken), then its size at a uniform
/// fraction theta of the extent, s = x(q + theta D); the last piece (the max_fragments-th) takes
/// what is left. Volumes D V0 (unit: L^3) sum to (q_end - q_start) V0 when the walk ends at q_end.
std::vector<PlannedFragment> plan_pieces(const Quantiles& Q, double q_end, double V0, const ShapeFactors& kf, int max_fragments,
                                         Rng& rng, bool uniform_in_piece, double q_start);

}  // namespace breaksim::fragmenter::detail
