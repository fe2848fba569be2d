"""ars from Python: generated aerial-manipulator models on numpy arrays, the generator, the
closed-loop simulator and campaigns.

    import ars, numpy as np
    model = ars.load(ars.data_dir() / "generated/reference")     # the manifest's folder
    theta = model.default_parameters()
    B = model.mass_matrix(theta, np.zeros(model.nq))

    quat = ars.load(ars.data_dir() / "generated/reference_quat")  # the quaternion base
    xi = np.zeros(quat.nq); xi[3] = 1                               # (p_W, q_WB = (w,x,y,z), q)
    h = quat.bias(theta, xi, np.zeros(quat.nv))                     # nu = (v_W, omega_B, q_dot)

Every entry point the model's manifest (NAME.json) lists is a method of the Model, named
without the ``ars_NAME_`` prefix, with the manifest's shapes checked (ValueError on a wrong
shape, dtype or a non-finite value) and its doc as docstring. Matrices are returned
column-major (Fortran order), indexed as in the paper: ``B[i, j]``.
"""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import tempfile
from typing import Any, Dict, Optional, Tuple, Union

import numpy as np

from . import _ars

__version__ = _ars.version
__all__ = ["Model", "Kernel", "load", "generate", "simulate", "campaign", "data_dir", "reference"]

Kernel = _ars.Kernel
PathLike = Union[str, "os.PathLike[str]"]


def data_dir() -> pathlib.Path:
    """The installed data: scenarios/, jobs/, models/ and generated/NAME/ (the committed models,
    reference and reference_quat)."""
    return pathlib.Path(_ars.data_dir())


def _library_name(name: str) -> str:
    return f"libars_model_{name}.so"


class Model:
    """A generated model: its manifest's facts and one Kernel per entry point."""

    def __init__(self, manifest: PathLike, library: Optional[PathLike] = None):
        manifest = pathlib.Path(manifest)
        if manifest.is_dir():
            found = sorted(p for p in manifest.glob("*.json"))
            if len(found) != 1:
                raise ValueError(
                    f"{manifest}: expected one manifest NAME.json in the folder, found {len(found)}")
            manifest = found[0]
        try:
            self.manifest: Dict[str, Any] = json.loads(manifest.read_text())
        except OSError as e:
            raise ValueError(f"{manifest}: expected a readable manifest NAME.json ({e.strerror})") from None
        except json.JSONDecodeError as e:
            raise ValueError(f"{manifest}:{e.lineno}: expected JSON, found a syntax error: {e.msg}") from None
        m = self.manifest
        for key in ("name", "dof", "num_joints", "entry_points", "parameters"):
            if key not in m:
                raise ValueError(f"{manifest}: {key}: expected a generated model's manifest, found no key")
        self.name: str = m["name"]
        self.dof: int = m["dof"]
        # The sizes of xi and of the velocity (xi_dot, or nu on the quaternion base).
        self.nq: int = m.get("nq", self.dof)
        self.nv: int = m.get("nv", self.dof)
        self.base: str = m.get("base", "euler_zyx")
        self.num_joints: int = m["num_joints"]
        self.parameter_names = [p["name"] for p in m["parameters"]]
        self.num_params: int = len(self.parameter_names)
        self.coordinates = list(m.get("coordinates", []))
        library = pathlib.Path(library) if library else manifest.parent / _library_name(self.name)
        self.library_path = library
        self._library = _ars.Library(str(library))
        prefix = f"ars_{self.name}_"
        self.kernels: Dict[str, Kernel] = {}
        for e in m["entry_points"]:
            symbol = e["symbol"]
            short = symbol[len(prefix):] if symbol.startswith(prefix) else symbol
            kernel = Kernel(self._library, symbol, e.get("scalar", "double"), e.get("returns", "void"),
                            [self._shape(a) for a in e["args"] if a["direction"] == "in"],
                            [self._shape(a) for a in e["args"] if a["direction"] == "out"],
                            e.get("doc", ""))
            self.kernels[short] = kernel
            setattr(self, short, kernel.function())

    @staticmethod
    def _shape(arg) -> Tuple[str, int, int]:
        # Every argument's shape, resolved for this model, is in the manifest (in C order).
        rows, cols = arg["shape"]
        return (arg["name"], int(rows), int(cols))

    def parameter_index(self, name: str) -> int:
        """The index in theta of a parameter named in the manifest (e.g. "payload.m")."""
        try:
            return self.parameter_names.index(name)
        except ValueError:
            raise ValueError(f"{self.name}: expected a parameter of the manifest, found '{name}'") from None

    def __repr__(self) -> str:
        return f"<ars model {self.name}: {self.dof} dof, {self.base} base, {len(self.kernels)} kernels>"


def load(manifest: PathLike, library: Optional[PathLike] = None) -> Model:
    """Loads a generated model: `manifest` is NAME.json or its folder; `library` the shared
    library of its kernels (default: libars_model_NAME.so beside the manifest, as
    ``ars.generate`` and ``ars_add_model(... MODULE)`` write it)."""
    return Model(manifest, library)


def reference() -> Model:
    """The built-in reference model (the paper's quadrotor with a 5-joint arm)."""
    return load(data_dir() / "generated" / "reference")


def generate(description: PathLike, out_dir: PathLike, *, single_precision: bool = False,
             build: bool = True) -> pathlib.Path:
    """Runs the generator (as ``ars-gen DESCRIPTION --out OUT_DIR``): writes NAME.h, NAME.c,
    NAME.hpp and NAME.json (and NAME_float.{h,c} with `single_precision`) into `out_dir`, with
    the ABI header ars_kernels.h they include, and with `build` compiles the kernels into OUT_DIR/libars_model_NAME.so with the C compiler
    ($CC, default cc). Returns the manifest's path, for ``ars.load``."""
    out_dir = pathlib.Path(out_dir)
    files = _ars.generate(os.fspath(description), os.fspath(out_dir), single_precision)
    manifest = out_dir / next(f for f in files if f.endswith(".json"))
    if build:
        name = json.loads(manifest.read_text())["name"]
        sources = [os.fspath(out_dir / f) for f in files if f.endswith(".c")]
        target = out_dir / _library_name(name)
        tmp = out_dir / (target.name + ".tmp")
        abi = os.fspath(data_dir() / "generated" / "abi")  # ars_kernels.h, the kernel table's type
        command = [os.environ.get("CC", "cc"), "-O2", "-shared", "-fPIC", "-I", abi, *sources,
                   "-o", os.fspath(tmp), "-lm"]
        done = subprocess.run(command, capture_output=True, text=True)
        if done.returncode != 0:
            raise RuntimeError(f"{' '.join(command)} failed: {done.stderr.strip()}")
        os.replace(tmp, target)
    return manifest


def _gains_file(gains, directory: str) -> Optional[str]:
    if gains is None or isinstance(gains, (str, os.PathLike)):
        return None if gains is None else os.fspath(gains)
    # A mapping of gains as in a scenario's controller.gains: JSON is YAML's flow style.
    path = os.path.join(directory, "gains.yaml")
    with open(path, "w") as f:
        json.dump({k: (list(map(float, v)) if np.ndim(v) else v) for k, v in dict(gains).items()}, f)
    return path


def simulate(scenario: PathLike, *, seed: Optional[int] = None, gains=None,
             integral: bool = True) -> Tuple[np.ndarray, Dict[str, Any]]:
    """Runs a scenario's closed loop (as ``ars sim``, without files): returns the log, a
    structured array with one named field per column (unit and frame in the name, e.g.
    ``log["v_x_W [m/s]"]``), and the summary as a dict (summary.json's content). `seed`
    replaces the scenario's seed; `gains` is a gains file (as ``--gains``) or a mapping
    {"k1": ..., "K_r": [...], ...}; ``integral=False`` is ``--no-integral``. A diverged run
    raises RuntimeError with its message."""
    with tempfile.TemporaryDirectory() as tmp:
        columns, values, summary, diverged, message = _ars.simulate(
            os.fspath(scenario), seed, _gains_file(gains, tmp), integral)
    if diverged:
        raise RuntimeError(f"{os.fspath(scenario)}: {message}")
    dtype = np.dtype([(c, np.float64) for c in columns])
    log = np.ascontiguousarray(values).view(dtype).reshape(values.shape[0])
    return log, json.loads(summary)


def campaign(scenario: PathLike, *, seeds: int = 20, jobs: int = 0,
             out_dir: Optional[PathLike] = None) -> Dict[str, Any]:
    """Runs a visual-servo scenario over seeds 1..`seeds` on `jobs` threads (0: one per core),
    as ``ars campaign``; returns its summary.json as a dict. With `out_dir` its files
    (summary.json, runs.csv, campaign.png) stay there."""
    if seeds < 1 or jobs < 0:
        raise ValueError(f"campaign: expected seeds >= 1 and jobs >= 0, found seeds={seeds}, jobs={jobs}")
    if out_dir is not None:
        _ars.campaign(os.fspath(scenario), seeds, jobs, os.fspath(out_dir))
        return json.loads((pathlib.Path(out_dir) / "summary.json").read_text())
    with tempfile.TemporaryDirectory() as tmp:
        _ars.campaign(os.fspath(scenario), seeds, jobs, tmp)
        return json.loads((pathlib.Path(tmp) / "summary.json").read_text())
