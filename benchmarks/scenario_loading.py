"""Scenario loading speed: ``python benchmarks/scenario_loading.py [--repeat N] [--assets DIR] [FOLDER ...]``.

Times ``load`` (parse, validate, read assets, start-penetration check) for every shipped
scenario and for any reference task folders given, and prints the median and the
10th/90th percentiles in milliseconds.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from hidex.scenario import load
from hidex.scenario.shipped import shipped_folder, shipped_names


def time_load(spec: str | Path, assets: Path | None, repeat: int) -> np.ndarray:
    load(spec, assets=assets)  # warm caches (imports, first mesh read)
    times = np.empty(repeat)
    for i in range(repeat):
        start = time.perf_counter()
        load(spec, assets=assets)
        times[i] = time.perf_counter() - start
    return times * 1e3


def _needs_assets(name: str) -> bool:
    return "${assets}" in (shipped_folder() / f"{name}.yaml").read_text()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folders", nargs="*", type=Path, help="reference task folders to time as well")
    parser.add_argument("--repeat", type=int, default=20)
    parser.add_argument("--assets", type=Path, help="folder for ${assets} (the YCB variants need it)")
    args = parser.parse_args()
    specs: list[str | Path] = [n for n in shipped_names() if args.assets or not _needs_assets(n)]
    specs += args.folders
    print(f"{'scenario':<40} {'median ms':>9} {'p10':>7} {'p90':>7}")
    for spec in specs:
        t = time_load(spec, args.assets, args.repeat)
        p10, p50, p90 = np.percentile(t, [10, 50, 90])
        print(f"{str(spec)[-40:]:<40} {p50:9.2f} {p10:7.2f} {p90:7.2f}")


if __name__ == "__main__":
    main()
