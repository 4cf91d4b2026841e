#include "fragmenter/settings.hpp"

#include <climits>
#include <cmath>

#include "core/error.hpp"
#include "fragmenter/internal/region.hpp"

namespace breaksim::fragmenter {

// A member added to FragmenterSettings needs its row below (tests/fragmenter/test_settings.cpp
// checks that the rows cover the members): this size (x86-64, libstdc++) fails the build until
// the row is there and the size updated.
#if defined(__x86_64__) && defined(__GLIBCXX__)
static_assert(sizeof(FragmenterSettings) == 152, "FragmenterSettings changed: add its row to fragmenter_fields()");
#endif

namespace {

using S = FragmenterSettings;

std::vector<FragmenterField> make_fields() {
  using D = Dimension;
  constexpr double inf = 1e308;
  std::vector<FragmenterField> f;
  auto real = [&](const char* name, const char* json, double S::*m, D d, const char* unit, double lo, bool lo_open, double hi,
                  bool hi_open, const char* range, const char* doc) {
    FragmenterField x{name, json, m};
    x.dimension = d;
    x.unit = unit;
    x.lo = lo;
    x.hi = hi;
    x.lo_open = lo_open;
    x.hi_open = hi_open;
    x.range = range;
    x.doc = doc;
    f.push_back(x);
  };
  auto integer = [&](const char* name, int S::*m, double lo, double hi, const char* range, const char* doc) {
    FragmenterField x{name, name, m};
    x.lo = lo;
    x.hi = hi;
    x.range = range;
    x.doc = doc;
    f.push_back(x);
  };
  auto flag = [&](const char* name, bool S::*m, const char* doc) {
    FragmenterField x{name, name, m};
    x.doc = doc;
    f.push_back(x);
  };
  static const std::string max_cells_range = "must be in [2, " + std::to_string(detail::kMaxCellsHard) + "]";
  real("d_min", "d_min_m", &S::d_min, D::Length, "m", 0, true, inf, false, "must be positive",
       "smallest fragment kept as a body; smaller cells go to the fines record");
  real("impact_refinement", "impact_refinement", &S::impact_refinement, D::Dimensionless, "", 0, false, inf, false,
       "must be >= 0", "refinement of fragment sizes toward the impact point; 0 = none");
  integer("max_cells", &S::max_cells, 2, detail::kMaxCellsHard, max_cells_range.c_str(),
          "largest number of cells one parent is cut into");
  real("shape_factor", "shape_factor", &S::shape_factor, D::Dimensionless, "", 0.01, true, 10, true, "must be in (0.01, 10)",
       "cell volume over sieve size cubed, turning a planned size into a planned volume");
  flag("uniform_in_piece", &S::uniform_in_piece,
       "plan: a piece's size is taken at a uniform point of it, independently of its length");
  integer("cap_pieces", &S::cap_pieces, 0, 100, "must be in [0, 100]",
          "largest planned pieces cut off as plane cuts, away from the impact");
  real("cap_min_size", "cap_min_size", &S::cap_min_size, D::Dimensionless, "L", 0, false, inf, false, "must be >= 0",
       "only pieces planned at least this size (parent sizes) are plane cuts");
  integer("cap_angle_steps", &S::cap_angle_steps, 0, 30, "must be in [0, 30]",
          "bisection steps on a plane cut's direction for its planned size");
  integer("coarse_cells", &S::coarse_cells, 0, INT_MAX, "must be >= 0",
          "largest planned fragments fitted in the first (coarse) level; 0 = one level");
  integer("coarse_newton_iterations", &S::coarse_newton_iterations, 0, 100, "must be in [0, 100]",
          "Newton iterations of the coarse level's weight fit");
  integer("coarse_size_rounds", &S::coarse_size_rounds, 0, 10, "must be in [0, 10]",
          "size-correction rounds of the coarse level");
  flag("learn_shape", &S::learn_shape, "learn the shape factor per relative size for the parent's shape (cached)");
  integer("calibration_seeds", &S::calibration_seeds, 1, 1000, "must be in [1, 1000]",
          "parents cut per calibration round when a shape is learned");
  integer("calibration_rounds", &S::calibration_rounds, 1, 10, "must be in [1, 10]",
          "calibration rounds when a shape is learned");
  real("slab_size", "slab_size", &S::slab_size, D::Dimensionless, "L", 0, true, inf, false, "must be > 0",
       "a largest planned fragment at least this size (parent sizes) is seeded as a slab; >= 1 = off");
  real("slab_depth", "slab_depth", &S::slab_depth, D::Dimensionless, "", 0, true, 1, true, "must be in (0, 1)",
       "the slab seed's depth along the shortest axis, fraction of the centroid-to-surface distance");
  integer("fine_newton_iterations", &S::fine_newton_iterations, 0, 100, "must be in [0, 100]",
          "Newton iterations of the last (fine) level's weight fit");
  real("fine_fit_mass", "fine_fit_mass", &S::fine_fit_mass, D::Dimensionless, "", 0, false, 1, false, "must be in [0, 1]",
       "a fine level holding more than this fraction of the parent is fitted like the coarse one");
  real("volume_tolerance", "volume_tolerance", &S::volume_tolerance, D::Dimensionless, "", 0, true, 1, true, "must be in (0, 1)",
       "relative tolerance on each cell's volume in the weight fit");
  real("volume_abs_tolerance", "volume_abs_tolerance", &S::volume_abs_tolerance, D::Dimensionless, "", 0, true, 1, true,
       "must be in (0, 1)", "absolute volume tolerance of the fit, fraction of the parent's volume");
  real("step_face_limit", "step_face_limit", &S::step_face_limit, D::Dimensionless, "", 0, false, inf, false, "must be >= 0",
       "a Newton step moves no face by more than this many equivalent radii of a cell; 0 = off");
  real("own_cell_margin", "own_cell_margin", &S::own_cell_margin, D::Dimensionless, "", 0, false, 1, true, "must be in [0, 1)",
       "initial weights keep every seed inside its own power cell with this margin; 0 = off");
  integer("fines_cells", &S::fines_cells, 1, 1000, "must be in [1, 1000]", "cells the lumped fines region is cut into");
  integer("fines_classes", &S::fines_classes, 1, 1000, "must be in [1, 1000]",
          "equal-mass entries the lumped fines mass is recorded as");
  return f;
}

}  // namespace

const std::vector<FragmenterField>& fragmenter_fields() {
  static const std::vector<FragmenterField> fields = make_fields();
  return fields;
}

const FragmenterField* find_fragmenter_field(const std::string& name) {
  for (const FragmenterField& f : fragmenter_fields())
    if (name == f.name) return &f;
  return nullptr;
}

FragmenterValue fragmenter_value(const FragmenterSettings& s, const FragmenterField& f) {
  return std::visit([&](auto m) { return FragmenterValue(s.*m); }, f.member);
}

bool in_range(const FragmenterField& f, double v) {
  const bool above = f.lo_open ? v > f.lo : v >= f.lo;
  const bool below = f.hi_open ? v < f.hi : v <= f.hi;
  return above && below;  // false for NaN
}

void validate_settings(const FragmenterSettings& s, const std::string& where, const std::string& prefix) {
  auto bad = [&](const FragmenterField& f, const std::string& what) {
    throw InputError(where + ": " + prefix + f.name + ": " + what);
  };
  for (const FragmenterField& f : fragmenter_fields()) {
    if (const auto* m = std::get_if<double FragmenterSettings::*>(&f.member)) {
      if (!std::isfinite(s.**m)) bad(f, "must be finite");
      if (!in_range(f, s.**m)) bad(f, f.range);
    } else if (const auto* im = std::get_if<int FragmenterSettings::*>(&f.member)) {
      if (!in_range(f, s.**im)) bad(f, f.range);
    }
  }
}

}  // namespace breaksim::fragmenter
