"""The per-figure sweeps are slices of htd3_grid: the same rows, so their cells are Table 6.1's cells."""

from platform.sweep import SWEEPS_DIR, expand, keys_by_cell, load_sweep

import pytest
import yaml

FIGURE_SWEEPS = {  # sweep: (Table 6.1 rows, unique runs at 10 seeds)
    "default_grid": (["default (1-step TD)", "default (ada-step TD)"], 40),
    "as_grid": (["AS (1-step TD)", "AS (ada-step TD)"], 80),
    "bn_grid": (["BN (bottleneck size)", "BN (exploration)"], 70),  # |z| = 5 at p = 0 is BN (exploration) 0.0
    "htd3_only": (["H-TD3"], 50),
}


@pytest.mark.parametrize("name", FIGURE_SWEEPS)
def test_figure_sweep_rows_are_htd3_grid_rows(name):
    grid_rows = {row["label"]: row for row in yaml.safe_load((SWEEPS_DIR / "htd3_grid.yaml").read_text())["rows"]}
    sweep = load_sweep(name)
    labels, unique_runs = FIGURE_SWEEPS[name]
    assert [row["label"] for row in sweep["rows"]] == labels
    assert all(row == grid_rows[row["label"]] for row in sweep["rows"])
    assert (sweep["budget"], sweep["seeds"]) == ("thesis", 10)
    runs = expand(sweep, [])
    assert len(runs) == unique_runs
    assert all(len(keys) == 10 for keys in keys_by_cell(runs).values())
