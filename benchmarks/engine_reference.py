"""Compare the contact engine's default-grid results with a saved reference, cell by cell.

The engine's speed-ups must keep its results: this script runs
:func:`underact.core.engine.grasp_batch` on the paper's default grid
(9 radii x 401 offsets x 59 torque ratios; 1a with the travel of Fig. 13) for
scenarios 1, 1a, 2 and 2b under both contact laws, and either saves every
field of the results or compares them with a saved file::

    python benchmarks/engine_reference.py --save before.npz     # with the code before a change
    python benchmarks/engine_reference.py --check before.npz    # after it: cells that differ

The comparison is exact (bit for bit, NaN equal to NaN) unless ``--rtol`` is
given for the float fields; it prints, per case, how many cells differ in each
field and how many outcomes moved from which code to which, and exits 1 when
any cell differs.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter

import numpy as np

#: Scenario 1a is run with the forward travel of Fig. 13.
CASES = {"1": 0.0, "1a": 0.09, "2": 0.0, "2b": 0.0}
LAWS = ("skin", "creep")
FIELDS = ("outcome", "max_force", "friction_demand", "final_contacts", "end_progress",
          "link3_torque", "distal_torque", "lever_arm")


def run(scenarios: list[str], laws: list[str]) -> dict[str, np.ndarray]:
    """Every field of every case, keyed ``"scenario/law/field"``; prints each case's time."""
    from underact.core import engine
    from underact.parameters import dollar_howe_2011 as dh

    r, x_c, rho = np.meshgrid(dh.RADII, dh.offsets(), dh.TORQUE_RATIOS, indexing="ij")
    out = {}
    for law in laws:
        for scenario in scenarios:
            start = time.perf_counter()
            b = engine.grasp_batch(scenario, r, x_c, rho, travel=CASES[scenario], contact_law=law)
            wall = time.perf_counter() - start
            print(f"{scenario:>3} {law:6} {r.size:,} grasps {wall:6.2f} s {r.size / wall:10,.0f} /s",
                  flush=True)
            for name in FIELDS:
                out[f"{scenario}/{law}/{name}"] = np.asarray(getattr(b, name))
    return out


def compare(got: dict[str, np.ndarray], ref: dict[str, np.ndarray], rtol: float) -> int:
    """Print the differing cells per field; returns their total count."""
    total = 0
    for key in sorted(got):
        if key not in ref:
            print(f"{key}: not in the reference")
            continue
        a, b = got[key], ref[key]
        if a.dtype.kind == "f" and rtol > 0:
            same = np.isclose(a, b, rtol=rtol, atol=0.0, equal_nan=True)
        elif a.dtype.kind == "f":
            same = (a == b) | (np.isnan(a) & np.isnan(b))
        else:
            same = a == b
        bad = int(np.count_nonzero(~same))
        total += bad
        line = f"{key:32} {bad:7d} of {a.size:,} differ"
        if bad and key.endswith("/outcome"):
            moves = Counter(zip(b[~same].tolist(), a[~same].tolist(), strict=True))
            line += "  (before -> after: " + ", ".join(
                f"{x}->{y}: {n}" for (x, y), n in sorted(moves.items())) + ")"
        elif bad and a.dtype.kind == "f":
            both = ~same & np.isfinite(a) & np.isfinite(b)
            if np.any(both):
                rel = np.abs(a[both] - b[both]) / np.maximum(np.abs(b[both]), 1e-300)
                line += f"  (largest relative change {rel.max():.3g})"
        print(line)
    return total


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    what = parser.add_mutually_exclusive_group(required=True)
    what.add_argument("--save", metavar="NPZ", help="run and save the results")
    what.add_argument("--check", metavar="NPZ", help="run and compare with saved results")
    parser.add_argument("--scenarios", default=",".join(CASES))
    parser.add_argument("--laws", default=",".join(LAWS))
    parser.add_argument("--rtol", type=float, default=0.0,
                        help="relative tolerance of the float fields (default: exact)")
    args = parser.parse_args()
    got = run(args.scenarios.split(","), args.laws.split(","))
    if args.save:
        np.savez_compressed(args.save, **{k.replace("/", ":"): v for k, v in got.items()})
        print(f"saved {len(got)} arrays to {args.save}")
        return
    with np.load(args.check) as f:
        ref = {k.replace(":", "/"): f[k] for k in f.files}
    bad = compare(got, ref, args.rtol)
    print("identical" if bad == 0 else f"{bad} cells differ")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
