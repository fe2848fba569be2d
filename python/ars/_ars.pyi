# Type stubs of the native part ars._ars (python/src/module.cpp).
from typing import List, Optional, Tuple

import numpy as np

version: str

class Library:
    path: str
    def __init__(self, path: str) -> None: ...

class Kernel:
    symbol: str
    inputs: List[Tuple[str, int, int]]
    outputs: List[Tuple[str, int, int]]
    single_precision: bool
    def __init__(self, library: Library, symbol: str, scalar: str, returns: str,
                 inputs: List[Tuple[str, int, int]], outputs: List[Tuple[str, int, int]],
                 doc: str) -> None: ...
    def __call__(self, *inputs: object) -> object: ...

def generate(description: str, out_dir: str, single_precision: bool = ...) -> List[str]: ...
def simulate(scenario: str, seed: Optional[int] = ..., gains: Optional[str] = ...,
             integral: bool = ...) -> Tuple[List[str], np.ndarray, str, bool, str]: ...
def campaign(scenario: str, seeds: int, jobs: int, out_dir: str) -> None: ...
def data_dir() -> str: ...
