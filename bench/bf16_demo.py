"""The demo (`experiment=demo`) in fp32 and in bf16 (`precision=bf16`), seed by seed: what bf16 does to the
learning curve and to the update speed.

    .venv/bin/python bench/bf16_demo.py [--seeds 0-1]               # runs what has not finished, then the table
    .venv/bin/python bench/bf16_demo.py --seeds 0-1 --table-only    # bench/results/bf16_demo/README.md

Per seed: the final and peak evaluation return of each, the mean absolute gap between the two evaluation curves,
and each run's mean speed/updates_per_s (only comparable between runs that shared the machine alike).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from study import ROOT, Row, planned, read_metrics, run_rows, seeds_from  # noqa: E402

RESULTS = ROOT / "bench" / "results" / "bf16_demo"
COMMON = ["experiment=demo", "threads=1", "progress=false"]
PRECISIONS = ("fp32", "bf16")


def curve_and_speed(run_dir: Path) -> tuple[dict[int, float], float]:
    records = read_metrics(run_dir)
    returns = {r["step"]: r["metrics"]["eval/return"] for r in records if "eval/return" in r["metrics"]}
    speeds = [r["metrics"]["speed/updates_per_s"] for r in records if "speed/updates_per_s" in r["metrics"]]
    return returns, sum(speeds) / len(speeds) if speeds else float("nan")


def table(seeds: list[int]) -> str:
    lines = [
        "# The demo in fp32 and in bf16",
        "",
        f"`python -m platform {' '.join(COMMON)} seed=K precision=fp32|bf16` (`bench/bf16_demo.py`).",
        "",
        "| seed | fp32 run | bf16 run | fp32 final / peak | bf16 final / peak | mean abs gap of the eval curves "
        "| fp32 updates/s | bf16 updates/s |",
        "|---|---|---|---|---|---|---|---|",
    ]
    footer = [
        "",
        "A run's mean speed/updates_per_s depends on what else the machine ran: compare speeds only between runs "
        "made side by side.",
    ]
    for seed in seeds:
        (fp32_key, fp32_dir), (bf16_key, bf16_dir) = (
            planned([*COMMON, f"precision={p}", f"seed={seed}"]) for p in PRECISIONS
        )
        (fp32, fp32_speed), (bf16, bf16_speed) = curve_and_speed(fp32_dir), curve_and_speed(bf16_dir)
        steps = sorted(set(fp32) & set(bf16))
        if not steps:
            continue
        gap = sum(abs(fp32[t] - bf16[t]) for t in steps) / len(steps)
        end = steps[-1]
        lines.append(
            f"| {seed} | {fp32_key} | {bf16_key} | {fp32[end]:.0f} / {max(fp32.values()):.0f} | "
            f"{bf16[end]:.0f} / {max(bf16.values()):.0f} | {gap:.0f} | {fp32_speed:.1f} | {bf16_speed:.1f} |"
        )
    return "\n".join(lines + footer) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", default="0-1")
    parser.add_argument("--table-only", action="store_true")
    args = parser.parse_args()
    seeds = seeds_from(args.seeds)
    if not args.table_only:
        rows = [Row(p, f"precision={p}", [f"precision={p}"], seeds=max(seeds) + 1) for p in PRECISIONS]
        run_rows(rows, seeds, COMMON, ROOT / "bench" / "logs" / "bf16_demo.log")
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "README.md").write_text(table(seeds))
    print((RESULTS / "README.md").read_text())


if __name__ == "__main__":
    main()
