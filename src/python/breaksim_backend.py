"""PEP 517 build backend of the Python package: `pip install .` builds the module with the
project's own CMake build and packs it, with the shipped assets, into a wheel.

Why an in-tree backend: the usual CMake backends (scikit-build-core, py-build-cmake) are not
Debian 12 packages, and pip's isolated build would have to download them; this one needs only
the standard library, CMake and the Debian packages scripts/setup.sh installs.

Options (`pip install . -C key=value`):
  build-dir=PATH   reuse a configured build folder (only the Python targets are built there);
                   default: build-wheel/ in the source tree, configured for the running Python.
  jobs=N           parallel build jobs (default: the number of cores).
"""
from __future__ import annotations

import base64
import hashlib
import os
import pathlib
import subprocess
import sys
import sysconfig
import zipfile

_ROOT = pathlib.Path(__file__).resolve().parents[2]
_NAME = "breaksim"


def _version() -> str:
    for line in (_ROOT / "CMakeLists.txt").read_text().splitlines():
        if line.startswith("project(breaksim VERSION "):
            return line.split()[2]
    raise RuntimeError("breaksim: no version in CMakeLists.txt")


def _tag() -> str:
    impl = f"cp{sys.version_info.major}{sys.version_info.minor}"
    plat = sysconfig.get_platform().replace("-", "_").replace(".", "_")
    return f"{impl}-{impl}-{plat}"


def get_requires_for_build_wheel(config_settings=None):
    return []


def _build(config_settings) -> pathlib.Path:
    cs = config_settings or {}
    jobs = str(cs.get("jobs") or os.cpu_count() or 2)
    build = pathlib.Path(cs["build-dir"]).resolve() if cs.get("build-dir") else _ROOT / "build-wheel"
    if not (build / "CMakeCache.txt").exists():
        subprocess.run(["cmake", "-S", str(_ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                        f"-DPython_EXECUTABLE={sys.executable}"], check=True, stdout=sys.stderr)
    subprocess.run(["cmake", "--build", str(build), "--target", "breaksim_python", "-j", jobs], check=True,
                   stdout=sys.stderr)
    pkg = build / "python" / _NAME
    if not any(pkg.glob("_breaksim*.so")):
        raise RuntimeError(f"breaksim: the build in {build} made no extension module (is pybind11-dev installed?)")
    return pkg


def _record_line(name: str, data: bytes) -> str:
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    return f"{name},sha256={digest},{len(data)}"


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    pkg = _build(config_settings)
    version = _version()
    dist_info = f"{_NAME}-{version}.dist-info"
    files: list[tuple[str, bytes]] = []
    for f in sorted(pkg.iterdir()):
        if f.is_file() and (f.suffix in (".py", ".so")):
            files.append((f"{_NAME}/{f.name}", f.read_bytes()))
    for sub in ("materials", "meshes"):
        for f in sorted((_ROOT / "assets" / sub).glob("*")):
            if f.is_file():
                files.append((f"{_NAME}/assets/{sub}/{f.name}", f.read_bytes()))
    metadata = "\n".join([
        "Metadata-Version: 2.1", f"Name: {_NAME}", f"Version: {version}",
        "Summary: Particle breakage simulation (Tavares model, Voronoi fragments, Bullet) from Python",
        "Requires-Python: >=3.9", "Requires-Dist: numpy", "",
    ])
    wheel = "\n".join(["Wheel-Version: 1.0", "Generator: breaksim_backend", "Root-Is-Purelib: false",
                       f"Tag: {_tag()}", ""])
    files.append((f"{dist_info}/METADATA", metadata.encode()))
    files.append((f"{dist_info}/WHEEL", wheel.encode()))
    record = [_record_line(n, d) for n, d in files] + [f"{dist_info}/RECORD,,"]
    name = f"{_NAME}-{version}-{_tag()}.whl"
    out = pathlib.Path(wheel_directory) / name
    tmp = out.with_suffix(".tmp")
    with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_DEFLATED) as z:
        for n, d in files:
            info = zipfile.ZipInfo(n, date_time=(2020, 1, 1, 0, 0, 0))
            info.external_attr = (0o755 if n.endswith(".so") else 0o644) << 16
            info.compress_type = zipfile.ZIP_DEFLATED
            z.writestr(info, d)
        z.writestr(zipfile.ZipInfo(f"{dist_info}/RECORD", date_time=(2020, 1, 1, 0, 0, 0)),
                   "\n".join(record) + "\n")
    os.replace(tmp, out)
    return name


def build_sdist(sdist_directory, config_settings=None):
    raise RuntimeError("breaksim: no source distribution; install from the source tree with `pip install .`")


if __name__ == "__main__":
    print(build_wheel(sys.argv[1] if len(sys.argv) > 1 else "."))
