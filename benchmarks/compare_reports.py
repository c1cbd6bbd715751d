"""Do two ``siro paper`` reports hold the same numbers? Every ``data/*.nc`` compared variable by variable.

Used to show that a change of code changes no result: run the study before and after
(``siro paper --out A``, ``siro paper --out B``) and ``python benchmarks/compare_reports.py A B``.
Prints each variable that differs with its largest absolute difference; exit 0 when
every variable of every file is identical (NaNs in the same places), 1 otherwise.
"""

from __future__ import annotations

import pathlib
import sys

import numpy as np
import xarray as xr


def differences(first: pathlib.Path, second: pathlib.Path) -> list[str]:
    """One line per file set mismatch or differing variable; empty when the reports agree."""
    names = sorted(p.name for p in (first / "data").glob("*.nc"))
    others = sorted(p.name for p in (second / "data").glob("*.nc"))
    if names != others:
        return [f"different data files: {sorted(set(names) ^ set(others))}"]
    found = []
    for name in names:
        with xr.open_dataset(first / "data" / name) as a, xr.open_dataset(second / "data" / name) as b:
            if set(a.variables) != set(b.variables):
                found.append(f"{name}: different variables {sorted(set(a.variables) ^ set(b.variables))}")
                continue
            for variable in a.variables:
                x, y = a[variable].values, b[variable].values
                numeric = x.dtype.kind in "fc"
                if x.shape == y.shape and np.array_equal(x, y, equal_nan=numeric):
                    continue
                gap = f"max |a - b| = {np.nanmax(np.abs(x - y)):.3g}" if numeric and x.shape == y.shape else "differs"
                found.append(f"{name}: {variable}: {gap}")
    return found


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print("usage: python benchmarks/compare_reports.py REPORT_A REPORT_B", file=sys.stderr)
        return 2
    first, second = map(pathlib.Path, argv)
    found = differences(first, second)
    print("\n".join(found) if found else f"identical: every variable of {len(list((first / 'data').glob('*.nc')))} "
          "data files")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
