// Tests of the Voronoi fragmenter: conservation, convexity, tiling, closed-form inertia,
// determinism, scale invariance, accuracy at extreme targets and input validation.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <thread>
#include <algorithm>

#include "core/error.hpp"
#include "fragmenter/fragmenter.hpp"
#include "model/tavares.hpp"
#include "scene/materials.hpp"
#include "scene/mesh.hpp"

namespace breaksim::fragmenter {
namespace {

constexpr double kL = 5.47e-3;  // the paper's size class (m)
constexpr double kDminRatio = 0.25e-3 / 5.47e-3;

const model::Material& copper() {
  static const model::Material m = scene::load_material("copper_ore");
  return m;
}

const ConvexPolyhedron& ore_shape() {
  static const ConvexPolyhedron s = scene::load_shape("ore").shape;
  return s;
}

FragmentRequest request(double L, double t10, std::uint64_t seed) {
  return FragmentRequest{scaled_to_sieve_size(ore_shape(), L), copper().density, model::progeny_distribution(copper(), L, t10),
                         std::nullopt, seed};
}

FragmenterSettings settings(double L) {
  FragmenterSettings st;
  st.d_min = kDminRatio * L;
  return st;
}

bool inside(const ConvexPolyhedron& p, const Vec3& x, double tol) {
  for (size_t f = 0; f < p.faces.size(); ++f) {
    Vec3 n;
    double d;
    face_plane(p, f, n, d);
    if (n.dot(x) - d > tol) return false;
  }
  return true;
}

std::vector<Vec3> points_inside(const ConvexPolyhedron& p, int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Vec3 lo, hi;
  bounds(p, lo, hi);
  std::vector<Vec3> pts;
  while (static_cast<int>(pts.size()) < n) {
    const Vec3 x(lo.x() + (hi.x() - lo.x()) * u(rng), lo.y() + (hi.y() - lo.y()) * u(rng), lo.z() + (hi.z() - lo.z()) * u(rng));
    if (inside(p, x, -1e-9 * kL)) pts.push_back(x);
  }
  return pts;
}

// One run shared by several tests (the paper's median-energy case, t10 = t10(445.3 J/kg)).
const FragmentResult& median_run() {
  static const FragmentResult r = fragment(request(kL, model::t10(copper(), kL, 445.3), 3), settings(kL));
  return r;
}

TEST(Fragmenter, VolumeAndMassAreConserved) {
  const FragmentResult& r = median_run();
  ASSERT_GT(r.fragments.size(), 10u);
  const double V = mass_properties(request(kL, 3, 3).parent).volume;
  EXPECT_NEAR(r.parent_volume, V, 1e-15 * V);
  double sum = 0.0, mass = 0.0;
  for (const Fragment& f : r.fragments) {
    sum += f.volume;
    mass += f.mass;
    EXPECT_DOUBLE_EQ(f.mass, copper().density * f.volume);
  }
  EXPECT_LE(std::abs(sum + r.fines.volume - V), 1e-12 * V);
  EXPECT_LE(std::abs(mass + r.fines.mass - r.parent_mass), 1e-12 * r.parent_mass);
  double fines = 0.0;
  for (double m : r.fines.masses) fines += m;
  EXPECT_NEAR(fines, r.fines.mass, 1e-9 * r.fines.mass);
  EXPECT_GT(r.fines.mass, 0.0);
  EXPECT_EQ(r.fines.sizes.size(), r.fines.masses.size());
  for (double s : r.fines.sizes) EXPECT_LT(s, 0.25e-3);
}

// Volume, centroid and inertia about the centroid (per unit density) of a convex polyhedron,
// computed here independently of core/geometry: a fan of tetrahedra from the first vertex, each
// with its closed-form second moment  int x x^T dV = V/20 (sum v_i v_i^T + s s^T), s = sum v_i.
struct Independent {
  double volume = 0;
  Vec3 centroid = Vec3::Zero();
  Mat3 inertia = Mat3::Zero();
};
Independent independent_properties(const ConvexPolyhedron& p) {
  Independent r;
  const Vec3 o = p.vertices[0];
  Mat3 second = Mat3::Zero();  // int (x - o)(x - o)^T dV
  Vec3 first = Vec3::Zero();   // int (x - o) dV
  for (const auto& f : p.faces) {
    for (size_t k = 1; k + 1 < f.size(); ++k) {
      const Vec3 a = p.vertices[f[0]] - o, b = p.vertices[f[k]] - o, c = p.vertices[f[k + 1]] - o;
      const double v = a.dot(b.cross(c)) / 6.0;  // signed: outward faces, CCW
      const Vec3 s = a + b + c;
      r.volume += v;
      first += v * s / 4.0;
      second += v / 20.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
    }
  }
  const Vec3 d = first / r.volume;  // centroid - o
  r.centroid = o + d;
  const Mat3 cov = second - r.volume * d * d.transpose();  // about the centroid
  r.inertia = cov.trace() * Mat3::Identity() - cov;
  return r;
}

TEST(Fragmenter, IndependentPropertiesOfAUnitCube) {  // the check of the check
  const Independent c = independent_properties(scene::load_shape("cube").shape);
  const double a = std::cbrt(c.volume);  // edge
  EXPECT_NEAR(c.inertia(0, 0), a * a * a * a * a / 6.0, 1e-12 * c.inertia(0, 0));
  EXPECT_NEAR(c.inertia(0, 1), 0.0, 1e-12 * c.inertia(0, 0));
}

TEST(Fragmenter, FragmentsAreConvexWithExactProperties) {
  const FragmentResult& r = median_run();
  for (const Fragment& f : r.fragments) {
    EXPECT_EQ(check_convex_polyhedron(f.cell), "");
    EXPECT_GT(f.volume, 0.0);
    const Independent ip = independent_properties(f.cell);
    EXPECT_NEAR(f.volume, ip.volume, 1e-10 * ip.volume);
    EXPECT_LT((f.centroid - ip.centroid).norm(), 1e-9 * kL);
    EXPECT_TRUE(f.inertia.isApprox(copper().density * ip.inertia, 1e-9));
    EXPECT_DOUBLE_EQ(f.sieve_size, std::min(sieve_size(f.cell), r.parent_size));  // a piece is never coarser
    EXPECT_GE(f.sieve_size, 0.25e-3);
    EXPECT_TRUE(inside(request(kL, 3, 3).parent, f.centroid, 0.0));
  }
}

TEST(Fragmenter, FragmentsDoNotOverlapAndCellsTileTheParent) {
  const FragmentResult& r = median_run();
  const ConvexPolyhedron parent = request(kL, 3, 3).parent;
  const std::vector<Vec3> pts = points_inside(parent, 4000, 11);
  const double tol = 1e-12 * kL;
  int in_none = 0;
  for (const Vec3& x : pts) {
    int n = 0;
    for (const Fragment& f : r.fragments) n += inside(f.cell, x, -tol) ? 1 : 0;
    EXPECT_LE(n, 1);
    in_none += n == 0 ? 1 : 0;
  }
  // Points in no fragment are in the fines (binomial, 5 sigma).
  const double pf = r.fines.volume / r.parent_volume, N = static_cast<double>(pts.size());
  EXPECT_NEAR(in_none, pf * N, 5 * std::sqrt(N * pf * (1 - pf)) + 2);

  // The plain Voronoi cells of the same seeds tile the parent: each point in exactly one cell.
  const std::vector<ConvexPolyhedron> cells = voronoi_cells(parent, r.seeds);
  ASSERT_EQ(cells.size(), r.seeds.size());
  double sum = 0.0;
  for (const ConvexPolyhedron& c : cells) {
    ASSERT_EQ(check_convex_polyhedron(c), "");
    sum += mass_properties(c).volume;
  }
  EXPECT_NEAR(sum, r.parent_volume, 1e-12 * r.parent_volume);
  for (size_t k = 0; k < 1000; ++k) {
    int n = 0;
    for (const ConvexPolyhedron& c : cells) n += inside(c, pts[k], 1e-12 * kL) ? 1 : 0;
    EXPECT_EQ(n, 1);
  }
}

TEST(Fragmenter, CubeCellInertiaMatchesClosedForm) {
  const double a = 0.02;  // cube edge (m)
  const ConvexPolyhedron cube = make_box(Vec3::Constant(a / 2));
  std::vector<Vec3> seeds;
  for (int i = 0; i < 8; ++i) seeds.emplace_back((i & 1 ? 1 : -1) * a / 4, (i & 2 ? 1 : -1) * a / 4, (i & 4 ? 1 : -1) * a / 4);
  const std::vector<ConvexPolyhedron> cells = voronoi_cells(cube, seeds);
  const double h = a / 2, V = h * h * h;
  for (size_t i = 0; i < cells.size(); ++i) {
    const MassProperties mp = mass_properties(cells[i]);
    EXPECT_NEAR(mp.volume, V, 1e-12 * V);
    EXPECT_TRUE(mp.centroid.isApprox(seeds[i], 1e-10));
    const Mat3 I = V * h * h / 6.0 * Mat3::Identity();  // solid cube about its centre, per density
    EXPECT_TRUE(mp.inertia_per_density.isApprox(I, 1e-10)) << mp.inertia_per_density;
    // (no sieve-size check: a cube's inertia is isotropic, so its principal box is not defined)
  }
  // A single seed: the cell is the cube itself.
  const auto one = voronoi_cells(cube, {Vec3(0.001, -0.002, 0.003)});
  EXPECT_NEAR(mass_properties(one[0]).volume, a * a * a, 1e-12 * a * a * a);
}

TEST(Fragmenter, SameSeedGivesIdenticalFragments) {
  const FragmentRequest rq = request(kL, 4.0, 42);
  const FragmentResult a = fragment(rq, settings(kL)), b = fragment(rq, settings(kL));
  ASSERT_EQ(a.fragments.size(), b.fragments.size());
  for (size_t i = 0; i < a.fragments.size(); ++i) {
    ASSERT_EQ(a.fragments[i].cell.vertices.size(), b.fragments[i].cell.vertices.size());
    for (size_t k = 0; k < a.fragments[i].cell.vertices.size(); ++k) {
      EXPECT_EQ(a.fragments[i].cell.vertices[k], b.fragments[i].cell.vertices[k]);
    }
    EXPECT_EQ(a.fragments[i].cell.faces, b.fragments[i].cell.faces);
    EXPECT_EQ(a.fragments[i].volume, b.fragments[i].volume);
  }
  EXPECT_EQ(a.fines.masses, b.fines.masses);
  const FragmentResult c = fragment(request(kL, 4.0, 43), settings(kL));
  EXPECT_FALSE(c.fragments.size() == a.fragments.size() && c.fragments[0].volume == a.fragments[0].volume);
}

TEST(Fragmenter, ParentsFrom10MicronsTo1MetreGiveTheSameRelativeResult) {
  const double sizes[] = {1e-5, kL, 1.0};
  std::vector<FragmentResult> r;
  for (double L : sizes) r.push_back(fragment(request(L, 3.0, 5), settings(L)));
  for (size_t k = 1; k < r.size(); ++k) {
    ASSERT_EQ(r[k].fragments.size(), r[0].fragments.size()) << sizes[k];
    const double s0 = sizes[0], sk = sizes[k];
    for (size_t i = 0; i < r[0].fragments.size(); ++i) {
      EXPECT_NEAR(r[k].fragments[i].volume / (sk * sk * sk), r[0].fragments[i].volume / (s0 * s0 * s0),
                  1e-6 * r[0].fragments[i].volume / (s0 * s0 * s0));
      EXPECT_NEAR(r[k].fragments[i].sieve_size / sk, r[0].fragments[i].sieve_size / s0, 1e-6);
    }
    EXPECT_NEAR(r[k].fines.mass / r[k].parent_mass, r[0].fines.mass / r[0].parent_mass, 1e-6);
    const double Vk = r[k].parent_volume;
    double sum = r[k].fines.volume;
    for (const Fragment& f : r[k].fragments) sum += f.volume;
    EXPECT_LE(std::abs(sum - Vk), 1e-12 * Vk);
  }
}

// Mean over seeds of the passing (fragments + fines) at the given sieves (mass %).
std::vector<double> mean_passing(double t10, int seeds, const std::vector<double>& sieves) {
  std::vector<double> sum(sieves.size(), 0.0);
  for (int s = 1; s <= seeds; ++s) {
    const FragmentRequest rq = request(kL, t10, static_cast<std::uint64_t>(s));
    const FragmentResult r = fragment(rq, settings(kL));
    const PsdComparison c = compare_psd(r, rq.target, 0.25e-3, sieves);
    for (size_t k = 0; k < sieves.size(); ++k) sum[k] += c.passing[k];
  }
  for (double& v : sum) v /= seeds;
  return sum;
}

// The extremes: t10 (the model's own anchor) within 0.5 points on the mean of a few seeds, and
// the mean curve within `tol` points on the fine grid.
void expect_population(double t10, int seeds, double tol) {
  const std::vector<double> sieves = fine_sieves(kL, 0.25e-3);
  const std::vector<double> mean = mean_passing(t10, seeds, sieves);
  const SizeDistribution target = model::progeny_distribution(copper(), kL, t10);
  for (size_t k = 0; k < sieves.size(); ++k) {
    EXPECT_NEAR(mean[k], target.passing(sieves[k]), tol) << "t10 = " << t10 << ", size " << sieves[k] / kL << " L";
  }
  EXPECT_NEAR(mean_passing(t10, seeds, {0.1 * kL})[0], t10, 0.5);
}

// t10 = 1 %: the worst case of the fine-grid study (mean curve 11 points off at L/1.2 over 100
// seeds, see README), so the curve bound here only catches gross failures; t10 holds to 0.5.
TEST(Fragmenter, ExtremeTargetT10OnePercent) { expect_population(1.0, 20, 20.0); }
TEST(Fragmenter, ExtremeTargetT10SixtyPercent) { expect_population(60.0, 2, 6.0); }

// Off the sqrt(2) series: the mean passing at L/1.2 (the model's t1.2) over 40 seeds. The
// first-generation fragmenter, fitted only on the sqrt(2) series, was 9-15 points off there.
TEST(Fragmenter, MeanPassingIsRightOffTheSqrt2Series) {
  const double t10 = model::t10(copper(), kL, 445.3);
  const SizeDistribution target = model::progeny_distribution(copper(), kL, t10);
  const std::vector<double> sieves = {kL / 1.2, kL / 1.5, kL / 4};
  const std::vector<double> mean = mean_passing(t10, 40, sieves);
  EXPECT_NEAR(mean[0], target.passing(kL / 1.2), 5.0);
  EXPECT_NEAR(mean[1], target.passing(kL / 1.5), 5.0);
  EXPECT_NEAR(mean[2], target.passing(kL / 4), 2.0);
}

TEST(Fragmenter, FineGridHasTheAnchorsAndRatioAtMostTwoToTheEighth) {
  const std::vector<double> s = fine_sieves(kL, 0.25e-3);
  ASSERT_GE(s.size(), 36u);
  EXPECT_EQ(s.front(), kL);
  EXPECT_EQ(s.back(), 0.25e-3);
  for (size_t k = 1; k < s.size(); ++k) {
    EXPECT_LT(s[k], s[k - 1]);
    EXPECT_LE(s[k - 1] / s[k], std::pow(2.0, 1.0 / 8.0) * (1 + 1e-12));
  }
  for (double n : {1.2, 1.5, 2.0, 4.0, 10.0}) {
    EXPECT_TRUE(std::any_of(s.begin(), s.end(), [&](double x) { return std::abs(x - kL / n) < 1e-15; })) << n;
  }
}

// The plan (no Voro++): pieces fill the mass above d_min exactly, sizes within (0, L], the same
// generator state gives the same plan, and over 500 plans the planned pieces' mean passing
// follows the target. The bound (15 points) dates from the first, biased walk (extent and size
// at the same point: -12 points at L/1.2); the default walk is exact in expectation, so it is
// loose (the sampling error of 500 plans is about 1 point).
TEST(Fragmenter, PlanFillsTheMassAboveDminAndFollowsTheTarget) {
  const double t10 = model::t10(copper(), kL, 445.3);
  const SizeDistribution target = model::progeny_distribution(copper(), kL, t10);
  ShapeFactors k;
  k.k = {0.4};
  const double V0 = 0.55, d = 0.25e-3;
  std::vector<double> sieves = {kL / 1.2, kL / 2, kL / 4, kL / 10};
  std::vector<double> pass(sieves.size(), 0.0);
  const int plans = 500;
  for (int s = 0; s < plans; ++s) {
    std::mt19937_64 rng(s), rng2(s);
    const std::vector<PlannedFragment> p = plan_fragments(target, kL, V0, d, k, 4000, rng);
    const std::vector<PlannedFragment> p2 = plan_fragments(target, kL, V0, d, k, 4000, rng2);
    ASSERT_EQ(p.size(), p2.size());
    double sum = 0.0;
    for (size_t i = 0; i < p.size(); ++i) {
      EXPECT_EQ(p[i].volume, p2[i].volume);
      ASSERT_GT(p[i].size, 0.0);
      ASSERT_LE(p[i].size, 1.0);
      sum += p[i].volume;
    }
    EXPECT_NEAR(sum, V0 * (1 - target.passing(d) / 100), 1e-12);
    for (size_t j = 0; j < sieves.size(); ++j) {
      double m = V0 * target.passing(d) / 100;  // the fines pass
      for (const PlannedFragment& f : p) m += f.size * kL <= sieves[j] ? f.volume : 0.0;
      pass[j] += 100 * m / V0 / plans;
    }
  }
  for (size_t j = 0; j < sieves.size(); ++j) EXPECT_NEAR(pass[j], target.passing(sieves[j]), 15.0) << sieves[j] / kL;
}

// A learned shape table is the same whoever computes it first: two threads asking at once get
// one table, and a fragmentation with the warm cache repeats the first one exactly.
TEST(Fragmenter, LearnedShapeFactorsAreCachedAndDeterministic) {
  FragmenterSettings st = settings(kL);
  st.learn_shape = true;
  st.calibration_seeds = 3;
  st.calibration_rounds = 1;
  const FragmentRequest rq = request(kL, 3.0, 21);
  std::shared_ptr<const ShapeFactors> a, b;
  std::thread t1([&] { a = learned_shape_factors(rq.parent, st); });
  std::thread t2([&] { b = learned_shape_factors(rq.parent, st); });
  t1.join();
  t2.join();
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a.get(), b.get());
  EXPECT_GT(a->k.size(), 10u);
  for (double k : a->k) EXPECT_TRUE(k > 0.01 && k < 10) << k;
  const FragmentResult first = fragment(rq, st), again = fragment(rq, st);
  ASSERT_EQ(first.fragments.size(), again.fragments.size());
  for (size_t i = 0; i < first.fragments.size(); ++i) EXPECT_EQ(first.fragments[i].volume, again.fragments[i].volume);
  // Another d_min / L is another key: another table.
  FragmenterSettings st2 = st;
  st2.d_min = 0.5e-3;
  EXPECT_NE(learned_shape_factors(rq.parent, st2).get(), a.get());
}

TEST(Fragmenter, InvalidInputIsRejectedBeforeVoro) {
  const FragmentRequest good = request(kL, 3.0, 1);
  const FragmenterSettings st = settings(kL);
  {
    FragmentRequest rq = good;
    rq.density = 0.0;
    EXPECT_THROW(fragment(rq, st), InputError);
  }
  {
    FragmenterSettings s2 = st;
    s2.d_min = kL;
    EXPECT_THROW(fragment(good, s2), InputError);
    s2.d_min = -1.0;
    EXPECT_THROW(fragment(good, s2), InputError);
    s2 = st;
    s2.max_cells = 1;
    EXPECT_THROW(fragment(good, s2), InputError);
    s2 = st;
    s2.own_cell_margin = 1.0;  // must be below 1: at 1 a seed may sit on its cell's face
    EXPECT_THROW(fragment(good, s2), InputError);
    s2.own_cell_margin = -0.1;
    EXPECT_THROW(fragment(good, s2), InputError);
    s2 = st;
    s2.step_face_limit = -1.0;
    EXPECT_THROW(fragment(good, s2), InputError);
    s2.step_face_limit = std::nan("");
    EXPECT_THROW(fragment(good, s2), InputError);
    s2 = st;
    s2.shape_factor = 0.0;
    EXPECT_THROW(fragment(good, s2), InputError);
    s2 = st;
    s2.coarse_cells = -1;
    EXPECT_THROW(fragment(good, s2), InputError);
    s2 = st;
    s2.volume_tolerance = 1.5;
    EXPECT_THROW(fragment(good, s2), InputError);
    s2 = st;
    s2.slab_depth = 1.0;
    EXPECT_THROW(fragment(good, s2), InputError);
  }
  {
    FragmentRequest rq = good;  // dented: not convex
    rq.parent = make_box(Vec3::Constant(kL / 2));
    rq.parent.vertices[0] *= 0.2;
    EXPECT_THROW(fragment(rq, st), InputError);
  }
  {
    FragmentRequest rq = good;  // open surface
    rq.parent = make_box(Vec3::Constant(kL / 2));
    rq.parent.faces.pop_back();
    EXPECT_THROW(fragment(rq, st), InputError);
  }
  {
    FragmentRequest rq = good;  // zero volume
    rq.parent = make_box(Vec3(kL / 2, kL / 2, 0.0));
    EXPECT_THROW(fragment(rq, st), InputError);
  }
  {
    FragmentRequest rq = good;  // a target coarser than the parent
    rq.target = model::progeny_distribution(copper(), 2 * kL, 3.0);
    EXPECT_THROW(fragment(rq, st), InputError);
  }
  {
    FragmentRequest rq = good;
    rq.impact_point = Vec3(std::nan(""), 0, 0);
    EXPECT_THROW(fragment(rq, st), InputError);
    rq.impact_point = Vec3(10 * kL, 0, 0);
    EXPECT_THROW(fragment(rq, st), InputError);
  }
  // A non-monotone table is rejected by the distribution itself.
  EXPECT_THROW(SizeDistribution({1e-3, 2e-3, 3e-3}, {50.0, 40.0, 100.0}), InputError);
  // Seeds outside, on the surface, duplicated, or too many: never reach Voro++.
  const ConvexPolyhedron cube = make_box(Vec3::Constant(0.5));
  EXPECT_THROW(voronoi_cells(cube, {Vec3(0.7, 0, 0)}), InputError);
  EXPECT_THROW(voronoi_cells(cube, {Vec3(0.5, 0, 0)}), InputError);
  EXPECT_THROW(voronoi_cells(cube, {Vec3(0.1, 0, 0), Vec3(0.1, 1e-9, 0)}), InputError);
  EXPECT_THROW(voronoi_cells(cube, {}), InputError);
  EXPECT_THROW(voronoi_cells(cube, std::vector<Vec3>(300000, Vec3::Zero())), InputError);
}

// The speed settings change the search, not the guarantees: with the initial-weight bound and
// the step bound switched off, and with them on, volumes add up and the same seed repeats.
TEST(Fragmenter, SpeedSettingsKeepConservationAndDeterminism) {
  const FragmentRequest rq = request(kL, 3.0, 7);
  for (int on = 0; on < 2; ++on) {
    FragmenterSettings st = settings(kL);
    if (!on) {
      st.own_cell_margin = 0.0;
      st.step_face_limit = 0.0;
    }
    const FragmentResult a = fragment(rq, st), b = fragment(rq, st);
    ASSERT_EQ(a.fragments.size(), b.fragments.size());
    double sum = a.fines.volume;
    for (size_t i = 0; i < a.fragments.size(); ++i) {
      EXPECT_EQ(a.fragments[i].volume, b.fragments[i].volume);
      sum += a.fragments[i].volume;
    }
    EXPECT_LE(std::abs(sum - a.parent_volume), 1e-12 * a.parent_volume);
    EXPECT_GT(a.fragments.size(), 10u);
  }
}

TEST(Fragmenter, ImpactPointRefinesNearbyFragments) {
  FragmentRequest rq = request(kL, 5.0, 9);
  Vec3 lo, hi;
  bounds(rq.parent, lo, hi);
  rq.impact_point = Vec3(hi.x(), 0.0, 0.0);
  const FragmentResult r = fragment(rq, settings(kL));
  // Mass-weighted distance to the impact grows with fragment size: the smallest third of the
  // fragments lies closer to the impact than the largest third.
  std::vector<std::pair<double, double>> sd;
  for (const Fragment& f : r.fragments) sd.emplace_back(f.sieve_size, (f.centroid - *rq.impact_point).norm());
  std::sort(sd.begin(), sd.end());
  const size_t n = sd.size() / 3;
  double near = 0, far = 0;
  for (size_t i = 0; i < n; ++i) {
    near += sd[i].second;
    far += sd[sd.size() - 1 - i].second;
  }
  EXPECT_LT(near, far);
}

}  // namespace
}  // namespace breaksim::fragmenter
