"""The per-figure sweeps are slices of htd3_grid: the same rows, so their cells are Table 6.1's cells."""

import subprocess
from platform.build import ConfigError
from platform.sweep import SWEEPS_DIR, expand, keys_by_cell, load_sweep
from platform.sweep_schema import check_sweep

import pytest
import yaml

from conftest import ROOT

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


@pytest.mark.parametrize("path", sorted(SWEEPS_DIR.rglob("*.yaml")), ids=lambda path: str(path.relative_to(SWEEPS_DIR)))
def test_every_sweep_file_meets_its_schema(path):
    check_sweep(yaml.safe_load(path.read_text()), path)


GRID = """
name: tiny
kind: grid
budget: smoke
seeds: 2
metric: eval/success
rows:
  - {label: default, base: [agent=td3], param: exploration.p_explore, values: [0.1]}
findings:
  - {id: F1, claim: c, kind: greater, a: {row: default, value: 0.1}, b: {row: default, value: 0.1}}
"""


@pytest.mark.parametrize(
    "edit, line",
    [
        (("seeds: 2", "seedz: 2"), "seedz: unknown key (known: name, kind, budget, seeds, metric, "),
        (("seeds: 2", "seeds: two"), "seeds: expected int, got str 'two'"),
        (("seeds: 2", "seeds: true"), "seeds: expected int, got bool True"),
        (("seeds: 2\n", ""), "seeds: missing"),
        (("values: [0.1]", "value: [0.1]"), "rows[0].value: unknown key (known: label, base, param, values, "),
        (("base: [agent=td3]", "base: agent=td3"), "rows[0].base: expected list, got str 'agent=td3'"),
        (("kind: greater", "kind: bigger"), "findings[0].kind: expected one of greater, not_greater, equivalent"),
        (("b: {row: default, value: 0.1}", "b: {row: default}"), "findings[0].b.value: missing"),
        (("metric: eval/success", "metric: eval/return"), "metric: expected one of eval/success, eval/success_final"),
    ],
)
def test_a_bad_sweep_file_is_one_line_naming_the_file_and_key(tmp_path, edit, line):
    check_sweep(yaml.safe_load(GRID), tmp_path / "tiny.yaml")  # the unedited file is valid
    with pytest.raises(ConfigError) as error:
        check_sweep(yaml.safe_load(GRID.replace(*edit)), tmp_path / "tiny.yaml")
    message = str(error.value)
    assert message.startswith(f"{tmp_path / 'tiny.yaml'}: {line}") and "\n" not in message


def test_optuna_and_encoder_sweeps_have_their_own_keys(tmp_path):
    optuna = yaml.safe_load((SWEEPS_DIR / "smoke_optuna.yaml").read_text())
    optuna["space"]["exploration.p_explore"]["hi"] = 1.0
    with pytest.raises(ConfigError, match=r"space\.exploration\.p_explore\.hi: unknown key"):
        check_sweep(optuna, tmp_path / "o.yaml")
    encoders = yaml.safe_load((SWEEPS_DIR / "ch3_fig_3_4_smoke.yaml").read_text())
    encoders["d_z"] = [1, "8"]
    with pytest.raises(ConfigError, match=r"o\.yaml: d_z\[1\]: expected int, got str '8'"):
        check_sweep(encoders, tmp_path / "o.yaml")


@pytest.mark.e2e
def test_the_cli_refuses_a_bad_sweep_file_before_any_run(tmp_path, cli):
    """sweep=NAME reads sweeps/NAME.yaml; a file the schema refuses stops the sweep with one config error line."""
    bad = SWEEPS_DIR / "_schema_test_bad.yaml"
    bad.write_text(GRID.replace("seeds: 2", "seeds: 2\nseed_count: 3"))
    try:
        out = subprocess.run(
            cli("sweep=_schema_test_bad"),
            cwd=ROOT,
            capture_output=True,
            text=True,
        )
    finally:
        bad.unlink()
    assert out.returncode == 2
    assert out.stderr.strip().splitlines() == [f"config error: {bad}: seed_count: unknown key (known: {KNOWN})"]
    assert not (tmp_path / "runs").exists()


KNOWN = "name, kind, budget, seeds, metric, thesis_table, records, rows, tables, findings"


FAMILY_SWEEPS = sorted(
    path for path in SWEEPS_DIR.rglob("*.yaml") if "family" in (yaml.safe_load(path.read_text()) or {})
)


@pytest.mark.parametrize("path", FAMILY_SWEEPS, ids=lambda path: str(path.relative_to(SWEEPS_DIR)))
def test_every_family_sweep_composes_and_validates_every_run(path, tmp_path):
    """What the schema cannot see: each run's composed config builds (a wrong value for a key, a key the family's
    config does not have), as `plan` checks it before anything runs."""
    from platform.sweep_kinds import module_of

    sweep = load_sweep(str(path.relative_to(SWEEPS_DIR).with_suffix("")))
    plan = module_of(sweep).plan(sweep, [f"output_dir={tmp_path}/runs", f"tracking.uri=sqlite:///{tmp_path}/m.db"])
    assert plan.runs > 0 and plan.finished == 0
