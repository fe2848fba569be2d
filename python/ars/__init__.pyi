# Type stubs of the module ars (python/ars/__init__.py). A Model's kernels are attributes made
# from its manifest at load time: each is a Kernel taking and returning numpy arrays.
import os
import pathlib
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

PathLike = Union[str, os.PathLike[str]]
ArrayLike = npt.ArrayLike

__version__: str

class Kernel:
    """One entry point of a generated model; its __doc__ is the manifest's doc."""
    symbol: str
    inputs: List[Tuple[str, int, int]]
    outputs: List[Tuple[str, int, int]]
    single_precision: bool
    def __call__(self, *inputs: ArrayLike) -> Union[np.ndarray, Tuple[np.ndarray, ...]]: ...

class Model:
    manifest: Dict[str, Any]
    name: str
    dof: int
    nq: int
    nv: int
    base: str
    num_joints: int
    num_params: int
    parameter_names: List[str]
    coordinates: List[str]
    library_path: pathlib.Path
    kernels: Dict[str, Kernel]
    def __init__(self, manifest: PathLike, library: Optional[PathLike] = ...) -> None: ...
    def parameter_index(self, name: str) -> int: ...
    def __getattr__(self, kernel: str) -> Kernel: ...

def data_dir() -> pathlib.Path: ...
def load(manifest: PathLike, library: Optional[PathLike] = ...) -> Model: ...
def reference() -> Model: ...
def generate(description: PathLike, out_dir: PathLike, *, single_precision: bool = ...,
             build: bool = ...) -> pathlib.Path: ...
def simulate(scenario: PathLike, *, seed: Optional[int] = ...,
             gains: Union[None, PathLike, Mapping[str, Union[float, Sequence[float]]]] = ...,
             integral: bool = ...) -> Tuple[np.ndarray, Dict[str, Any]]: ...
def campaign(scenario: PathLike, *, seeds: int = ..., jobs: int = ...,
             out_dir: Optional[PathLike] = ...) -> Dict[str, Any]: ...
