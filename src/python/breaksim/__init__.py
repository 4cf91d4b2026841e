"""breaksim from Python: the Tavares breakage model, the Voronoi fragmenter and drop simulations.

Every quantity is in SI units (m, J/kg, kg, s, kg/m^3, Pa; t values in mass % passing). Scene
dicts take the keys of a scene file (see docs/simulation.md), where a value may also be a string
with a unit ("2 ms", "445.3 J/kg"). Results are plain Python objects: dicts of equal-length
numpy arrays (``pandas.DataFrame(result["particles"])`` works as it is) and scalars.

Bad input raises :class:`InputError` (a ``ValueError``) with the command line's message. Long
runs release the GIL; Ctrl-C stops them at the next step and raises ``KeyboardInterrupt``.
"""

from __future__ import annotations

import os as _os
import pathlib as _pathlib
import tomllib as _tomllib

import numpy as _np

from . import _breaksim as _core

__all__ = [
    "InputError", "EnvironmentFailure", "Material", "SizeDistribution", "material", "material_presets",
    "e50", "emax", "breakage_probability", "p0", "energy_at_probability", "fracture_energy_from_uniform",
    "e50b", "t10", "tn", "TN_SIZES", "damage", "apply_impact", "gaudin_schuhmann_exponent",
    "progeny_distribution", "fragment", "drop", "load_scene", "validate", "study",
]

# Shipped data: a wheel carries assets/ inside the package; a build tree uses the source tree's.
_bundled = _pathlib.Path(__file__).with_name("assets")
if "BREAKSIM_ASSETS" not in _os.environ and _bundled.is_dir():
    _os.environ["BREAKSIM_ASSETS"] = str(_bundled)

InputError = _core.InputError
"""Bad input (a parameter, scene, material or mesh); a subclass of ValueError."""
EnvironmentFailure = _core.EnvironmentFailure
"""The environment failed (a missing tool or driver, a failed write); a subclass of RuntimeError."""
Material = _core.Material
SizeDistribution = _core.SizeDistribution
TN_SIZES = tuple(_core.TN_SIZES)
"""The n of the t_n points (t_n: mass % passing L/n) of eq. 9."""

_MATERIAL_KEYS = ("name", "gamma", "sigma2", "A", "b_prime", "E_inf", "d0", "phi", "emax_ratio", "alpha", "beta",
                  "density", "youngs_modulus", "poisson_ratio")


def material_presets() -> list[str]:
    """Names of the shipped material presets."""
    return list(_core.material_presets())


def material(name_or_path: str | None = None, **params) -> Material:
    """A material: a preset name ("copper_ore"), a path to a material .toml file, or keyword
    arguments with the file's keys (SI floats; alpha and beta as 7 numbers). With a preset or a
    path, keyword arguments override its values. The checks are those of a material file."""
    unknown = sorted(set(params) - set(_MATERIAL_KEYS))
    where = "material" if name_or_path is None else str(name_or_path)
    if unknown:
        raise InputError(f"{where}: {unknown[0]}: unknown key")
    if name_or_path is not None:
        m = _core.load_material(str(name_or_path))
    else:
        missing = [k for k in _MATERIAL_KEYS if k not in params]
        if missing:
            raise InputError(f"{where}: {missing[0]}: missing")
        m = Material()
    for k, v in params.items():
        if k in ("alpha", "beta"):
            v = [float(x) for x in v]
            if len(v) != 7:
                raise InputError(f"{where}: {k}: expected 7 numbers, got {len(v)}")
        elif k != "name":
            v = float(v)
        setattr(m, k, v)
    _core.check_material(m, where)
    return m


def _mat(m) -> Material:
    return m if isinstance(m, Material) else material(m)


def e50(material, size):
    """E50(L) = E_inf [1 + (d0/L)^phi] (eq. 3), J/kg; size in m (array or scalar)."""
    return _core.e50(_mat(material), size)


def emax(material, size):
    """Upper truncation Emax = (Emax/E50) E50(L) (eq. 2), J/kg."""
    return _core.emax(_mat(material), size)


def breakage_probability(material, size, energy):
    """P0(E) (eqs. 1-2): the fraction of particles of size L (m) broken by a specific energy (J/kg)."""
    return _core.breakage_probability(_mat(material), size, energy)


p0 = breakage_probability


def energy_at_probability(material, size, probability):
    """Inverse of P0: the specific energy (J/kg) that breaks a fraction `probability` in (0, 1)."""
    return _core.energy_at_probability(_mat(material), size, probability)


def fracture_energy_from_uniform(material, size, u):
    """A particle's fracture energy (J/kg) at uniform variate u in (0, 1): P0^-1(u)."""
    return _core.fracture_energy_from_uniform(_mat(material), size, u)


def _reading(reading: str):
    readings = {"exact": _core.E50bReading.EXACT, "literal": _core.E50bReading.LITERAL_EQ7}
    if reading not in readings:
        raise InputError(f"reading: '{reading}' is not one of exact, literal")
    return readings[reading]


def e50b(material, size, energy, reading: str = "exact"):
    """E50b (eq. 7), J/kg: median fracture energy of the particles that break at `energy` (J/kg).
    reading="exact" maps the median back from E* to E (default); "literal" is eq. 7 as printed."""
    return _core.e50b(_mat(material), size, energy, _reading(reading))


def t10(material, size, energy, reading: str = "exact"):
    """t10 = A [1 - exp(-b' E / E50b)] (eq. 6), mass %."""
    return _core.t10(_mat(material), size, energy, _reading(reading))


def tn(material, t10):
    """t_n = 100 I_{t10/100}(alpha_n, beta_n) (eq. 9), mass %, for n in TN_SIZES: an array of
    shape t10.shape + (7,)."""
    return _core.tn(_mat(material), _np.asarray(t10, dtype=float))


def damage(gamma, ratio):
    """Damage D* of one stressing event (eq. 4) at r = E_k / E_{n-1} in [0, 1]."""
    return _core.damage(gamma, ratio)


def apply_impact(gamma: float, threshold: float, energy: float):
    """One event of `energy` (J/kg) on a particle of fracture energy `threshold` (J/kg) (eqs. 4-5):
    returns (broke, damage, new threshold)."""
    return _core.apply_impact(float(gamma), float(threshold), float(energy))


def gaudin_schuhmann_exponent(t10):
    """m = log10(100 / t10) of eq. 8."""
    return _core.gaudin_schuhmann_exponent(t10)


def progeny_distribution(material, size: float, t10: float, model: str = "beta") -> SizeDistribution:
    """The cumulative progeny distribution of a parent of size L (m) broken to t10 (mass %):
    model="beta" (incomplete beta, eq. 9) or "gaudin" (Gaudin-Schuhmann, eq. 8)."""
    models = {"beta": _core.ProgenyModel.INCOMPLETE_BETA, "gaudin": _core.ProgenyModel.GAUDIN_SCHUHMANN}
    if model not in models:
        raise InputError(f"model: '{model}' is not one of beta, gaudin")
    return _core.progeny_distribution(_mat(material), float(size), float(t10), models[model])


def _material_arg(m) -> str:
    if isinstance(m, Material):
        raise InputError("material: give a preset name or a .toml path here (the fragmenter and the "
                         "simulations read the material as the command line does)")
    return str(m)


def fragment(material="copper_ore", size: float = 5.47e-3, energy: float | None = None, t10: float | None = None,
             mesh: str = "ore", d_min: float = 0.25e-3, impact=None, seed: int = 1, settings: dict | None = None) -> dict:
    """Cuts one parent into Voronoi fragments, as `breaksim fragment` does (same options, SI).

    `settings`: the fragmenter's settings as the keys of a `[fragmenter]` table (`fragment
    --settings FILE`; docs/fragmenter.md), e.g. {"fines_classes": 8}; d_min is the argument.

    Give exactly one of `energy` (J/kg; t10 by eq. 6) and `t10` (mass %). Returns a dict:
    volumes, masses, sieve_sizes, planned_sizes (n,), centroids (n, 3), inertias (n, 3, 3) about
    each centroid (kg m^2), vertices (n arrays (k, 3)), faces (n lists of index arrays), fines
    (sizes, masses, mass, ...), psd (sieves, target, passing, ... on the fine grid), stats.
    The fragments' masses plus the fines' mass equal the parent's mass."""
    if impact is not None:
        impact = [float(x) for x in impact]
    if int(seed) < 0 or int(seed) > 2**63 - 1:
        raise InputError("--seed: must be in [0, 2^63-1]")
    return _core.fragment(_material_arg(material), float(size), None if energy is None else float(energy),
                          None if t10 is None else float(t10), str(mesh), float(d_min), impact, int(seed),
                          None if settings is None else dict(settings))


def _merge(base: dict, over: dict) -> dict:
    out = dict(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = v
    return out


def _scene_dict(scene, overrides: dict):
    """(dict, where, base folder) of a scene given as None, a path or a dict, with overrides."""
    if scene is None:
        d, where, base = {}, "scene", ""
    elif isinstance(scene, dict):
        d, where, base = dict(scene), "scene", ""
    elif isinstance(scene, (str, _os.PathLike)):
        path = _pathlib.Path(scene)
        try:
            text = path.read_text()
        except OSError as e:
            raise InputError(f"{path}: cannot read: {e.strerror}") from None
        try:
            d = _tomllib.loads(text)
        except _tomllib.TOMLDecodeError as e:
            raise InputError(f"{path}: {e}") from None
        where, base = str(path), str(path.parent)
    else:
        raise InputError("scene: give a path to a scene file, a dict with the scene file's keys, or None")
    return _merge(d, overrides), where, base


def load_scene(scene=None, **overrides) -> dict:
    """The resolved scene (material, size, count, energy, velocity, seed, ...) of a scene path or
    dict with overrides, checked as `breaksim drop` checks it, without running it."""
    d, where, base = _scene_dict(scene, overrides)
    return _core.scene_summary(d, where, base)


def drop(scene=None, threads: int = 0, allow_long_run: bool = False, **overrides) -> dict:
    """Runs a drop test, as `breaksim drop --scene` does.

    `scene`: a scene file path, a dict with the scene file's keys, or None (the built-in default:
    48 copper-ore particles at P0 = 50 %); keyword overrides are scene keys too (count=8,
    after="2 ms", settings={...}). threads=0 uses every core. Returns a dict with "scene",
    "particles" (one row per drop), "progeny" and "fines" (one row per body / fines entry),
    "events" (one row per contact event), "psd" (the progeny distribution of the broken
    particles against the model), "totals" (masses, energies, steps, state_hash)."""
    if int(threads) < 0 or int(threads) > 1024:
        raise InputError("--threads: must be in [0, 1024]")
    d, where, base = _scene_dict(scene, overrides)
    return _core.drop(d, where, base, int(threads), bool(allow_long_run))


def validate(materials=("copper_ore", "limestone"), scene=None, energies=None, energy_count: int = 16,
             particles: int = 48, seed: int = 1, follow: bool = False, contact_energy: str = "", threads: int = 0,
             allow_long_run: bool = False, **overrides) -> list:
    """The paper's drop test against the model, as `breaksim validate` runs it.

    For each material (preset names or paths), `particles` drops at each of `energy_count`
    nominal energies (P0 from 0.1 % to 99.99 %) or at the given `energies` (J/kg), on the scene
    (path, dict or None for the default: its shape, size, settings) with `seed`. Returns one
    dict per material: "rows" (one entry per energy, the CSV's columns: fraction broken, its
    Clopper-Pearson interval, the model's P0, t10, PSD error, ...), "sieves", "model_passing" and
    "passing" (energies x sieves), "pooled_psd_gap_points", "E50"."""
    if isinstance(materials, str):
        materials = [m for m in materials.split(",")]
    d, where, base = _scene_dict(scene, overrides)
    es = [] if energies is None else [float(e) for e in _np.atleast_1d(energies)]
    if int(threads) < 0 or int(threads) > 1024:
        raise InputError("--threads: must be in [0, 1024]")
    return _core.validate(d, where, base, [str(m) for m in materials], es, int(energy_count), int(particles),
                          int(seed), bool(follow), str(contact_energy), int(threads), bool(allow_long_run))


def study(materials=("copper_ore", "limestone"), particles: int = 8, energy_count: int = 4, seed: int = 1,
          followup: bool = False, after: float = 2e-3, configs: dict | None = None, repeats: int = 1) -> dict:
    """Speed against error over settings, as `breaksim study` (or `--followup`) runs it.

    `configs`: None (the command line's grid) or {name: settings dict with the scene file's
    [settings] keys}. Returns {"configs": table, "reference": table}: per setting its wall time and
    its errors against the reference with ten times smaller steps (the normalised error is the
    largest error over its tolerance). `repeats` (follow-up only, as `--repeats`): every setting
    run that many times round after round over the grid, each run reproducing the first one's
    results exactly (else an error), its CPU time the median (the runs in "cpu_seconds_runs")."""
    if isinstance(materials, str):
        materials = [m for m in materials.split(",")]
    return _core.study([str(m) for m in materials], int(particles), int(energy_count), int(seed), bool(followup),
                       float(after), configs, int(repeats))
