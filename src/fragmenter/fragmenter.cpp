// The fragmenter's entry (fragment()), the shape calibration and the sieve analysis. fragment()
// runs its seams in order, each in its own file behind src/fragmenter/internal/:
//   set-up (setup.cpp) -> plane cuts (caps.cpp) -> plan of the rest (plan.cpp) -> coarse level
//   -> fine level (levels.cpp, over tessellation.cpp) -> fragments and fines (output.cpp).
#include "fragmenter/fragmenter.hpp"

#include <algorithm>
#include <cmath>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <optional>

#include "core/error.hpp"
#include "core/random.hpp"
#include "fragmenter/internal/caps.hpp"
#include "fragmenter/internal/levels.hpp"
#include "fragmenter/internal/output.hpp"
#include "fragmenter/internal/plan.hpp"
#include "fragmenter/internal/region.hpp"
#include "fragmenter/internal/setup.hpp"
#include "fragmenter/internal/tessellation.hpp"

namespace breaksim::fragmenter {
using namespace detail;  // the seams of fragment() (internal/*.hpp)
namespace {

std::vector<double> psd_sieves(double L, double d_min) {
  std::vector<double> s = sqrt2_sieve_series(L, d_min);
  if (s.back() > d_min * (1 + 1e-9)) s.push_back(d_min);
  return s;
}

// Every check of the request and the settings, before Voro++ is reached (the parent's own
// checks follow in set_up).
void check_request(const FragmentRequest& rq, const FragmenterSettings& st) {
  if (!(rq.density > 0) || !std::isfinite(rq.density)) throw InputError("fragmenter: density must be positive");
  validate_settings(st, "fragmenter");
}

FragmentResult fragment_with(const FragmentRequest& rq, const FragmenterSettings& st, const ShapeFactors& kf) {
  check_request(rq, st);
  // ---- set-up: the unit parent, the impact, the plan's share of the target ----
  const FragmentSetup s = set_up(rq, st);
  const UnitParent& u = s.u;
  FragmentResult out;
  out.parent_volume = s.parent_volume;
  out.parent_mass = s.parent_mass;
  out.parent_size = u.scale;
  Rng rng(rq.seed);
  const FitOptions coarse_fit{st.coarse_newton_iterations, st.volume_tolerance, st.volume_abs_tolerance * u.volume,
                              st.step_face_limit, st.own_cell_margin};
  const FitOptions fine_fit{st.fine_newton_iterations, st.volume_tolerance, st.volume_abs_tolerance * u.volume,
                            st.step_face_limit, st.own_cell_margin};
  std::vector<OutCell> cells;
  long long computed = 0;
  int empty = 0;

  // ---- plane cuts: the largest planned pieces, from the side away from the impact ----
  const CapCuts caps = cut_caps(s, kf, st, rng);
  const int n_caps = static_cast<int>(caps.pieces.size());
  for (int j = 0; j < n_caps; ++j) {
    // A plane cut has no seed; its centroid stands for it (FragmentResult::seeds).
    cells.push_back(
        {&caps.pieces[j], mass_properties(caps.pieces[j].poly).centroid, caps.plan[j].volume, false, caps.plan[j].size});
  }
  Region region = caps.rest;
  Vec3 region_inside = caps.rest_inside;

  // ---- the rest of the mass axis, after the plane cuts, planned for the power cells ----
  const std::vector<PlannedFragment> plan = plan_pieces(s.quantiles, s.q_end, u.volume, kf, std::max(1, s.max_fragments - n_caps),
                                                        rng, st.uniform_in_piece, caps.q_taken);
  const int nF = static_cast<int>(plan.size());

  // ---- coarse level: the largest planned fragments and one rest cell at the impact ----
  // The largest fragment, when planned near the parent's size and no plane was cut, is seeded as
  // a slab across the parent's shortest axis on the side away from the impact.
  std::optional<Vec3> slab_seed;
  if (n_caps == 0 && st.slab_size < 1 && nF > 0 && plan[0].size >= st.slab_size) {
    const PrincipalFrame f = principal_frame(mass_properties(u.poly).inertia_per_density);
    Vec3 a = f.axes.col(2);
    if (a.dot(s.impact) > 0) a = -a;
    const Vec3 far = surface_point(u, a);
    slab_seed = Vec3(st.slab_depth * far);
  }
  const CoarseLevel coarse = fit_coarse_level(region, region_inside, plan, s.impact, slab_seed, st, coarse_fit, rng);
  out.stats.tessellations += coarse.tessellations;
  computed += coarse.cells_computed;
  if (coarse.rest) {
    for (int j = 0; j < coarse.K; ++j) {
      if (coarse.cells.cells[j].volume > 0) {
        cells.push_back({&coarse.cells.cells[j], coarse.layout.seeds[j], plan[j].volume, false, plan[j].size});
      } else ++empty;
    }
    region = *coarse.rest;
    region_inside = coarse.rest_inside;
  }

  // ---- fine level: the rest cut into the finer fragments and the lumped fines cells ----
  const int first_fine = coarse.rest ? coarse.K : 0;
  std::vector<double> fine;
  for (int j = first_fine; j < nF; ++j) fine.push_back(plan[j].volume);
  for (int i = 0; i < s.lumped_cells; ++i) fine.push_back(s.lumped_cell_volume);
  // A fine level that carries much of the mass (high t10) is fitted like the coarse one: its
  // volume errors no longer average out in the sieve analysis.
  const bool heavy = region.volume > st.fine_fit_mass * u.volume;
  const FineLevel fl = fit_fine_level(region, region_inside, std::move(fine), s.impact, st.impact_refinement,
                                      heavy ? coarse_fit : fine_fit, static_cast<int>(cells.size()), st.max_cells, rng);
  out.stats.tessellations += fl.tessellations;
  computed += fl.cells_computed;
  const int n_fine_fragments = nF - first_fine;
  for (size_t i = 0; i < fl.layout.seeds.size(); ++i) {
    if (!(fl.cells.cells[i].volume > 0)) {
      ++empty;
      continue;
    }
    const bool fc = static_cast<int>(i) >= n_fine_fragments;
    cells.push_back({&fl.cells.cells[i], fl.layout.seeds[i], fl.layout.target[i], fc, fc ? 0.0 : plan[first_fine + i].size});
  }

  // ---- results in SI: fragments, fines, statistics ----
  out.stats.cells = static_cast<int>(cells.size()) + empty;
  out.stats.empty_cells = empty;
  out.stats.levels = 1 + (coarse.rest ? 1 : 0) + (n_caps > 0 ? 1 : 0);
  out.stats.plane_cuts = n_caps;
  out.stats.tessellation_equivalents = static_cast<double>(computed) / std::max(1, out.stats.cells);
  write_cells(cells, u, rq.target, OutputSpec{rq.density, st.d_min, s.lumped_cells, s.fines_percent, st.fines_classes}, out);
  return out;
}

// The reference distribution of the calibration, in relative sizes: a drop-test progeny at
// t10 = 3 % (the Tavares model for copper ore at P0 = 50 %, Table 1), mass % passing s / L.
SizeDistribution reference_target(double L) {
  const std::vector<double> rel = {1.0 / 75, 1.0 / 50, 1.0 / 25, 0.1, 0.25, 0.5, 1.0 / 1.5, 1.0 / 1.2, 1.0};
  const std::vector<double> pass = {0.82, 0.99, 1.57, 3.06, 7.25, 21.8, 31.8, 59.9, 100.0};
  std::vector<double> x;
  for (double r : rel) x.push_back(r * L);
  return SizeDistribution(x, pass);
}

std::string shape_key(const ConvexPolyhedron& parent, const FragmenterSettings& st) {
  FragmenterSettings s = st;
  const UnitParent u = normalise(parent);
  s.d_min = st.d_min / u.scale;  // only d_min / L matters
  std::string key;
  auto put = [&key](const void* p, size_t n) { key.append(static_cast<const char*>(p), n); };
  for (const Vec3& v : u.poly.vertices) put(v.data(), 3 * sizeof(double));
  for (const auto& f : u.poly.faces) {
    const int m = static_cast<int>(f.size());
    put(&m, sizeof m);
    put(f.data(), f.size() * sizeof(int));
  }
  const double fields[] = {s.d_min,           s.impact_refinement, s.shape_factor, s.volume_tolerance, s.volume_abs_tolerance,
                           s.step_face_limit, s.own_cell_margin,   s.slab_size,    s.slab_depth};
  const int ints[] = {s.max_cells,   s.coarse_cells,  s.coarse_newton_iterations, s.coarse_size_rounds, s.fine_newton_iterations,
                      s.fines_cells, s.fines_classes, s.calibration_seeds,        s.calibration_rounds};
  put(fields, sizeof fields);
  put(ints, sizeof ints);
  return key;
}

std::shared_ptr<const ShapeFactors> calibrate(const ConvexPolyhedron& parent, const FragmenterSettings& st) {
  FragmenterSettings s = st;
  s.learn_shape = false;
  const double L = sieve_size(parent);
  const SizeDistribution ref = reference_target(L);
  auto table = std::make_shared<ShapeFactors>();
  const int bins = std::max(1, static_cast<int>(std::ceil(-std::log2(st.d_min / L) / table->step)) + 1);
  table->k.assign(bins, st.shape_factor);
  for (int round = 0; round < st.calibration_rounds; ++round) {
    std::vector<double> sum(bins, 0.0), wsum(bins, 0.0);
    for (int seed = 1; seed <= st.calibration_seeds; ++seed) {
      FragmentRequest rq{parent, 1.0, ref, std::nullopt, static_cast<std::uint64_t>(seed)};
      const FragmentResult r = fragment_with(rq, s, *table);
      for (const Fragment& f : r.fragments) {
        if (!(f.planned_size > 0) || f.sieve_size >= L) continue;  // sizes clamped at L say nothing
        const double b = -std::log2(f.planned_size / L) / table->step;
        const int i = std::clamp(static_cast<int>(std::lround(b)), 0, bins - 1);
        sum[i] += f.volume * std::log(f.sieve_size / f.planned_size);
        wsum[i] += f.volume;
      }
    }
    // A cell that came out larger than planned (log ratio > 0) had more volume than a cell of
    // the planned size needs: the factor drops by exp(-3 ratio). Bins without cells keep theirs.
    for (int i = 0; i < bins; ++i) {
      if (wsum[i] > 0) table->k[i] *= std::exp(-3.0 * sum[i] / wsum[i]);
    }
  }
  return table;
}

}  // namespace

FragmentResult fragment(const FragmentRequest& rq, const FragmenterSettings& st) {
  if (st.learn_shape) {
    check_request(rq, st);  // before a calibration runs on these settings
    return fragment_with(rq, st, *learned_shape_factors(rq.parent, st));
  }
  ShapeFactors c;
  c.k = {st.shape_factor};
  return fragment_with(rq, st, c);
}

std::shared_ptr<const ShapeFactors> learned_shape_factors(const ConvexPolyhedron& parent, const FragmenterSettings& st) {
  static std::mutex mu;
  static std::map<std::string, std::shared_future<std::shared_ptr<const ShapeFactors>>> cache;
  const std::string key = shape_key(parent, st);
  std::promise<std::shared_ptr<const ShapeFactors>> mine;
  std::shared_future<std::shared_ptr<const ShapeFactors>> fut;
  bool compute = false;
  {
    std::lock_guard<std::mutex> lock(mu);
    auto it = cache.find(key);
    if (it == cache.end()) {
      fut = mine.get_future().share();
      cache.emplace(key, fut);
      compute = true;
    } else {
      fut = it->second;
    }
  }
  if (compute) {
    try {
      mine.set_value(calibrate(parent, st));
    } catch (...) {
      {
        std::lock_guard<std::mutex> lock(mu);
        cache.erase(key);
      }
      mine.set_exception(std::current_exception());
    }
  }
  return fut.get();
}

std::vector<ConvexPolyhedron> voronoi_cells(const ConvexPolyhedron& parent, const std::vector<Vec3>& seeds) {
  const UnitParent u = normalise(parent);
  std::vector<Vec3> s;
  s.reserve(seeds.size());
  for (const Vec3& x : seeds) s.push_back((x - u.centre) / u.scale);
  check_seeds(u.region, s);
  Tessellator tess(u.region);
  const Tessellation t = tess.run(s, nullptr, true);
  std::vector<ConvexPolyhedron> out(seeds.size());
  for (size_t i = 0; i < seeds.size(); ++i) {
    if (!(t.cells[i].volume > 0)) continue;
    out[i] = t.cells[i].poly;
    for (Vec3& v : out[i].vertices) v = u.centre + u.scale * v;
    if (mass_properties(out[i]).volume < 0) {
      for (auto& f : out[i].faces) std::reverse(f.begin(), f.end());
    }
  }
  return out;
}

std::vector<double> fine_sieves(double L, double d_min) {
  std::vector<double> s;
  for (int k = 0;; ++k) {
    const double x = L * std::pow(2.0, -k / 8.0);
    if (x < d_min * (1 + 1e-9)) break;
    s.push_back(x);
  }
  for (double n : {1.2, 1.5, 2.0, 4.0, 10.0}) {
    if (L / n > d_min) s.push_back(L / n);
  }
  s.push_back(d_min);
  std::sort(s.begin(), s.end(), std::greater<double>());
  s.erase(std::unique(s.begin(), s.end(), [](double a, double b) { return std::abs(a - b) <= 1e-12 * a; }), s.end());
  return s;
}

PsdComparison compare_psd(const FragmentResult& r, const SizeDistribution& target, double d_min,
                          const std::vector<double>& sieves) {
  PsdComparison c;
  const double L = r.parent_size;
  c.sieves = sieves;
  std::vector<double> sz, ms, fsz, fms;
  for (const Fragment& f : r.fragments) {
    sz.push_back(f.sieve_size);
    ms.push_back(f.mass);
    fsz.push_back(f.sieve_size);
    fms.push_back(f.mass);
  }
  sz.insert(sz.end(), r.fines.sizes.begin(), r.fines.sizes.end());
  ms.insert(ms.end(), r.fines.masses.begin(), r.fines.masses.end());
  c.passing = passing_of(c.sieves, sz, ms);
  c.resolved_passing = passing_of(c.sieves, fsz, fms);
  const double Pd = target.passing(d_min);
  for (size_t k = 0; k < c.sieves.size(); ++k) {
    const double p = target.passing(c.sieves[k]);
    c.target.push_back(p);
    c.resolved_target.push_back(c.sieves[k] < d_min ? 0.0 : 100.0 * std::max(0.0, p - Pd) / (100.0 - Pd));
    c.max_error = std::max(c.max_error, std::abs(c.passing[k] - p));
    c.max_resolved_error = std::max(c.max_resolved_error, std::abs(c.resolved_passing[k] - c.resolved_target[k]));
  }
  c.t10_target = target.passing(0.1 * L);
  c.t10 = passing_of({0.1 * L}, sz, ms)[0];
  return c;
}

PsdComparison compare_psd(const FragmentResult& r, const SizeDistribution& target, double d_min) {
  return compare_psd(r, target, d_min, psd_sieves(r.parent_size, d_min));
}

}  // namespace breaksim::fragmenter
