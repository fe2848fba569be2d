#!/usr/bin/env python3
"""The payload estimator over seeds: docs/identification.md's measured figures.

Usage: sim/tools/payload_survey.py SCENARIO MASS FIRST_SEED N [OLD=NEW ...]

Runs `ars sim --no-plots` on a copy of SCENARIO per seed FIRST_SEED .. FIRST_SEED + N - 1
(the first event's payload_mass set to MASS, each OLD=NEW a text substitution in the copy,
e.g. "use: false=use: true"), and prints per run and in total:
- when the estimate (log column payload_est) is within 5% of MASS for good over [t_e, t_e + 5 s]
  (t_e: the grasp), and the worst error from t_e + 1 s to the end of the run;
- the v_z dip: the true v_z minus its reference over [t_e, t_e + 5 s], its minimum, the time
  after the minimum it is back above -0.01 m/s (2% of the 0.5 m/s amplitude), the overshoot
  (its maximum), the integral of its square, the mean |error| over [t_e + 2, t_e + 5] s.
ARS (environment) names the ars binary, build/bin/ars by default.
"""
import json
import os
import re
import statistics as st
import subprocess
import sys
import tempfile


def column(header, name):
    return header.index(name)


def run(ars, text, seed, folder):
    path = os.path.join(folder, f"seed{seed}.yaml")
    with open(path, "w") as f:
        f.write(re.sub(r"^seed: .*$", f"seed: {seed}", text, flags=re.M))
    out = os.path.join(folder, f"seed{seed}")
    subprocess.run([ars, "sim", path, "--out", out, "--no-plots", "--quiet"], check=True)
    rows = [r for r in open(os.path.join(out, "log.csv")) if not r.startswith("#")]
    json.load(open(os.path.join(out, "summary.json")))  # the run finished
    return rows[0].strip().split(","), rows[1:]


def main():
    if len(sys.argv) < 5:
        sys.exit(__doc__)
    scenario, mass, first, n = sys.argv[1], float(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
    ars = os.environ.get("ARS", "build/bin/ars")
    text = re.sub(r"payload_mass: [0-9.]+", f"payload_mass: {mass}", open(scenario).read(), count=1)
    for sub in sys.argv[5:]:
        old, new = sub.split("=", 1)
        if old not in text:
            sys.exit(f"payload_survey: '{old}' is not in {scenario}")
        text = text.replace(old, new)
    settled = stayed = 0
    dips, backs, overs, ises, lates, worsts = [], [], [], [], [], []
    with tempfile.TemporaryDirectory() as folder:
        for seed in range(first, first + n):
            header, rows = run(ars, text, seed, folder)
            t_col, est = column(header, "t [s]"), column(header, "payload_est [kg]")
            true_mass = column(header, "payload_true [kg]")
            vz, vz_ref = column(header, "v_z_W [m/s]"), column(header, "v_ref_z_W [m/s]")
            t_e, last_out, worst, errs = None, None, 0.0, []
            for row in rows:
                f = row.split(",")
                t = float(f[t_col])
                if t_e is None and float(f[true_mass]) > 0:
                    t_e = t
                if t_e is None:
                    continue
                e = float(f[est])
                if t <= t_e + 5:
                    errs.append((t, float(f[vz]) - float(f[vz_ref])))
                    if abs(e - mass) > 0.05 * mass:
                        last_out = t
                if t >= t_e + 1:
                    worst = max(worst, abs(e - mass))
            settle = 0.0 if last_out is None else last_out - t_e
            dip_t, dip = min(errs, key=lambda x: x[1])
            back = next((t - t_e for t, e in errs if t > dip_t and e > -0.01), float("inf"))
            over = max(e for _, e in errs)
            dt = errs[1][0] - errs[0][0]  # the log's rows: one per control step
            ise = sum(e * e for _, e in errs) * dt
            late = [abs(e) for t, e in errs if t >= t_e + 2]
            settled += settle < 1
            stayed += worst < 0.05 * mass
            dips.append(dip), backs.append(back), overs.append(over), ises.append(ise)
            lates.append(sum(late) / len(late)), worsts.append(worst / mass)
            print(f"seed {seed}: within 5% after {settle:.3f} s, worst error after 1 s "
                  f"{100 * worst / mass:.2f}%; v_z dip {dip:+.3f} m/s at {dip_t:.2f} s, back above "
                  f"-0.01 m/s {back:.2f} s after the grasp, overshoot {over:+.3f} m/s", flush=True)
    print(f"{scenario}, {mass} kg, seeds {first}..{first + n - 1}, {sys.argv[5:]}:")
    print(f"  within 5% of the mass within 1 s (and to t_e + 5 s): {settled}/{n}; within 5% from "
          f"1 s to the end: {stayed}/{n}; worst error after 1 s median {100 * st.median(worsts):.2f}%,"
          f" max {100 * max(worsts):.2f}%")
    print(f"  v_z dip median {st.median(dips):+.3f} m/s ({min(dips):+.3f}..{max(dips):+.3f}); back "
          f"above -0.01 m/s median {st.median(backs):.2f} s (max {max(backs):.2f}); overshoot median "
          f"{st.median(overs):+.3f} m/s (max {max(overs):+.3f}); integral of the squared error "
          f"median {1e3 * st.median(ises):.2f}e-3 m^2/s; mean |error| 2-5 s after median "
          f"{1e3 * st.median(lates):.1f} mm/s")


if __name__ == "__main__":
    main()
