#pragma once
// Converting simulation results to plain Python objects: dicts of equal-length numpy arrays
// (tables a pandas DataFrame accepts as they are) and scalars.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "scene/drop_scene.hpp"
#include "sim/drop.hpp"

namespace breaksim::python {

/// A numpy copy of `v`.
template <class T>
pybind11::array_t<T> array_of(const std::vector<T>& v) {
  pybind11::array_t<T> a(static_cast<pybind11::ssize_t>(v.size()));
  if (!v.empty()) std::memcpy(a.mutable_data(), v.data(), v.size() * sizeof(T));
  return a;
}

/// The resolved scene: material, size, count, energy, velocity, seed, settings (SI).
pybind11::dict scene_dict_summary(const scene::DropScene& sc);

/// A drop run: "particles" (one row per drop), "progeny" and "fines" (one row per body or fines
/// entry, with its particle), "events" (one row per contact event, with its lane), "psd" (the
/// progeny distribution against the model), "totals" (masses, energies, steps, state hash).
pybind11::dict drop_dict(const scene::DropScene& sc, const sim::DropResult& r);

/// The progeny distribution of a drop run against the model (study::progeny_psd).
pybind11::dict psd_dict(const scene::DropScene& sc, const sim::DropResult& r);

/// A scene from a dict with the scene file's keys (module.cpp).
using SceneFromDict = scene::DropScene (*)(const pybind11::dict&, const std::string&, const std::string&);
/// Runs a job on a worker thread with the GIL released, Ctrl-C checked (module.cpp).
using Interruptible = void (*)(const std::function<void()>&);

/// Binds validate() and study() (studies.cpp).
void bind_studies(pybind11::module_& m, SceneFromDict scene_from_dict, Interruptible run);

}  // namespace breaksim::python
