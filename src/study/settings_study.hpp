#pragma once
/// \file `breaksim study`: speed against error over a grid of settings. Two experiments: a reduced
/// validation per setting (breakage, t10, progeny, rebound against a reference with ten times
/// smaller steps), and the follow-up (drops at P0 = 50 % followed past the first impact, each
/// setting against a reference with a ten times smaller step bound).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "model/material.hpp"
#include "sim/settings.hpp"

namespace breaksim::study {

/// One setting of the grid.
struct Config {
  std::string name;
  sim::SimSettings settings;
  int threads = 2;
};

/// The grid of `breaksim study`: the defaults, then one setting varied at a time (motion
/// fraction, d_min, hull vertices, solver iterations) and one thread.
std::vector<Config> default_grid();
/// The reference of `breaksim study`: the defaults with ten times smaller steps.
Config reference_config();
/// Errors of a reduced validation with one setting.
struct Errors {
  double wall = 0;                ///< wall time of the validation (unit: s)
  double breakage_deviation = 0;  ///< mean |fraction - model| / half-width of the 95 % interval
  double t10_error = 0;           ///< max |t10 - model t10| (points)
  double psd_gap = 0;             ///< max PSD gap (points)
  double rebound = 0;             ///< mean rebound energy ratio of unbroken particles
  double rebound_error = 0;       ///< |rebound - reference rebound| (score_against_reference)
  double mass_error = 0;          ///< largest relative mass error
  double normalised = 0;          ///< max of each error over its target (score_against_reference)
};

/// Reduced validation of `mats` with the default scene and `c`'s settings: `energy_count`
/// energies per material, `particles` drops each, first impacts only.
Errors evaluate(const std::vector<model::Material>& mats, const Config& c, int particles, int energy_count, std::uint64_t seed);

/// Sets e.rebound_error and e.normalised (targets: 1 CI half-width, 0.5 t10 points, 2 PSD points,
/// 0.01 of rebound energy ratio).
void score_against_reference(Errors& e, const Errors& reference);

/// Tolerances of the follow-up against the reference (docs/simulation.md, "Accuracy of the
/// follow-up"): a setting is within them when every normalised error is <= 1. Counts and
/// energies are pooled over the materials; the distribution gap is the largest.
namespace followup_tolerance {
inline constexpr double kTolPsdPoints = 2.0;  ///< final progeny distribution (fragments + fines)
/// Number of secondary events, relative: above the noise floor, the reference's own distance
/// to a reference with a 3 % smaller step cap (20.6 % measured on 2026-12-17, docs/simulation.md).
inline constexpr double kTolSecondaryEvents = 0.25;
inline constexpr double kTolSecondaryEnergy = 0.10;  ///< their total energy, relative
inline constexpr double kTolRebreaks = 0.25;         ///< re-breakages, relative to max(reference, 4)
inline constexpr double kTolKinetic = 0.05;          ///< kinetic energy at the end, relative
inline constexpr double kTolCreated = 1e-3;          ///< energy created / impact energy (the hard cases' solver bound)
/// A face-on head-on first contact against its closed form (face_on_error): 1 %, relative.
inline constexpr double kTolFaceOn = 0.01;
}  // namespace followup_tolerance

/// Closed-form check of a setting's first contacts (the study's metrics are statistical and do
/// not see a bias of the first impacts): two 5 mm cubes of `mat`, face on, head on at 10 m/s,
/// started at nine gaps from 9.95 um to 1 mm, so that the first contact step lands at different
/// depths (tests/sim/test_closed_forms.cpp), the last two after free-flight steps; gravity off,
/// no anvil. Returns the largest relative
/// error of either cube's event energy against v^2/8 (J/kg: equal masses, m_eff = m/2 at the
/// centre of the face); 1 when a run records no event.
double face_on_error(const model::Material& mat, const sim::SimSettings& settings);

/// Statistics of the follow-up drops of one material (or, from totals(), of all).
struct FollowStats {
  std::vector<double> sieves, passing;              ///< final progeny, fragments + fines (unit: m, mass %)
  int secondary_events = 0;                         ///< events after each lane's first
  double secondary_energy = 0;                      ///< (unit: J)
  std::vector<int> lane_events;                     ///< secondary events of each drop, in lane order
  std::vector<double> lane_energy;                  ///< their energy per drop (unit: J)
  int rebreaks = 0;                                 ///< breakages after each lane's first event
  double kinetic_end = 0, impact = 0, created = 0;  ///< (unit: J)
  double mass_error = 0;                            ///< largest relative mass error
  double wall = 0, cpu = 0;                         ///< (unit: s)
  std::uint64_t steps = 0;
  int broken_first = 0;      ///< particles broken at their first impact
  double face_on_error = 0;  ///< face_on_error() of the material with these settings (relative)
};

struct FollowConfig {
  std::string name;
  sim::SimSettings settings;
};

/// Normalised errors of a follow-up against its reference (relative unless stated).
struct FollowErrors {
  double psd = 0;  ///< largest gap of the final distribution over the materials (points)
  double events = 0, energy = 0, rebreaks = 0, kinetic = 0;
  /// Noise of `events` and `energy`: the paired spread of the drops about the reference,
  /// sqrt(sum over drops of (a_i - r_i)^2) over the reference's total (not centred: a bias
  /// adds to it as bias^2 / drops). The drops after a breakage are chaotic: an error of this
  /// order does not tell a setting from the reference at this sample size. NaN when the drops
  /// do not pair up (other counts).
  double events_noise = 0, energy_noise = 0;
  double created = 0;     ///< energy created / impact energy
  double face_on = 0;     ///< the setting's face_on_error, the largest over the materials (relative)
  double normalised = 0;  ///< max of each error over its tolerance
};

/// The grid of `breaksim study --followup`: the defaults, then one setting varied at a time.
std::vector<FollowConfig> default_followup_grid();
/// The reference of the follow-up: `s` with a ten times smaller step bound (max_motion_fraction,
/// max_time_step and max_free_time_step / 10), the anvil at full speed and no refined gaps (the
/// stricter choice of each).
sim::SimSettings followup_reference(const sim::SimSettings& s);
/// The reference with its step cap 3 % smaller: a different sequence of steps of the same
/// accuracy. Its distance to the reference is the noise floor of the follow-up metrics (the
/// fragments' collisions are chaotic: any change of the steps changes individual trajectories).
sim::SimSettings followup_reference_perturbed(const sim::SimSettings& s);
/// Drops at P0 = 50 % of each material (default scene, `particles` each, on 2 threads) followed
/// for `after` (unit: s) past the first impact, one entry per material.
std::vector<FollowStats> run_followup(const std::vector<model::Material>& mats, const sim::SimSettings& settings, int particles,
                                      std::uint64_t seed, double after);

/// Counts and energies summed over the materials (mass error: the largest; wall: the last).
FollowStats totals(const std::vector<FollowStats>& v);

/// The follow-up's CPU time measured again (`study --followup --repeats`): the first `count`
/// settings of `grid` are run `repeats` - 1 more times by `follow` (the settings' drops, as for
/// their first run), round after round over them, so that a slow spell of the machine falls on
/// every setting alike. Each run must reproduce the first one's results (`first`, their
/// totals) exactly, else throws std::runtime_error naming the setting (nondeterminism). Sets
/// each repeated setting's `cpu` in `first` to the median of its runs and returns every
/// setting's CPU times per run (unit: s; one for those not repeated). `repeats` >= 1; `progress`
/// (may be empty) is told each setting before its repeat runs (round from 2, name).
/// `first.size()` must equal `grid.size()` and `count` be at most that (else
/// std::invalid_argument).
std::vector<std::vector<double>> repeat_followup(const std::vector<FollowConfig>& grid, size_t count, int repeats,
                                                 std::vector<FollowStats>& first,
                                                 const std::function<std::vector<FollowStats>(const sim::SimSettings&)>& follow,
                                                 const std::function<void(int, const std::string&)>& progress = {});

/// Errors of `a` against the reference `ref` (the same materials in the same order).
FollowErrors compare(const std::vector<FollowStats>& a, const std::vector<FollowStats>& ref);

}  // namespace breaksim::study
