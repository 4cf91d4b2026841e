// The seams of fragment() tested directly (src/fragmenter/internal/{setup,plan,caps,levels,output}.hpp):
// the set-up's share of the target, the plan's walk, the plane cuts (exact volumes, planned
// sizes), the coarse and fine levels (their cells fill their region), and the output's fines
// accounting; each deterministic for its seed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "core/error.hpp"
#include "core/random.hpp"
#include "fragmenter/fragmenter.hpp"
#include "fragmenter/internal/caps.hpp"
#include "fragmenter/internal/levels.hpp"
#include "fragmenter/internal/output.hpp"
#include "fragmenter/internal/plan.hpp"
#include "fragmenter/internal/setup.hpp"
#include "model/tavares.hpp"
#include "scene/materials.hpp"
#include "scene/mesh.hpp"

namespace breaksim::fragmenter::detail {
namespace {

constexpr double kL = 5.47e-3;     // the paper's size class (m)
constexpr double kDmin = 0.25e-3;  // (m)

const model::Material& copper() {
  static const model::Material m = scene::load_material("copper_ore");
  return m;
}

FragmentRequest request(double t10, std::uint64_t seed) {
  return FragmentRequest{scaled_to_sieve_size(scene::load_shape("ore").shape, kL), copper().density,
                         model::progeny_distribution(copper(), kL, t10), std::nullopt, seed};
}

FragmenterSettings settings() {
  FragmenterSettings st;
  st.d_min = kDmin;
  return st;
}

ShapeFactors constant_factor(double k) {
  ShapeFactors f;
  f.k = {k};
  return f;
}

double sum_of(const std::vector<PlannedFragment>& p) {
  double s = 0.0;
  for (const PlannedFragment& x : p) s += x.volume;
  return s;
}

// Largest signed distance of x outside the planes of r (<= 0: inside).
double outside(const Region& r, const Vec3& x) {
  double e = -1e300;
  for (const Plane& pl : r.planes) e = std::max(e, pl.n.dot(x) - pl.d);
  return e;
}

TEST(Setup, UnitParentImpactAndThePlansShareOfTheTarget) {
  const FragmentRequest rq = request(20.0, 1);
  const FragmenterSettings st = settings();
  const FragmentSetup s = set_up(rq, st);
  EXPECT_DOUBLE_EQ(s.u.scale, sieve_size(rq.parent));
  EXPECT_NEAR(s.u.volume * std::pow(s.u.scale, 3), s.parent_volume, 1e-12 * s.parent_volume);
  EXPECT_DOUBLE_EQ(s.parent_mass, rq.density * s.parent_volume);
  EXPECT_NEAR(sieve_size(s.u.poly), 1.0, 1e-12);
  EXPECT_LT(mass_properties(s.u.poly).centroid.norm(), 1e-12);
  // The default impact lies on the parent's surface (on one face plane, inside all others).
  EXPECT_NEAR(outside(s.u.region, s.impact), 0.0, 1e-12);
  // The fines share: Pf % of the parent in fines_cells equal cells; the plan takes the rest.
  const double Pf = rq.target.passing(kDmin);
  ASSERT_GT(Pf, 1e-3);
  EXPECT_EQ(s.fines_percent, Pf);
  EXPECT_EQ(s.lumped_cells, st.fines_cells);
  EXPECT_NEAR(s.lumped_cells * s.lumped_cell_volume, Pf / 100.0 * s.u.volume, 1e-15);
  EXPECT_EQ(s.q_end, 1.0 - Pf / 100.0);
  EXPECT_EQ(s.max_fragments, st.max_cells - st.fines_cells);
  EXPECT_EQ(s.quantiles.x(0.0), 1.0);
  // A given impact point is taken to unit coordinates; one outside the parent is refused.
  FragmentRequest at_vertex = rq;
  at_vertex.impact_point = rq.parent.vertices[0];
  const FragmentSetup sv = set_up(at_vertex, st);
  EXPECT_LT((sv.impact - (rq.parent.vertices[0] - sv.u.centre) / sv.u.scale).norm(), 1e-15);
  at_vertex.impact_point = rq.parent.vertices[0] * 2.0;
  EXPECT_THROW(set_up(at_vertex, st), InputError);
  FragmenterSettings big = st;
  big.d_min = kL;
  EXPECT_THROW(set_up(rq, big), InputError);
}

TEST(Plan, PiecesFillTheirStretchOfTheMassAxis) {
  const FragmentSetup s = set_up(request(10.0, 1), settings());
  const ShapeFactors kf = constant_factor(0.4);
  for (double q_start : {0.0, 0.3}) {
    Rng rng(5);
    const std::vector<PlannedFragment> p = plan_pieces(s.quantiles, s.q_end, s.u.volume, kf, 4000, rng, true, q_start);
    ASSERT_GT(p.size(), 20u);
    EXPECT_NEAR(sum_of(p), (s.q_end - q_start) * s.u.volume, 1e-9 * s.u.volume) << q_start;
    for (const PlannedFragment& x : p) {
      EXPECT_GT(x.volume, 0.0);
      EXPECT_LE(x.size, 1.0);
      EXPECT_GE(x.size, kDmin / kL * (1 - 1e-9));  // sizes above d_min: the fines are not planned
    }
    Rng again(5);
    const std::vector<PlannedFragment> q = plan_pieces(s.quantiles, s.q_end, s.u.volume, kf, 4000, again, true, q_start);
    ASSERT_EQ(p.size(), q.size());
    for (size_t i = 0; i < p.size(); ++i) EXPECT_EQ(p[i].volume, q[i].volume);
  }
  // At most max_fragments pieces, the last taking what is left.
  Rng rng(5);
  const std::vector<PlannedFragment> three = plan_pieces(s.quantiles, s.q_end, s.u.volume, kf, 3, rng, true, 0.0);
  ASSERT_EQ(three.size(), 3u);
  EXPECT_NEAR(sum_of(three), s.q_end * s.u.volume, 1e-12 * s.u.volume);
}

TEST(Caps, ExactVolumesPlannedSizesAndAPartition) {
  const FragmenterSettings st = settings();
  const ShapeFactors kf = constant_factor(st.shape_factor);
  int cuts = 0;
  std::vector<double> size_errors;  // |log(size as cut / planned size)|
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const FragmentSetup s = set_up(request(3.0, seed), st);  // low energy: large pieces, cut by planes
    Rng rng(seed);
    const CapCuts c = cut_caps(s, kf, st, rng);
    ASSERT_EQ(c.pieces.size(), c.plan.size());
    ASSERT_EQ(c.pieces.size(), c.sizes.size());
    ASSERT_LE(static_cast<int>(c.pieces.size()), st.cap_pieces);
    cuts += static_cast<int>(c.pieces.size());
    double pieces = 0.0;
    for (size_t j = 0; j < c.pieces.size(); ++j) {
      const CellData& p = c.pieces[j];
      EXPECT_EQ(check_convex_polyhedron(p.poly, 1e-9), "") << seed << " " << j;
      EXPECT_EQ(p.volume, mass_properties(p.poly).volume);
      // The plane's offset gives the planned volume exactly (regula falsi to 1e-14 of the region).
      EXPECT_NEAR(p.volume, c.plan[j].volume, 1e-12 * s.u.volume) << seed << " " << j;
      // Its direction gives the planned size (checked over all pieces below).
      EXPECT_EQ(c.sizes[j], std::min(sieve_size(p.poly), 1.0));
      if (j > 0) {
        EXPECT_LE(c.plan[j].size, c.plan[j - 1].size);  // consecutive extents of the mass axis
      }
      size_errors.push_back(std::abs(std::log(c.sizes[j] / c.plan[j].size)));
      if (j == 0) {
        EXPECT_LT(size_errors.back(), 0.005) << seed;  // the largest piece: a slab, sized to 0.5 %
      }
      pieces += p.volume;
    }
    // Pieces and rest partition the parent; the rest's centroid is inside the rest.
    EXPECT_NEAR(pieces + c.rest.volume, s.u.volume, 1e-12 * s.u.volume) << seed;
    EXPECT_NEAR(c.q_taken * s.u.volume, sum_of(c.plan), 1e-12 * s.u.volume);
    if (!c.pieces.empty()) {
      EXPECT_LT(outside(c.rest, c.rest_inside), 0.0);
    }
    // The same seed cuts the same pieces.
    Rng again(seed);
    const CapCuts d = cut_caps(s, kf, st, again);
    ASSERT_EQ(c.pieces.size(), d.pieces.size());
    for (size_t j = 0; j < c.pieces.size(); ++j) EXPECT_EQ(c.pieces[j].volume, d.pieces[j].volume);
  }
  // Planned sizes as the bisection on the angle (cap_angle_steps = 6, the size taken as monotone
  // in the angle) gives them, measured on these 36 pieces: median 0.6 %, 28 within 2 %, the
  // worst 11.6 % (the 4th cut of seed 4; the cause, a size not monotone in the angle or a planned
  // size out of the cuts' reach, is not analysed). Bounds with a margin:
  EXPECT_EQ(cuts, 6 * st.cap_pieces);  // at t10 = 3 % every parent takes all of its plane cuts
  std::sort(size_errors.begin(), size_errors.end());
  EXPECT_LT(size_errors[size_errors.size() / 2], 0.01);
  EXPECT_LT(size_errors[size_errors.size() * 3 / 4 - 1], 0.02);
  EXPECT_LT(size_errors.back(), std::log(1.125));
  // No plane cuts asked: the rest is the parent.
  FragmenterSettings none = st;
  none.cap_pieces = 0;
  const FragmentSetup s = set_up(request(3.0, 1), none);
  Rng rng(1);
  const CapCuts c = cut_caps(s, kf, none, rng);
  EXPECT_TRUE(c.pieces.empty());
  EXPECT_EQ(c.rest.volume, s.u.volume);
  EXPECT_EQ(c.q_taken, 0.0);
}

FitOptions fit_options(const FragmenterSettings& st, int newton, double V0) {
  return FitOptions{newton, st.volume_tolerance, st.volume_abs_tolerance * V0, st.step_face_limit, st.own_cell_margin};
}

TEST(Levels, CoarseLevelCellsFillTheRegionAtTheirPlannedVolumes) {
  const FragmenterSettings st = settings();
  const FragmentSetup s = set_up(request(20.0, 3), st);
  Rng rng(3);
  const std::vector<PlannedFragment> plan =
      plan_pieces(s.quantiles, s.q_end, s.u.volume, constant_factor(st.shape_factor), s.max_fragments, rng, true, 0.0);
  ASSERT_GT(static_cast<int>(plan.size()), 2 * st.coarse_cells);
  const FitOptions fit = fit_options(st, st.coarse_newton_iterations, s.u.volume);
  const CoarseLevel c = fit_coarse_level(s.u.region, Vec3::Zero(), plan, s.impact, std::nullopt, st, fit, rng);
  ASSERT_EQ(c.K, st.coarse_cells);
  ASSERT_EQ(static_cast<int>(c.cells.cells.size()), c.K + 1);
  ASSERT_TRUE(c.rest.has_value());
  EXPECT_EQ(c.cells.empty, 0);
  EXPECT_GE(c.tessellations, 1);
  EXPECT_GE(c.cells_computed, c.K + 1);
  double sum = 0.0;
  for (int j = 0; j <= c.K; ++j) {
    const double v = c.cells.cells[j].volume;
    sum += v;
    // Every cell within the fit's tolerance of its target (the rest's target: what the coarse leave).
    EXPECT_LE(std::abs(v - c.layout.target[j]), fit.rel_tol * c.layout.target[j] + fit.abs_tol) << j;
    if (j < c.K) {
      EXPECT_EQ(c.layout.target[j], plan[j].volume);
    }
    EXPECT_LT(outside(s.u.region, c.layout.seeds[j]), 0.0);
  }
  EXPECT_NEAR(c.layout.target[c.K],
              s.u.volume - std::accumulate(plan.begin(), plan.begin() + c.K, 0.0,
                                           [](double a, const PlannedFragment& p) { return a + p.volume; }),
              1e-12);
  EXPECT_NEAR(sum, s.u.volume, 1e-10 * s.u.volume);  // the cells tile the region
  EXPECT_NEAR(c.rest->volume, c.cells.cells[c.K].volume, 1e-10 * s.u.volume);
  EXPECT_LT(outside(*c.rest, c.rest_inside), 0.0);
  // Too few fragments for two levels: none.
  const std::vector<PlannedFragment> few(plan.begin(), plan.begin() + st.coarse_cells);
  Rng r2(3);
  const CoarseLevel none = fit_coarse_level(s.u.region, Vec3::Zero(), few, s.impact, std::nullopt, st, fit, r2);
  EXPECT_LE(none.K, 0);
  EXPECT_FALSE(none.rest.has_value());
  EXPECT_EQ(none.tessellations, 0);
}

TEST(Levels, FineLevelScalesItsTargetsToFillTheRegion) {
  const FragmenterSettings st = settings();
  const FragmentSetup s = set_up(request(20.0, 4), st);
  std::vector<double> targets;
  for (int i = 0; i < 60; ++i) targets.push_back(0.002 * (1 + i % 7));  // not the region's volume: scaled
  const FitOptions fit = fit_options(st, 4, s.u.volume);
  Rng rng(4);
  const FineLevel f = fit_fine_level(s.u.region, Vec3::Zero(), targets, s.impact, 1.0, fit, 0, 4000, rng);
  ASSERT_EQ(f.layout.target.size(), targets.size());
  ASSERT_EQ(f.cells.cells.size(), targets.size());
  const double scaled = std::accumulate(f.layout.target.begin(), f.layout.target.end(), 0.0);
  EXPECT_NEAR(scaled, s.u.volume, 1e-12 * s.u.volume);
  const double factor = s.u.volume / std::accumulate(targets.begin(), targets.end(), 0.0);
  for (size_t i = 0; i < targets.size(); ++i) EXPECT_EQ(f.layout.target[i], targets[i] * factor);
  double sum = 0.0;
  for (const CellData& c : f.cells.cells) sum += c.volume;
  EXPECT_NEAR(sum, s.u.volume, 1e-10 * s.u.volume);
  EXPECT_EQ(f.cells.empty, 0);
  // Deterministic; the cell bound counts the cells already cut.
  Rng again(4);
  const FineLevel g = fit_fine_level(s.u.region, Vec3::Zero(), targets, s.impact, 1.0, fit, 0, 4000, again);
  for (size_t i = 0; i < targets.size(); ++i) EXPECT_EQ(f.cells.cells[i].volume, g.cells.cells[i].volume);
  Rng r3(4);
  EXPECT_THROW(fit_fine_level(s.u.region, Vec3::Zero(), targets, s.impact, 1.0, fit, 3941, 4000, r3), InputError);
}

TEST(Levels, OwnCellBoundHoldsForEveryPair) {
  // A layout of a plan (weights rho^2 of its planned volumes) in the parent.
  const FragmenterSettings st = settings();
  const FragmentSetup s = set_up(request(20.0, 9), st);
  Rng rng(9);
  const std::vector<PlannedFragment> plan =
      plan_pieces(s.quantiles, s.q_end, s.u.volume, constant_factor(st.shape_factor), 300, rng, true, 0.0);
  std::vector<double> targets;
  for (const PlannedFragment& p : plan) targets.push_back(p.volume);
  Layout L = make_layout(s.u.region, Vec3::Zero(), targets, 0.0, s.impact, 1.0, rng);
  ASSERT_EQ(L.seeds.size(), plan.size());
  for (size_t i = 0; i < L.seeds.size(); ++i) {
    EXPECT_LT(outside(s.u.region, L.seeds[i]), 0.0);
    EXPECT_DOUBLE_EQ(L.w[i], std::pow(equivalent_radius(targets[i]), 2));
  }
  const std::vector<Vec3>& seeds = L.seeds;
  std::vector<double>& w = L.w;
  const std::vector<double> before = w;
  const bool settled = make_seeds_own_cells(seeds, w, 0.8);
  double worst = 0.0;  // largest (w_j - w_i) / (c d_ij^2) over the pairs
  int lowered = 0;
  for (size_t i = 0; i < w.size(); ++i) {
    EXPECT_LE(w[i], before[i]);  // weights only decrease
    lowered += w[i] < before[i];
    for (size_t j = 0; j < w.size(); ++j) {
      if (i != j) worst = std::max(worst, (w[j] - w[i]) / (0.8 * (seeds[i] - seeds[j]).squaredNorm()));
    }
  }
  EXPECT_GT(lowered, 0);  // the plan's weights break the bound somewhere: the test bites
  // The bound holds to rounding, and the relaxation settles. (A pair set to w_i + lim can read
  // back as w_j - w_i > lim by one rounding; until 2026-12-20 rewriting that same value counted
  // as a change, so every sweep "changed" something and the function ran all 50 sweeps and
  // reported "not settled".)
  EXPECT_LE(worst, 1.0 + 1e-9);
  EXPECT_TRUE(settled);
}

TEST(Levels, OwnCellRelaxationIsThePlainDoubleLoop) {
  // The relaxation checks again only the pairs that can bind: its weights are bitwise those of
  // the plain loop over every pair in x order, sweep after sweep (here until a sweep leaves
  // every weight as it was, or 50 sweeps), on the layouts of three plans.
  auto plain = [](const std::vector<Vec3>& s, std::vector<double>& w, double c) {
    const int n = static_cast<int>(s.size());
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return s[a].x() < s[b].x(); });
    for (int sweep = 0; sweep < 50; ++sweep) {
      const std::vector<double> before = w;
      const auto [mn, mx] = std::minmax_element(w.begin(), w.end());
      const double reach = std::sqrt(std::max(0.0, (*mx - *mn) / c));
      for (int a = 0; a < n; ++a) {
        const int i = order[a];
        for (int b = a + 1; b < n && s[order[b]].x() - s[i].x() < reach; ++b) {
          const int j = order[b];
          const double lim = c * (s[i] - s[j]).squaredNorm();
          if (w[j] - w[i] > lim) {
            w[j] = w[i] + lim;
          } else if (w[i] - w[j] > lim) {
            w[i] = w[j] + lim;
          }
        }
      }
      if (w == before) return;
    }
  };
  const FragmenterSettings st = settings();
  for (const auto& [t10, seed] : {std::pair{20.0, 9}, std::pair{40.0, 3}, std::pair{8.0, 5}}) {
    const FragmentSetup s = set_up(request(t10, static_cast<std::uint64_t>(seed)), st);
    Rng rng(static_cast<std::uint64_t>(seed));
    const std::vector<PlannedFragment> plan =
        plan_pieces(s.quantiles, s.q_end, s.u.volume, constant_factor(st.shape_factor), 300, rng, true, 0.0);
    std::vector<double> targets;
    for (const PlannedFragment& p : plan) targets.push_back(p.volume);
    const Layout L = make_layout(s.u.region, Vec3::Zero(), targets, 0.0, s.impact, 1.0, rng);
    std::vector<double> w = L.w, w_plain = L.w;
    EXPECT_TRUE(make_seeds_own_cells(L.seeds, w, 0.8)) << t10;
    plain(L.seeds, w_plain, 0.8);
    EXPECT_NE(w_plain, L.w) << t10;  // the bound binds somewhere: the test bites
    for (size_t i = 0; i < w.size(); ++i) ASSERT_EQ(w[i], w_plain[i]) << "t10 " << t10 << ", seed " << i;
  }
  // A harder case: 300 seeds in a unit cube with weights up to 0.05 (chains of binding pairs,
  // which a sweep propagates a few steps at a time).
  std::mt19937_64 gen(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> seeds(300);
  std::vector<double> w(300);
  for (size_t i = 0; i < seeds.size(); ++i) {
    seeds[i] = Vec3(u(gen), u(gen), u(gen));
    w[i] = 0.05 * u(gen);
  }
  std::vector<double> w_plain = w;
  const std::vector<double> w0 = w;
  EXPECT_TRUE(make_seeds_own_cells(seeds, w, 0.8));
  plain(seeds, w_plain, 0.8);
  EXPECT_NE(w_plain, w0);
  for (size_t i = 0; i < w.size(); ++i) ASSERT_EQ(w[i], w_plain[i]) << "random layout, seed " << i;
}

TEST(Output, SieveSizeOfEveryCellIsTheFullSearchsBox) {
  // principal_box_extents skips the face normals whose boxes cannot beat the best one so far
  // (length along the normal x projected area): on every cell of three fragmentations (distinct
  // principal moments, at most 64 faces: every candidate is searched) its box is bitwise the
  // box of the full search over the principal frame and every face normal and edge.
  auto full = [](const ConvexPolyhedron& p) {
    auto extents = [&](const Mat3& R) {
      Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
      for (const Vec3& v : p.vertices) {
        const Vec3 q = R.transpose() * v;
        lo = lo.cwiseMin(q);
        hi = hi.cwiseMax(q);
      }
      return Vec3(hi - lo);
    };
    Vec3 best = extents(principal_frame(mass_properties(p).inertia_per_density).axes);
    double volume = best.prod();
    for (size_t f = 0; f < p.faces.size(); ++f) {
      Vec3 n;
      double d;
      face_plane(p, f, n, d);
      if (!n.allFinite()) continue;
      const auto& face = p.faces[f];
      for (size_t k = 0; k < face.size(); ++k) {
        Vec3 e = p.vertices[face[(k + 1) % face.size()]] - p.vertices[face[k]];
        e -= e.dot(n) * n;
        if (!(e.norm() > 0)) continue;
        e.normalize();
        Mat3 R;
        R.col(0) = n;
        R.col(1) = e;
        R.col(2) = n.cross(e);
        const Vec3 x = extents(R);
        if (x.prod() < volume * (1 - 1e-12)) {
          volume = x.prod();
          best = x;
        }
      }
    }
    std::sort(best.data(), best.data() + 3, std::greater<double>());
    return best;
  };
  int checked = 0;
  for (const auto& [t10, seed] : {std::pair{20.0, 9}, std::pair{40.0, 3}, std::pair{8.0, 5}}) {
    const FragmentResult r = fragment(request(t10, static_cast<std::uint64_t>(seed)), settings());
    for (const Fragment& f : r.fragments) {
      const Vec3 I = principal_frame(mass_properties(f.cell).inertia_per_density).moments;
      if (f.cell.faces.size() > 64 || std::abs(I[0] - I[1]) <= 1e-6 * I[2] || std::abs(I[1] - I[2]) <= 1e-6 * I[2]) continue;
      const Vec3 a = principal_box_extents(f.cell), b = full(f.cell);
      for (int k = 0; k < 3; ++k) ASSERT_EQ(a[k], b[k]) << "t10 " << t10 << ", cell " << checked;
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
}

// A cell of the unit cube [lo, hi] (unit coordinates).
CellData box_cell(const Vec3& lo, const Vec3& hi, bool inward = false) {
  CellData c;
  c.poly = make_box(0.5 * (hi - lo));
  for (Vec3& v : c.poly.vertices) v += 0.5 * (hi + lo);
  if (inward) {
    for (auto& f : c.poly.faces) std::reverse(f.begin(), f.end());
  }
  c.volume = (hi - lo).prod();
  return c;
}

TEST(Output, FragmentsAndFinesAccountForTheParentsMass) {
  UnitParent u;
  u.centre = Vec3(1e-3, 2e-3, 3e-3);
  u.scale = 2e-3;
  const double density = 3000.0, d_min = 0.2 * u.scale;
  const SizeDistribution target = model::progeny_distribution(copper(), u.scale, 20.0);
  // Unit cube: a half (fragment), a 0.4 slab given with inward faces (fragment), a tiny cube
  // below d_min (a real fine cell), a cube flagged as the lumped fines region.
  const CellData half = box_cell(Vec3(-0.5, -0.5, -0.5), Vec3(0, 0.5, 0.5));
  const CellData slab = box_cell(Vec3(0, -0.5, -0.5), Vec3(0.4, 0.5, 0.5), true);
  const CellData tiny = box_cell(Vec3(0.45, 0.45, 0.45), Vec3(0.5, 0.5, 0.5));
  const CellData lumped = box_cell(Vec3(0.4, -0.5, -0.5), Vec3(0.5, -0.4, -0.4));
  const std::vector<OutCell> cells = {{&half, Vec3(-0.25, 0, 0), 0.5, false, 0.9},
                                      {&slab, Vec3(0.2, 0, 0), 0.41, false, 0.7},
                                      {&tiny, Vec3(0.475, 0.475, 0.475), 1.25e-4, false, 0.05},
                                      {&lumped, Vec3(0.45, -0.45, -0.45), 1e-3, true, 0.0}};
  for (int lumped_cells : {0, 1}) {
    FragmentResult out;
    out.parent_volume = std::pow(u.scale, 3);
    const int classes = 4;
    write_cells(cells, u, target, OutputSpec{density, d_min, lumped_cells, target.passing(d_min), classes}, out);
    ASSERT_EQ(out.seeds.size(), 4u);
    EXPECT_LT((out.seeds[0] - (u.centre + u.scale * Vec3(-0.25, 0, 0))).norm(), 1e-18);
    ASSERT_EQ(out.fragments.size(), 2u);
    const Fragment& a = out.fragments[0];
    const Fragment& b = out.fragments[1];
    EXPECT_NEAR(a.volume, 0.5 * out.parent_volume, 1e-15 * out.parent_volume);
    EXPECT_NEAR(b.volume, 0.4 * out.parent_volume, 1e-15 * out.parent_volume);  // turned outward
    EXPECT_GT(mass_properties(b.cell).volume, 0.0);
    EXPECT_EQ(a.mass, density * a.volume);
    EXPECT_LT((a.centroid - (u.centre + u.scale * Vec3(-0.25, 0, 0))).norm(), 1e-15);
    EXPECT_DOUBLE_EQ(a.planned_size, 0.9 * u.scale);
    EXPECT_LE(a.sieve_size, u.scale);  // clamped at the parent's size
    // max |V - target| / target over the fragment cells: the slab's 0.4 against 0.41.
    EXPECT_NEAR(out.stats.max_volume_error, 0.01 / 0.41, 1e-12);
    // Fines: the parent less the fragments, exactly.
    EXPECT_EQ(out.fines.volume, out.parent_volume - (a.volume + b.volume));
    EXPECT_EQ(out.fines.mass, density * out.fines.volume);
    const double tiny_volume = 1.25e-4 * out.parent_volume;
    ASSERT_GE(out.fines.sizes.size(), 1u);
    EXPECT_NEAR(out.fines.sizes[0], 0.05 * u.scale, 1e-15);  // the real fine cell, at its size
    EXPECT_NEAR(out.fines.masses[0], density * tiny_volume, 1e-12 * density * tiny_volume);
    EXPECT_EQ(out.fines.lumped_cells, lumped_cells);
    if (lumped_cells == 0) {
      EXPECT_EQ(out.fines.sizes.size(), 1u);  // no lumped region: the rest of the volume is not recorded
      EXPECT_EQ(out.fines.lumped_mass, 0.0);
      continue;
    }
    // The rest of the fines volume as `classes` equal masses at the target's quantiles below d_min.
    ASSERT_EQ(out.fines.sizes.size(), 1u + classes);
    EXPECT_NEAR(out.fines.lumped_mass, density * (out.fines.volume - tiny_volume), 1e-12 * out.fines.mass);
    double recorded = 0.0;
    for (size_t k = 0; k < out.fines.masses.size(); ++k) recorded += out.fines.masses[k];
    EXPECT_NEAR(recorded, out.fines.mass, 1e-12 * out.fines.mass);
    for (int k = 1; k <= classes; ++k) {
      EXPECT_EQ(out.fines.masses[k], out.fines.lumped_mass / classes);
      EXPECT_LT(out.fines.sizes[k], d_min);
      if (k > 1) {
        EXPECT_GT(out.fines.sizes[k], out.fines.sizes[k - 1]);
      }
    }
  }
}

}  // namespace
}  // namespace breaksim::fragmenter::detail
