"""The report's files: the tables, findings.md (a verdict column per preset, the saturated runs, the figures)."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from platform.report.tables.table_6_1 import to_csv, to_latex, to_markdown
from platform.report.text import md_row, number
from platform.report.verdicts import CAVEAT
from platform.verdict import NO_RUNS

PRESET_NOTE = (
    "preset=thesis: each critic target computed once, when its item enters the buffer (the thesis's "
    "code). preset=standard: targets recomputed from the current target networks whenever a batch is "
    "sampled, with standard TD3's other choices (conf/preset/standard.yaml)."
)


def _verdicts_by_preset(findings_by_preset: Mapping[str, Sequence[Mapping]]) -> list[str]:
    """One row per finding, one verdict column per preset: does the claim survive the other targets?"""
    presets = list(findings_by_preset)
    lines = [
        md_row("ID", "Claim", "Kind", *(f"Verdict (preset={p})" for p in presets)),
        "|---" * (3 + len(presets)) + "|",
    ]
    for same_finding in zip(*findings_by_preset.values()):
        first = same_finding[0]
        lines.append(md_row(first["id"], first["claim"], first["kind"], *(f["verdict"] for f in same_finding)))
    return lines


def _finding_details(findings: Sequence[Mapping]) -> list[str]:
    """Estimates and reasons of one preset; one line instead of a table of n/a when nothing ran under it."""
    if findings and all(f["verdict"] == NO_RUNS for f in findings):
        return ["No finished runs."]
    lines = [md_row("ID", "Estimate", "CI", "P(improvement) [CI]", "Verdict", "Why"), "|---|---|---|---|---|---|"]
    lines += [
        md_row(
            f["id"],
            number(f["estimate"]),
            f"[{number(f['ci_low'])}, {number(f['ci_high'])}]",
            f"{number(f['p_improvement'], 2)} "
            f"[{number(f['p_improvement_ci_low'], 2)}, {number(f['p_improvement_ci_high'], 2)}]",
            f["verdict"],
            f["reason"],
        )
        for f in findings
    ]
    return lines


SATURATION_NOTE = (
    "Finished runs of the main table whose greedy policy ends saturated (float32 tanh exactly +-1, so no actor "
    "gradient: section 6.6); their cells' scores include them."
)


def _findings_markdown(
    findings_by_preset: Mapping[str, Sequence[Mapping]],
    figures: Sequence[Path],
    out_dir: Path,
    saturated: Sequence[str] = (),
) -> str:
    lines = [
        "# Findings of Table 6.1",
        "",
        CAVEAT,
        "",
        PRESET_NOTE,
        "",
        *_verdicts_by_preset(findings_by_preset),
        "",
        "Differences are in percentage points of the run score (mean of all evaluations); CIs are 95 % "
        "stratified-bootstrap percentile intervals (rliable); P(improvement) = P(a random a-run scores above a "
        "random b-run). profile_<ID>.png: each cell's performance profile, the fraction of its runs scoring above "
        "each score, with its CI band.",
    ]
    for preset, findings in findings_by_preset.items():
        lines += ["", f"## preset={preset}", "", *_finding_details(findings)]
    lines += ["", "## Saturated policies", "", SATURATION_NOTE, ""]
    lines += [f"- {line}" for line in saturated] or ["None of the finished runs."]
    if figures:
        lines += ["", "## Figures", ""]
        lines += [f"- [{Path(p).name}]({os.path.relpath(p, out_dir)})" for p in figures]
    return "\n".join(lines) + "\n"


def write_report(
    out_dir: str | Path,
    table: Sequence[Mapping],
    findings_by_preset: Mapping[str, Sequence[Mapping]],
    figures: Sequence[Path] = (),
    other_tables: Mapping[str, Sequence[Mapping]] | None = None,
    saturated: Sequence[str] = (),
    tables: str | None = None,
) -> dict[str, Path]:
    """table.md/.tex/.csv (the preset asked for), findings.md (a verdict column per preset, the `saturated`
    runs, links to the figures), table_<preset>.md/.csv for each of `other_tables` and tables.md (the sweep's
    other table kinds) if given; returns every file by name, figures too."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    texts = {
        "table.md": to_markdown(table),
        "table.tex": to_latex(table),
        "table.csv": to_csv(table),
        "findings.md": _findings_markdown(findings_by_preset, figures, out_dir, saturated),
    }
    if tables is not None:
        texts["tables.md"] = tables
    for preset, other in (other_tables or {}).items():
        texts[f"table_{preset}.md"], texts[f"table_{preset}.csv"] = to_markdown(other), to_csv(other)
    written = {}
    for name, text in texts.items():
        written[name] = out_dir / name
        written[name].write_text(text)
    return {**written, **{Path(p).name: Path(p) for p in figures}}
