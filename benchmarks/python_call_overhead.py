#!/usr/bin/env python3
"""The cost of calling a generated kernel from Python: B (mass_matrix) of the reference model
called through the module ars against the same C function called in a loop from C++ (in the
same library, on the same inputs), interleaved repetitions, medians.

    PYTHONPATH=PREFIX/lib/python3/dist-packages python3 benchmarks/python_call_overhead.py
    (in the build tree: PYTHONPATH=build/lib/python3/dist-packages)

Prints one line per repetition and the medians; the overhead is Python's time per call minus
the C call's."""

import argparse
import statistics
import sys
import timeit

import numpy as np

import ars


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repetitions", type=int, default=7)
    parser.add_argument("--calls", type=int, default=200000)
    args = parser.parse_args()

    model = ars.reference()
    theta = model.default_parameters()
    xi = np.linspace(-0.5, 0.5, model.dof)
    kernel = model.mass_matrix
    kernel(theta, xi)
    timer = timeit.Timer("kernel(theta, xi)", globals={"kernel": kernel, "theta": theta, "xi": xi})
    python, native = [], []
    for r in range(args.repetitions):
        python.append(timer.timeit(args.calls) / args.calls)
        native.append(model.kernels["mass_matrix"]._native_seconds(args.calls, theta, xi))
        print(f"  repetition {r + 1}: python {python[-1] * 1e9:7.1f} ns, C {native[-1] * 1e9:7.1f} ns, "
              f"overhead {(python[-1] - native[-1]) * 1e9:7.1f} ns")
    p, c = statistics.median(python), statistics.median(native)
    print(f"ars {ars.__version__}, Python {sys.version.split()[0]}, numpy {np.__version__}: "
          f"{model.name} mass_matrix, {args.repetitions} x {args.calls} calls")
    print(f"median: python {p * 1e9:.1f} ns per call, C {c * 1e9:.1f} ns, overhead {(p - c) * 1e9:.1f} ns "
          f"(target: at most 1500 ns)")


if __name__ == "__main__":
    main()
