"""The report of the two-arm sweeps (sections 3.3.6-3.4.3): Figs. 3.6-3.11, their table and the findings' verdicts.

Its input is what the finished jobs recorded, `Results`: per (architecture, panel), per (seed, d_z), the readout
errors r_<target> of `components.encoders.realistic.TARGETS`, the frame errors of the left and right halves and
their map (and option 2's pretrained floor). A sweep whose panels differ in the number of training frames also
gets `size_curve.png`: each readout against that number, which is how the figures' dataset size was chosen.

The findings are data in the sweep file, with their thresholds, in two kinds (both judged at every d_z >= `d_z_min`,
for each listed architecture, in each panel or in `panel` alone):
- `readout_bound`: the mean over repetitions of `metric` stays `above` (or `below`) a value;
- `readout_order`: the mean of `lower` is below the mean of `higher` (e.g. r_pos_r below r_pos_l).
Holds where the mean meets the rule at every d_z; contradicted where at some d_z every repetition breaks it;
inconclusive otherwise.
"""

from __future__ import annotations

from pathlib import Path
from platform.config import ConfigError
from platform.verdict import CONTRADICTED, HOLDS, INCONCLUSIVE, NO_RUNS

import numpy as np
from omegaconf import DictConfig, OmegaConf

Results = dict[tuple[str, str], dict[tuple[int, int], dict]]  # (arch, panel) -> (seed, d_z) -> result

# Fig. 3.6's legend: blue right arm, red left; solid in both modalities, dashed in one, dotted in none (Fig. 3.3).
READOUT_STYLE = {
    "pos_r": ("blue", "-"),
    "ee_r": ("blue", "-"),
    "vel_r": ("blue", "--"),
    "pos_l": ("red", "--"),
    "ee_l": ("red", "--"),
    "vel_l": ("red", ":"),
}
MARKERS = {"pos": "o", "vel": "s", "ee": "^"}
# Each option's figures (section 3.4.3): readouts, frame error by half, error maps.
OPTION_FIGURES = {
    "conv": ("option 1", "fig_3_6.png", "fig_3_8.png", "fig_3_10.png"),
    "pretrained": ("option 2", "fig_3_7.png", "fig_3_9.png", "fig_3_11.png"),
}
HALVES = (("left", "red"), ("right", "blue"))


def scene_of(data: DictConfig) -> tuple[float, float, float, bool]:
    """What a panel's frames are, but for their number: the camera (distance m, height m, fovy deg), as
    `components.encoders.realistic.two_arms_data` takes it, and whether they are z-scored (not the thesis's)."""
    return float(data.camera_distance), float(data.camera_height), float(data.fovy), bool(data.standardize_frames)


def d_zs_of(cell: dict[tuple[int, int], dict]) -> list[int]:
    return sorted({d_z for _, d_z in cell})


def values(cell: dict[tuple[int, int], dict], name: str, d_z: int) -> np.ndarray:
    """`name` at `d_z`, one value per repetition."""
    return np.array([result[name] for (_, d), result in sorted(cell.items()) if d == d_z])


def judged_cells(finding: dict, results: Results) -> list[tuple[str, str]]:
    archs = finding.get("architectures", [finding.get("architecture")])
    return [(a, p) for (a, p) in results if a in archs and finding.get("panel", p) == p]


def margins(finding: dict, cell: dict) -> dict[int, np.ndarray]:
    """Per d_z >= d_z_min, per repetition: how far the rule is met (> 0 where it is)."""
    if finding["kind"] == "readout_bound":
        name = finding["metric"]
        if "above" in finding:
            return {
                d: values(cell, name, d) - finding["above"] for d in d_zs_of(cell) if d >= finding.get("d_z_min", 0)
            }
        return {d: finding["below"] - values(cell, name, d) for d in d_zs_of(cell) if d >= finding.get("d_z_min", 0)}
    return {
        d: values(cell, finding["higher"], d) - values(cell, finding["lower"], d)
        for d in d_zs_of(cell)
        if d >= finding.get("d_z_min", 0)
    }


def rule_text(finding: dict) -> str:
    if finding["kind"] == "readout_bound":
        side = f"> {finding['above']}" if "above" in finding else f"< {finding['below']}"
        return f"{finding['metric']} {side}"
    return f"{finding['lower']} < {finding['higher']}"


def evaluate(finding: dict, results: Results) -> dict:
    """The finding's verdict over its cells (module docstring), with the per-d_z means as evidence."""
    if finding["kind"] not in ("readout_bound", "readout_order"):
        raise ConfigError(
            f"findings.{finding['id']}.kind: unknown {finding['kind']!r} (kinds: readout_bound, readout_order)"
        )
    cells = judged_cells(finding, results)
    if not cells:
        return {**finding, "verdict": NO_RUNS, "reason": "no finished run"}
    verdict, reasons = HOLDS, []
    for arch, panel in cells:
        per_d_z = margins(finding, results[(arch, panel)])
        if any((m <= 0).all() for m in per_d_z.values()):
            verdict = CONTRADICTED
        elif any(m.mean() <= 0 for m in per_d_z.values()) and verdict == HOLDS:
            verdict = INCONCLUSIVE
        met = sum(m.mean() > 0 for m in per_d_z.values())
        shown = ", ".join(f"{d}: {m.mean():+.3f}" for d, m in per_d_z.items())
        reasons.append(f"{arch} {panel}: met at {met}/{len(per_d_z)} d_z (margin by d_z {shown})")
    reason = f"rule {rule_text(finding)} at d_z >= {finding.get('d_z_min', 0)}; " + "; ".join(reasons)
    return {**finding, "verdict": verdict, "reason": reason}


def per_panel(finding: dict, panels: list[str], results: Results) -> list[dict]:
    """The finding judged in its `panel`, or in each panel apart where the sweep has several (a size curve's)."""
    if "panel" in finding or len(panels) == 1:
        return [evaluate(finding, results)]
    return [evaluate({**finding, "id": f"{finding['id']} ({p})", "panel": p}, results) for p in panels]


def cell_figures(
    results: Results, archs: list[str], panel: str, option: str, names: tuple[str, str, str], out_dir: Path
) -> dict[str, Path]:
    """One panel's Figs. 3.6/3.7 (readouts), 3.8/3.9 (frame error by half, option 2's floor dashed), 3.10/3.11
    (error maps): mean +- std over repetitions against d_z, one column per architecture."""
    # matplotlib only when a figure is drawn
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    archs = [a for a in archs if (a, panel) in results]
    files: dict[str, Path] = {}

    def per_architecture(name: str, height: float, title: str, lines: list[tuple[str, str, dict]]) -> None:
        fig = Figure(figsize=(4.5 * max(len(archs), 1), height), layout="constrained")
        FigureCanvasAgg(fig)
        for i, arch in enumerate(archs):
            cell, ax = results[(arch, panel)], fig.add_subplot(1, len(archs), i + 1)
            x = np.array(d_zs_of(cell))
            for metric, colour, options in lines:
                series = [values(cell, metric, d) for d in x]
                mean, std = np.array([s.mean() for s in series]), np.array([s.std() for s in series])
                ax.plot(x, mean, color=colour, **options)
                ax.fill_between(x, mean - std, mean + std, color=colour, alpha=0.15, linewidth=0)
            ax.set_title(f"{arch}: {title}", fontsize=9)
            ax.set_xlabel("d_z")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
        files[name] = out_dir / name
        fig.savefig(files[name], dpi=110)

    readouts, halves, maps = names
    per_architecture(
        readouts,
        3.4,
        f"readout errors ({option})",
        [
            (f"r_{n}", colour, {"linestyle": style, "marker": MARKERS[n.split("_")[0]], "markersize": 3, "label": n})
            for n, (colour, style) in READOUT_STYLE.items()
        ],
    )
    floors = [
        (f"pretrained_frame_{half}", colour, {"linestyle": "--", "label": f"{half} half, pretrained autoencoder"})
        for half, colour in HALVES
        if all(f"pretrained_frame_{half}" in r for a in archs for r in results[(a, panel)].values())
    ]
    per_architecture(
        halves,
        3.2,
        f"frame reconstruction MSE ({option})",
        [(f"frame_{half}", colour, {"label": f"{half} half"}) for half, colour in HALVES] + floors,
    )
    d_zs = sorted({d for a in archs for d in d_zs_of(results[(a, panel)])})
    fig = Figure(figsize=(1.9 * max(len(d_zs), 1), 1.3 * max(len(archs), 1) + 0.4), layout="constrained")
    FigureCanvasAgg(fig)
    for i, arch in enumerate(archs):
        for j, d_z in enumerate(d_zs):
            ax = fig.add_subplot(len(archs), len(d_zs), i * len(d_zs) + j + 1)
            error_maps = [np.array(r["error_map"]) for (_, d), r in results[(arch, panel)].items() if d == d_z]
            image = ax.imshow(np.mean(error_maps, axis=0), cmap="viridis", vmin=0)
            ax.set_title(f"{arch}, d_z={d_z}", fontsize=7)
            ax.axis("off")
    if archs:
        fig.colorbar(image, ax=fig.axes, shrink=0.7)
    files[maps] = out_dir / maps
    fig.savefig(files[maps], dpi=110)
    return files


def size_curve(results: Results, sizes: dict[str, int], scenes: dict[str, tuple], archs: list[str], path: Path) -> Path:
    """Each readout error against the number of training frames (log scale), one panel per (scene, architecture,
    d_z): a row per scene (`scene_of`: camera, z-scored or not) among the sweep's panels."""
    # matplotlib only when a figure is drawn
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    pairs = [
        (a, d) for a in archs for d in sorted({d for (aa, _), c in results.items() if aa == a for d in d_zs_of(c)})
    ]
    rows = sorted({scenes[p] for (_, p) in results})
    fig = Figure(figsize=(3.6 * max(len(pairs), 1), 3.2 * len(rows)), layout="constrained")
    FigureCanvasAgg(fig)
    for row, scene in enumerate(rows):
        for i, (arch, d_z) in enumerate(pairs):
            ax = fig.add_subplot(len(rows), len(pairs), row * len(pairs) + i + 1)
            panels = sorted((p for (a, p) in results if a == arch and scenes[p] == scene), key=sizes.get)
            x = [sizes[p] for p in panels]
            for n, (colour, style) in READOUT_STYLE.items():
                mean = [values(results[(arch, p)], f"r_{n}", d_z).mean() for p in panels]
                marker = MARKERS[n.split("_")[0]]
                ax.plot(x, mean, color=colour, linestyle=style, marker=marker, markersize=3, label=n)
            ax.axhline(1.0, color="grey", linewidth=0.8)
            ax.set_xscale("log")
            distance, height, fovy, z_scored = scene
            frames = ", z-scored frames" if z_scored else ""
            ax.set_title(f"{arch}, d_z={d_z}, camera {distance:g} m, {fovy:g} deg{frames}", fontsize=8)
            ax.set_xlabel("training frames")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    return path


def report(
    sweep: dict, findings: list[dict], results: Results, configs: dict[str, DictConfig], out_dir: Path
) -> dict[str, Path]:
    """The figures of each panel (names prefixed by the panel where there are several), the size curve where the
    panels differ in training frames, and findings.md: each finding beside the thesis, then the readout and frame
    errors per (architecture, panel, d_z). `findings` are the sweep's (its own or those it refers to); `configs`
    is each panel's job config (the data and budget shown)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    archs, panels = list(sweep["architectures"]), [p["label"] for p in sweep["panels"]]
    files: dict[str, Path] = {}
    for panel in panels:
        if panel not in configs or not any((a, panel) in results for a in archs):
            continue
        option, *names = OPTION_FIGURES[configs[panel].encoders_data.vision]
        prefix = "" if len(panels) == 1 else panel.replace(" ", "_") + "_"
        files |= cell_figures(results, archs, panel, option, tuple(prefix + n for n in names), out_dir)
    sizes = {p: int(cfg.encoders_data.size) for p, cfg in configs.items()}
    scenes = {p: scene_of(cfg.encoders_data) for p, cfg in configs.items()}
    if len(set(sizes.values())) > 1 and results:
        files["size_curve.png"] = size_curve(results, sizes, scenes, archs, out_dir / "size_curve.png")

    first = next(iter(configs.values()))
    schedule = first.encoders_training
    datas = [OmegaConf.to_container(cfg.encoders_data) for cfg in configs.values()]
    varying = [key for key in datas[0] if len({str(d.get(key)) for d in datas}) > 1]
    lines = [
        f"# {sweep.get('title', sweep['name'])}",
        "",
        f"Budget: {schedule.batches} batches of {schedule.batch_size} per network (thesis: 2500 of 128), "
        f"{first.repetitions} repetition(s); data {datas[0]}"
        + (f" ({', '.join(varying)} per panel)" if varying else "")
        + ".",
        "",
        "| finding | thesis (section 3.4.3) | verdict | evidence |",
        "|---|---|---|---|",
    ]
    for finding in findings:
        for judged in per_panel(finding, panels, results):
            lines.append(f"| {judged['id']} | {judged['claim']} | {judged['verdict']} | {judged['reason']} |")
    lines += [
        "",
        "| architecture | panel | d_z | "
        + " | ".join(f"r_{n}" for n in READOUT_STYLE)
        + " | frame left | frame right |",
        "|---" * (5 + len(READOUT_STYLE)) + "|",
    ]
    for (arch, panel), cell in sorted(results.items(), key=lambda item: (item[0][0], panels.index(item[0][1]))):
        for d_z in d_zs_of(cell):
            texts = [f"{values(cell, f'r_{n}', d_z).mean():.3f}" for n in READOUT_STYLE]
            texts += [f"{values(cell, f'frame_{half}', d_z).mean():.4f}" for half, _ in HALVES]
            lines.append(f"| {arch} | {panel} | {d_z} | " + " | ".join(texts) + " |")
    files["findings.md"] = out_dir / "findings.md"
    files["findings.md"].write_text("\n".join(lines) + "\n")
    return files
