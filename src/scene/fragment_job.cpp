#include "scene/fragment_job.hpp"

#include <iomanip>
#include <sstream>

#include "core/error.hpp"
#include "core/text.hpp"
#include "model/tavares.hpp"
#include "scene/materials.hpp"
#include "scene/mesh.hpp"

namespace breaksim::scene {

PreparedFragment prepare_fragment(const FragmentJob& job) {
  const model::Material material = load_material(job.material);
  const double L = job.size;
  if (!(L > 0)) throw InputError("--size: must be positive");
  if (job.energy.has_value() == job.t10.has_value()) throw InputError("give exactly one of --energy and --t10");
  double t10 = 0.0;
  if (job.energy) {
    const double E = *job.energy;
    const double Emax = model::emax(material, L);
    if (!(E > 0 && E < Emax)) {
      throw InputError("--energy: " + format_number(E) + " J/kg is outside (0, Emax = " + format_number(Emax) + " J/kg) for " +
                       material.name);
    }
    t10 = model::t10(material, L, E);
  } else {
    t10 = *job.t10;
    if (!(t10 > 0 && t10 < 100)) throw InputError("--t10: " + format_number(t10) + " is outside (0, 100)");
  }
  const LoadedShape shape = load_shape(job.mesh);
  fragmenter::FragmenterSettings settings = job.settings;
  settings.d_min = job.d_min;
  if (!(job.d_min > 0)) throw InputError("--d-min: must be positive");
  if (!(job.d_min < L)) {
    throw InputError("--d-min: " + format_number(job.d_min) + " m must be below the parent size " + format_number(L) + " m");
  }
  fragmenter::validate_settings(settings, "settings", "fragmenter.");
  fragmenter::FragmentRequest request{scaled_to_sieve_size(shape.shape, L), material.density,
                                      model::progeny_distribution(material, L, t10), job.impact, job.seed};
  return PreparedFragment{material, L, t10, std::move(request), settings, shape.warning};
}

}  // namespace breaksim::scene
