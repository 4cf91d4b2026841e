#include "study/repeated.hpp"
#include "core/random.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "model/tavares.hpp"
#include "sim/lane.hpp"

namespace breaksim::study {

RepeatedCase run_repeated_impacts(const model::Material& mat, const sim::DropSpec& base, double f, int particles,
                                  std::uint64_t seed, int max_impacts) {
  if (particles < 1) throw InputError("repeated impacts: particles must be at least 1");
  if (max_impacts < 1) throw InputError("repeated impacts: max_impacts must be at least 1");
  if (!(f > 0 && f < 1)) throw InputError("repeated impacts: the fraction of E50 must be in (0, 1)");
  RepeatedCase out;
  out.material = mat.name;
  out.fraction_of_e50 = f;
  out.particles = particles;
  const double L = base.size;
  const double Ek = f * model::e50(mat, L);
  out.impact_energy = Ek;
  const double v = std::sqrt(2 * Ek);
  const size_t bins = static_cast<size_t>(max_impacts) + 2;
  out.histogram_simulated.assign(bins, 0);
  out.histogram_model.assign(bins, 0);
  out.histogram_model_nominal.assign(bins, 0);
  for (int i = 0; i < particles; ++i) {
    sim::SimSettings s = base.settings;
    s.gravity = 0;  // each impact is relaunched: the flight does not matter
    sim::Lane lane(mat, s, repeated_impact_seed(seed, static_cast<std::uint64_t>(i)), sim::AnvilDefinition::box(0.05));
    // The particle falls face-down so that each impact loads it with v^2/2.
    sim::InitialBody b;
    b.shape = transformed(scaled_to_sieve_size(base.shape, L), Mat3::Identity(), Vec3::Zero());
    double zmin = 1e300;
    for (const Vec3& p : b.shape.vertices) zmin = std::min(zmin, p.z());
    b.shape = transformed(b.shape, Mat3::Identity(), Vec3(0, 0, 1e-3 * L - zmin));
    b.velocity = Vec3(0, 0, -v);
    b.size = L;
    const int id = lane.add(b);
    const Vec3 c0 = lane.bodies()[0].position;
    const double E0 = lane.bodies()[0].initial_fracture_energy;
    int impacts = 0;
    double absorbed = 0;
    while (lane.broken_count() == 0 && impacts < max_impacts) {
      const size_t n = lane.events().size();
      while (lane.events().size() == n && lane.time() < 1.0) lane.step(1.0);
      if (lane.events().size() == n) break;
      ++impacts;
      absorbed = lane.events().back().specific_energy_a;
      if (lane.broken_count()) break;
      while (lane.bodies_in_contact() > 0) lane.step(1.0);
      lane.relaunch(id, c0, Vec3(0, 0, -v), /*initial_orientation=*/true);
    }
    // Model: the same fracture energy, impacts of the absorbed energy (each relaunch repeats the
    // same pose, so every impact loads the particle alike).
    const int predicted = model::impacts_to_failure(mat.gamma, E0, absorbed, max_impacts);
    const int nominal = model::impacts_to_failure(mat.gamma, E0, Ek, max_impacts);
    const bool broke = lane.broken_count() > 0;
    out.histogram_model_nominal[static_cast<size_t>(std::min(nominal, max_impacts + 1))]++;
    out.broken += broke;
    out.same_count_as_model += broke ? impacts == predicted : predicted > max_impacts;  // both unbroken also agree
    out.histogram_simulated[static_cast<size_t>(broke ? impacts : max_impacts + 1)]++;
    out.histogram_model[static_cast<size_t>(std::min(predicted, max_impacts + 1))]++;
    RepeatedParticle row;
    row.index = i;
    row.fracture_energy = E0;
    row.absorbed = absorbed;
    row.broke = broke;
    row.impacts_simulated = broke ? impacts : -1;
    row.impacts_model = predicted > max_impacts ? -1 : predicted;
    row.impacts_model_nominal = nominal > max_impacts ? -1 : nominal;
    out.rows.push_back(row);
  }
  return out;
}

}  // namespace breaksim::study
