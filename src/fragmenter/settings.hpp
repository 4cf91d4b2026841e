#pragma once
/// \file Settings of the fragmenter: every field has its unit and default. The field table
/// (fragmenter_fields()) is the one place that names each field for the TOML readers (a
/// `[fragmenter]` table), the validation at the fragmenter's entry and the JSON outputs: a new
/// setting is a member here plus a row in src/fragmenter/settings.cpp. No Voro++ here: the
/// simulation carries these settings (sim::SimSettings::fragmenter) without seeing Voro++.
#include <string>
#include <variant>
#include <vector>

#include "core/units.hpp"

namespace breaksim::fragmenter {

/// Settings of the fragmenter; every field has its unit and default.
struct FragmenterSettings {
  /// Minimum fragment size kept as a body; smaller cells go to the fines record (unit: m).
  double d_min = 0.25e-3;
  /// Refinement of fragment sizes toward the impact point: 0 = none (dimensionless, >= 0).
  double impact_refinement = 1.0;
  /// Maximum number of cells one parent is cut into (bounds the cost) (dimensionless).
  int max_cells = 4000;
  /// Volume of a cell over its sieve size cubed, used to turn a planned fragment size into a
  /// planned volume (dimensionless, in (0.01, 10)). Measured on this project's cells: see README.
  double shape_factor = 0.4;
  /// Plan: a piece's length is that of a cell of the size at its middle and its size is taken at
  /// a uniform point of it, independently (exact in expectation where the size is realised);
  /// false: length and size at the same uniform point (dimensionless switch).
  bool uniform_in_piece = true;
  /// At most this many of the largest planned pieces are cut off as plane cuts, from the side
  /// away from the impact, each with its planned volume (exact) and its planned size (the cut's
  /// direction turns from the region's shortest axis to its longest) (dimensionless, [0, 100]).
  int cap_pieces = 6;
  /// Only pieces planned at least this size are plane cuts (unit: parent size L, >= 0).
  double cap_min_size = 0.4;
  /// Bisection steps on the cut's direction for the planned size (dimensionless, [0, 30]).
  int cap_angle_steps = 6;
  /// Fragments fitted in the first level: the largest `coarse_cells` planned fragments and one
  /// "rest" cell at the impact point are fitted first (few cells, cheap passes); the rest cell is
  /// then cut into the finer fragments and the fines cells. 0 = one level (dimensionless, >= 0).
  int coarse_cells = 8;
  /// Newton iterations of the first (coarse) level's weight fit (dimensionless, [0, 100]).
  int coarse_newton_iterations = 12;
  /// Rounds of size correction of the coarse level: each coarse cell gets the volume that gives
  /// its planned sieve size at its present shape, then the level is refitted (dimensionless, [0, 10]).
  int coarse_size_rounds = 0;
  /// Learn the shape factor per relative size for this parent shape (cached, see ShapeFactors):
  /// worth it when many parents share one shape (the particles of a drop test); otherwise the
  /// constant `shape_factor` is used (dimensionless switch).
  bool learn_shape = false;
  /// Parents cut per calibration round when a shape is learned (dimensionless, [1, 1000]).
  int calibration_seeds = 24;
  /// Calibration rounds when a shape is learned (dimensionless, [1, 10]).
  int calibration_rounds = 2;
  /// A largest planned fragment at least this size (unit: parent size L) is seeded as a slab across
  /// the parent's shortest principal axis, away from the impact (dimensionless; >= 1 = off).
  double slab_size = 0.9;
  /// Where that seed sits along the axis, as a fraction of the distance from the centroid to the
  /// surface (dimensionless, (0, 1)).
  double slab_depth = 0.6;
  /// Newton iterations of the last (fine) level's weight fit: 1 = one correction pass after the
  /// first tessellation (dimensionless, [0, 100]).
  int fine_newton_iterations = 1;
  /// A fine level holding more than this fraction of the parent's volume is fitted with
  /// `coarse_newton_iterations` instead (dimensionless, [0, 1]).
  double fine_fit_mass = 0.3;
  /// Relative tolerance on each cell's volume in the weight fit (dimensionless, (0, 1)); cells
  /// smaller than `volume_abs_tolerance` of the parent are judged on that absolute tolerance.
  double volume_tolerance = 1e-2;
  /// Absolute volume tolerance of the fit, as a fraction of the parent volume (dimensionless, (0, 1)).
  double volume_abs_tolerance = 1e-5;
  /// A Newton step is shortened beforehand so that no face between two cells moves into a cell
  /// by more than this multiple of the cell's equivalent radius (the face shift is
  /// (dw_j - dw_i) / (2 d_ij)) (dimensionless, >= 0; 0 = off: steps are only halved after a pass
  /// shows them bad).
  double step_face_limit = 2.0;
  /// Initial weights are lowered until every seed lies inside its own power cell with this
  /// margin: w_j - w_i <= own_cell_margin * |s_i - s_j|^2 for every pair, so that no cell of the
  /// first pass is empty (dimensionless, in [0, 1); 0 = off: an emptying guess is shrunk instead).
  double own_cell_margin = 0.8;
  /// Number of cells the lumped fines region near the impact point is cut into (dimensionless, [1, 1000]).
  int fines_cells = 4;
  /// Equal-mass entries the lumped fines mass is recorded as, at the target's quantiles below
  /// d_min (dimensionless, [1, 1000]).
  int fines_classes = 8;
};

/// One field of FragmenterSettings: name, member, unit, range, doc.
struct FragmenterField {
  const char* name;      ///< key under [fragmenter] in a TOML file and in messages
  const char* json_key;  ///< key in the outputs' "fragmenter" object (SI unit in the name where dimensional)
  std::variant<double FragmenterSettings::*, int FragmenterSettings::*, bool FragmenterSettings::*> member;
  /// Numbers: read with this unit (a string with a suffix, or a bare number in SI); Dimensionless
  /// fields are read as bare numbers only.
  Dimension dimension = Dimension::Dimensionless;
  /// Unit as documented: an SI unit, "L" (the parent's sieve size) or "" (dimensionless).
  const char* unit = "";
  /// Range of numbers: lo/hi (inclusive unless open); every real must also be finite.
  double lo = -1e308, hi = 1e308;
  bool lo_open = false, hi_open = false;
  const char* range = "";  ///< the range as a message gives it ("must be ...")
  const char* doc = "";
};

/// Every field of FragmenterSettings, in declaration order.
const std::vector<FragmenterField>& fragmenter_fields();

/// The field called `name`, or nullptr.
const FragmenterField* find_fragmenter_field(const std::string& name);

/// A field's value for output: a number, an integer or a flag.
using FragmenterValue = std::variant<double, int, bool>;
FragmenterValue fragmenter_value(const FragmenterSettings& s, const FragmenterField& f);

/// True if `v` is in the field's range (false for NaN and, for reals, for infinities).
bool in_range(const FragmenterField& f, double v);

/// Checks every field's range; throws InputError "<where>: <prefix><name>: must be ...".
/// Called by fragment() at its entry (where "fragmenter", no prefix), by the simulation at its
/// entry and by the TOML readers (where the file, prefix "fragmenter.").
void validate_settings(const FragmenterSettings& s, const std::string& where, const std::string& prefix = "");

}  // namespace breaksim::fragmenter
