#include "parallel/codec.hpp"

#include <cstring>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "core/error.hpp"

namespace breaksim::parallel {

using nlohmann::json;

// The structs below are encoded field by field. A field added to one of them must be added
// here too, or the ranks would run or return something else than a single process: these
// sizes (x86-64, libstdc++; plain members that travel as their image left out) make the build
// fail until the codec is updated with it.
#if defined(__x86_64__) && defined(__GLIBCXX__)
static_assert(sizeof(model::Material) == 232, "model::Material changed: update src/parallel/codec.cpp");
static_assert(sizeof(sim::DropSpec) - sizeof(sim::SimSettings) == 552 - 192,
              "sim::DropSpec changed: update src/parallel/codec.cpp");
static_assert(sizeof(sim::DropParticle) == 224, "sim::DropParticle changed: update src/parallel/codec.cpp");
static_assert(sizeof(sim::BodyView) == 256, "sim::BodyView changed: update src/parallel/codec.cpp");
static_assert(sizeof(sim::LaneOutput) - sizeof(sim::DropParticle) - sizeof(sim::LaneTiming) == 376 - 224 - 64,
              "sim::LaneOutput changed: update src/parallel/codec.cpp");
#endif

namespace {

// Plain structs (every field a number, bool or enum: SimSettings, LaneTiming, ContactEvent)
// travel as their memory image, so a field added to them needs no change here.
template <class T>
json image(const T* data, std::size_t n) {
  static_assert(std::is_trivially_copyable_v<T>,
                "sent as its memory image: a member that is not plain needs its own encoding here");
  json::binary_t b(std::vector<std::uint8_t>(n * sizeof(T)));
  if (n > 0) std::memcpy(b.data(), data, n * sizeof(T));
  return json::binary(std::move(b));
}

template <class T>
void from_image(const json& j, T* data, std::size_t n) {
  static_assert(std::is_trivially_copyable_v<T>);
  const json::binary_t& b = j.get_binary();
  if (b.size() != n * sizeof(T)) throw InputError("MPI message: a field has the wrong size");
  if (n > 0) std::memcpy(data, b.data(), n * sizeof(T));
}

template <class T>
json image_of(const T& v) {
  return image(&v, 1);
}

template <class T>
void from_image_of(const json& j, T& v) {
  from_image(j, &v, 1);
}

template <class T>
json vector_image(const std::vector<T>& v) {
  return image(v.data(), v.size());
}

template <class T>
void from_vector_image(const json& j, std::vector<T>& v) {
  const std::size_t bytes = j.get_binary().size();
  if (bytes % sizeof(T) != 0) throw InputError("MPI message: a field has the wrong size");
  v.resize(bytes / sizeof(T));
  from_image(j, v.data(), v.size());
}

json vec3s(const std::vector<Vec3>& v) {
  std::vector<double> flat;
  flat.reserve(3 * v.size());
  for (const Vec3& p : v) flat.insert(flat.end(), {p.x(), p.y(), p.z()});
  return vector_image(flat);
}

void from_vec3s(const json& j, std::vector<Vec3>& v) {
  std::vector<double> flat;
  from_vector_image(j, flat);
  if (flat.size() % 3 != 0) throw InputError("MPI message: a field has the wrong size");
  v.resize(flat.size() / 3);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = Vec3(flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]);
}

json polyhedron(const ConvexPolyhedron& p) {
  std::vector<int> sizes, indices;
  for (const std::vector<int>& f : p.faces) {
    sizes.push_back(static_cast<int>(f.size()));
    indices.insert(indices.end(), f.begin(), f.end());
  }
  return {{"vertices", vec3s(p.vertices)}, {"face_sizes", vector_image(sizes)}, {"face_indices", vector_image(indices)}};
}

void from_polyhedron(const json& j, ConvexPolyhedron& p) {
  from_vec3s(j.at("vertices"), p.vertices);
  std::vector<int> sizes, indices;
  from_vector_image(j.at("face_sizes"), sizes);
  from_vector_image(j.at("face_indices"), indices);
  p.faces.assign(sizes.size(), {});
  std::size_t k = 0;
  for (std::size_t f = 0; f < sizes.size(); ++f) {
    if (sizes[f] < 0 || k + static_cast<std::size_t>(sizes[f]) > indices.size()) throw InputError("MPI message: bad faces");
    p.faces[f].assign(indices.begin() + static_cast<std::ptrdiff_t>(k),
                      indices.begin() + static_cast<std::ptrdiff_t>(k + sizes[f]));
    k += static_cast<std::size_t>(sizes[f]);
  }
}

json material(const model::Material& m) {
  return {{"name", m.name},
          {"gamma", m.gamma},
          {"sigma2", m.sigma2},
          {"A", m.A},
          {"b_prime", m.b_prime},
          {"E_inf", m.E_inf},
          {"d0", m.d0},
          {"phi", m.phi},
          {"emax_ratio", m.emax_ratio},
          {"alpha", image_of(m.alpha)},
          {"beta", image_of(m.beta)},
          {"density", m.density},
          {"youngs_modulus", m.youngs_modulus},
          {"poisson_ratio", m.poisson_ratio}};
}

void from_material(const json& j, model::Material& m) {
  j.at("name").get_to(m.name);
  j.at("gamma").get_to(m.gamma);
  j.at("sigma2").get_to(m.sigma2);
  j.at("A").get_to(m.A);
  j.at("b_prime").get_to(m.b_prime);
  j.at("E_inf").get_to(m.E_inf);
  j.at("d0").get_to(m.d0);
  j.at("phi").get_to(m.phi);
  j.at("emax_ratio").get_to(m.emax_ratio);
  from_image_of(j.at("alpha"), m.alpha);
  from_image_of(j.at("beta"), m.beta);
  j.at("density").get_to(m.density);
  j.at("youngs_modulus").get_to(m.youngs_modulus);
  j.at("poisson_ratio").get_to(m.poisson_ratio);
}

json spec(const sim::DropSpec& s) {
  return {{"material", material(s.material)},
          {"shape", polyhedron(s.shape)},
          {"size", s.size},
          {"count", s.count},
          {"impact_velocity", s.impact_velocity},
          {"seed", s.seed},
          {"random_orientation", s.random_orientation},
          {"start_gap", s.start_gap},
          {"time_limit", s.time_limit},
          {"after", s.after},
          {"stop_after_first_impact", s.stop_after_first_impact},
          {"snapshot_interval", s.snapshot_interval},
          {"settings", image_of(s.settings)}};
}

void from_spec(const json& j, sim::DropSpec& s) {
  from_material(j.at("material"), s.material);
  from_polyhedron(j.at("shape"), s.shape);
  j.at("size").get_to(s.size);
  j.at("count").get_to(s.count);
  j.at("impact_velocity").get_to(s.impact_velocity);
  j.at("seed").get_to(s.seed);
  j.at("random_orientation").get_to(s.random_orientation);
  j.at("start_gap").get_to(s.start_gap);
  j.at("time_limit").get_to(s.time_limit);
  j.at("after").get_to(s.after);
  j.at("stop_after_first_impact").get_to(s.stop_after_first_impact);
  j.at("snapshot_interval").get_to(s.snapshot_interval);
  from_image_of(j.at("settings"), s.settings);
}

json body(const sim::BodyView& b) {
  const std::vector<double> motion = {b.position.x(),         b.position.y(),         b.position.z(),
                                      b.velocity.x(),         b.velocity.y(),         b.velocity.z(),
                                      b.angular_velocity.x(), b.angular_velocity.y(), b.angular_velocity.z()};
  std::vector<double> rotation(9);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) rotation[static_cast<std::size_t>(3 * r + c)] = b.rotation(r, c);
  return {{"id", b.id},
          {"parent", b.parent},
          {"origin", b.origin},
          {"generation", b.generation},
          {"size", b.size},
          {"mass", b.mass},
          {"absorbed_specific_energy", b.absorbed_specific_energy},
          {"fracture_energy", b.fracture_energy},
          {"initial_fracture_energy", b.initial_fracture_energy},
          {"asleep", b.asleep},
          {"ballistic", b.ballistic},
          {"motion", vector_image(motion)},
          {"rotation", vector_image(rotation)},
          {"local_shape", polyhedron(b.local_shape)}};
}

void from_body(const json& j, sim::BodyView& b) {
  j.at("id").get_to(b.id);
  j.at("parent").get_to(b.parent);
  j.at("origin").get_to(b.origin);
  j.at("generation").get_to(b.generation);
  j.at("size").get_to(b.size);
  j.at("mass").get_to(b.mass);
  j.at("absorbed_specific_energy").get_to(b.absorbed_specific_energy);
  j.at("fracture_energy").get_to(b.fracture_energy);
  j.at("initial_fracture_energy").get_to(b.initial_fracture_energy);
  j.at("asleep").get_to(b.asleep);
  j.at("ballistic").get_to(b.ballistic);
  std::vector<double> motion, rotation;
  from_vector_image(j.at("motion"), motion);
  from_vector_image(j.at("rotation"), rotation);
  if (motion.size() != 9 || rotation.size() != 9) throw InputError("MPI message: bad body");
  b.position = Vec3(motion[0], motion[1], motion[2]);
  b.velocity = Vec3(motion[3], motion[4], motion[5]);
  b.angular_velocity = Vec3(motion[6], motion[7], motion[8]);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) b.rotation(r, c) = rotation[static_cast<std::size_t>(3 * r + c)];
  from_polyhedron(j.at("local_shape"), b.local_shape);
}

json particle(const sim::DropParticle& p) {
  return {{"lane", p.lane},
          {"broken", p.broken},
          {"events", p.events},
          {"absorbed_specific_energy", p.absorbed_specific_energy},
          {"fracture_energy", p.fracture_energy},
          {"mass", p.mass},
          {"t10_target", p.t10_target},
          {"t10", p.t10},
          {"t10_resolved", p.t10_resolved},
          {"fragments", p.fragments},
          {"progeny_sizes", vector_image(p.progeny_sizes)},
          {"progeny_masses", vector_image(p.progeny_masses)},
          {"fines_sizes", vector_image(p.fines_sizes)},
          {"fines_masses", vector_image(p.fines_masses)},
          {"first_impact_time", p.first_impact_time},
          {"rebound_energy_ratio", p.rebound_energy_ratio},
          {"kinetic_energy_end", p.kinetic_energy_end},
          {"end_time", p.end_time},
          {"steps", p.steps},
          {"state_hash", p.state_hash},
          {"max_bodies", p.max_bodies}};
}

void from_particle(const json& j, sim::DropParticle& p) {
  j.at("lane").get_to(p.lane);
  j.at("broken").get_to(p.broken);
  j.at("events").get_to(p.events);
  j.at("absorbed_specific_energy").get_to(p.absorbed_specific_energy);
  j.at("fracture_energy").get_to(p.fracture_energy);
  j.at("mass").get_to(p.mass);
  j.at("t10_target").get_to(p.t10_target);
  j.at("t10").get_to(p.t10);
  j.at("t10_resolved").get_to(p.t10_resolved);
  j.at("fragments").get_to(p.fragments);
  from_vector_image(j.at("progeny_sizes"), p.progeny_sizes);
  from_vector_image(j.at("progeny_masses"), p.progeny_masses);
  from_vector_image(j.at("fines_sizes"), p.fines_sizes);
  from_vector_image(j.at("fines_masses"), p.fines_masses);
  j.at("first_impact_time").get_to(p.first_impact_time);
  j.at("rebound_energy_ratio").get_to(p.rebound_energy_ratio);
  j.at("kinetic_energy_end").get_to(p.kinetic_energy_end);
  j.at("end_time").get_to(p.end_time);
  j.at("steps").get_to(p.steps);
  j.at("state_hash").get_to(p.state_hash);
  j.at("max_bodies").get_to(p.max_bodies);
}

Bytes to_bytes(const json& j) { return json::to_cbor(j); }

json from_bytes(const Bytes& bytes) { return json::from_cbor(bytes); }

// Decoding errors (a truncated or foreign message) are reported as bad input, in one line.
template <class F>
auto decoding(F&& f) {
  try {
    return f();
  } catch (const json::exception& e) {
    throw InputError(std::string("MPI message: ") + e.what());
  }
}

}  // namespace

Bytes encode_specs(const std::vector<sim::DropSpec>& specs, int threads) {
  json list = json::array();
  for (const sim::DropSpec& s : specs) list.push_back(spec(s));
  return to_bytes({{"threads", threads}, {"specs", std::move(list)}});
}

void decode_specs(const Bytes& bytes, std::vector<sim::DropSpec>& specs, int& threads) {
  decoding([&] {
    const json j = from_bytes(bytes);
    j.at("threads").get_to(threads);
    const json& list = j.at("specs");
    specs.assign(list.size(), {});
    for (std::size_t k = 0; k < list.size(); ++k) from_spec(list[k], specs[k]);
    return 0;
  });
}

Bytes encode_lane(std::size_t job, const sim::LaneOutput& o) {
  json snapshots = json::array();
  for (const sim::LaneSnapshot& s : o.snapshots) {
    json bodies = json::array();
    for (const sim::BodyView& b : s.bodies) bodies.push_back(body(b));
    snapshots.push_back({{"time", s.time}, {"bodies", std::move(bodies)}});
  }
  return to_bytes({{"job", job},
                   {"particle", particle(o.particle)},
                   {"events", vector_image(o.events)},
                   {"snapshots", std::move(snapshots)},
                   {"timing", image_of(o.timing)},
                   {"energy_created", o.energy_created},
                   {"max_mass_error", o.max_mass_error},
                   {"t_start", o.t_start},
                   {"t_end", o.t_end},
                   {"cpu_seconds", o.cpu_seconds}});
}

std::size_t decode_lane(const Bytes& bytes, sim::LaneOutput& o) {
  return decoding([&] {
    const json j = from_bytes(bytes);
    from_particle(j.at("particle"), o.particle);
    from_vector_image(j.at("events"), o.events);
    const json& snapshots = j.at("snapshots");
    o.snapshots.assign(snapshots.size(), {});
    for (std::size_t k = 0; k < snapshots.size(); ++k) {
      snapshots[k].at("time").get_to(o.snapshots[k].time);
      const json& bodies = snapshots[k].at("bodies");
      o.snapshots[k].bodies.assign(bodies.size(), {});
      for (std::size_t b = 0; b < bodies.size(); ++b) from_body(bodies[b], o.snapshots[k].bodies[b]);
    }
    from_image_of(j.at("timing"), o.timing);
    j.at("energy_created").get_to(o.energy_created);
    j.at("max_mass_error").get_to(o.max_mass_error);
    j.at("t_start").get_to(o.t_start);
    j.at("t_end").get_to(o.t_end);
    j.at("cpu_seconds").get_to(o.cpu_seconds);
    return j.at("job").get<std::size_t>();
  });
}

Bytes encode_error(std::size_t job, char kind, const std::string& message) {
  return to_bytes({{"job", job}, {"kind", std::string(1, kind)}, {"message", message}});
}

std::size_t decode_error(const Bytes& bytes, char& kind, std::string& message) {
  return decoding([&] {
    const json j = from_bytes(bytes);
    const std::string k = j.at("kind").get<std::string>();
    kind = k.empty() ? 'e' : k[0];
    j.at("message").get_to(message);
    return j.at("job").get<std::size_t>();
  });
}

}  // namespace breaksim::parallel
