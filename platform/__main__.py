"""`python -m platform`: one run (the Hydra app), Hydra multiruns, the sweep commands (plan, run, status, report),
`render`, `list`, `help`, and one run of another experiment family (`python -m platform encoders ...`).

Every command checks its whole input before it acts: bad input is one `config error:` line and exit code 2
(platform/config.py), before any run directory, MLflow run or store exists.
"""

from __future__ import annotations

import logging
import os
import re
import sys
import textwrap
from pathlib import Path

os.environ.setdefault("RL_LOGGING_LEVEL", "WARNING")  # TorchRL logs every storage initialisation at INFO
os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering on the CPU
# Hydra's job logging prints INFO to stdout: PyOpenGL's "No OpenGL_accelerate module loaded" and dm_control's
# (absl) "MUJOCO_GL=egl, attempting to import ..." and "MuJoCo library version is: ..." are start-up noise.
for _noisy in ("OpenGL", "absl"):
    logging.getLogger(_noisy).setLevel(logging.WARNING)

from platform import config, families, sweep_kinds  # noqa: E402
from platform.build import check_run_keys, validate  # noqa: E402
from platform.config import ConfigError, config_errors  # noqa: E402
from platform.paths import CONFIG_DIR  # noqa: E402
from platform.sweep import load_sweep, sweep_names  # noqa: E402

import hydra  # noqa: E402
import yaml  # noqa: E402
from omegaconf import DictConfig  # noqa: E402

COMMANDS = {  # every command, its usage and what it does: `help` and `--help` print these
    "run": ("python -m platform [GROUP=CHOICE ...] [k=v ...]", "one run, e.g. agent=htd3 seed=3 budget=smoke"),
    "multirun": ("python -m platform -m seed=0,1,2 [k=v ...]", "Hydra multirun: runs one after another here"),
    "plan": ("python -m platform plan sweep=NAME [k=v ...]", "a sweep's cells, runs, budget, done, core-hours"),
    "sweep": ("python -m platform sweep=NAME [k=v ...]", "every run of sweeps/NAME.yaml not finished yet"),
    "status": ("python -m platform status sweep=NAME [k=v ...]", "per cell: finished, running, failed, missing; ETA"),
    "report": ("python -m platform report sweep=NAME [k=v ...]", "the sweep's table beside the thesis's; figures"),
    "render": ("python -m platform render run=RUN_DIR [k=v ...]", "evaluation episodes of a saved agent as a video"),
    "encoders": ("python -m platform encoders [k=v ...]", "one job of Chapter 3's encoders"),
    "list": ("python -m platform list", "every config group, its choices, what each builds"),
    "cfg": ("python -m platform --cfg job [k=v ...]", "a run's composed config (with sweep=NAME: its plan)"),
    "help": ("python -m platform help [COMMAND]", "this, or one command's options (also: COMMAND --help)"),
}

COMMAND_HELP = {  # more than the one line, for `help COMMAND` and `COMMAND --help`
    "plan": (
        "The sweep's cells with their runs (seeds) and finished runs, the budget per run, and an estimate in\n"
        "core-hours from measured costs: the sweep's finished runs, else the speed benchmark\n"
        "(bench/results/speed.json). Reads the MLflow store if there is one; creates nothing.\n"
        "  any run override (budget=quick, seeds=2, launcher=slurm) previews the sweep with it"
    ),
    "sweep": (
        "Runs every run of sweeps/NAME.yaml (NAME may be a path under sweeps/, e.g. studies/failure_rate) that has\n"
        "not finished, then writes the report. Preview it first with: plan sweep=NAME.\n"
        "  launcher=local|submitit_local|slurm  where the runs run (launcher.workers=2: two at once here)\n"
        "  seeds=N, n_trials=N, metric=...      change the sweep itself; any other key=value applies to every run\n"
        "  allow_long=true                      start a local sweep estimated at over a day of this machine,\n"
        "                                       which otherwise refuses with one line naming the alternatives"
    ),
    "status": (
        "Per cell of the sweep: finished, running, failed and missing runs, and an ETA from the finished runs'\n"
        "durations; which runs' policies are saturated. Reads the MLflow store; without one it says so and\n"
        "creates nothing. Takes the overrides the sweep was run with (seeds=N, budget=..., tracking.uri=...)."
    ),
    "report": (
        "The sweep's table beside the thesis's, each finding's verdict and the figures, from MLflow, written to\n"
        "<output_dir>/<sweep>/_report/ and logged to the sweep's parent run. Without a store: one line, exit 2."
    ),
    "render": (
        "  run=RUN_DIR                 a run directory (runs/<experiment>/<run key>)\n"
        "  episodes=4                  worlds filmed, one episode each\n"
        "  checkpoint=final|latest     the final agent, or the last checkpoint of an unfinished run\n"
        "  out=FILE, steps=N           where to write the video; stop after N control steps"
    ),
    "list": "Every config group of a run and of the encoders family, each choice and what it builds.",
    "cfg": "--cfg job prints a run's composed config (Hydra); --cfg job sweep=NAME prints the sweep's plan.",
}

# Hydra flags that print instead of running (a launcher override does no harm there) and the flags that take a
# value; a single run's other arguments are overrides.
HYDRA_INFO_FLAGS = ("--cfg", "-c", "--help", "-h", "--hydra-help", "--info", "-i", "--resolve", "--shell-completion")
HYDRA_VALUE_FLAGS = ("--cfg", "-c", "--package", "-p", "--config-path", "-cp", "--config-name", "-cn", "-cd")
CFG_PARTS = ("job", "hydra", "all")


def usage() -> str:
    width = max(len(form) for form, _ in COMMANDS.values()) + 2
    lines = ["usage (from the repository root; hrl-platform COMMAND runs from anywhere):", ""]
    lines += [f"  {form:<{width}} {what}" for form, what in COMMANDS.values()]
    lines += [
        "",
        "Results: runs/<experiment>/<run key>/ and MLflow (mlflow.db; the closing lines of a run or sweep say how to",
        "open it). python -m platform --help adds every config group's choices and the sweeps.",
    ]
    return "\n".join(lines) + "\n"


def first_comment(path: Path) -> str:
    """What a config file is, in its own words: its first comment sentence."""
    words = []
    for line in path.read_text().splitlines():
        if not line.startswith("#"):
            break
        if "@package" not in line:
            words.append(line.lstrip("# ").strip())
    text = " ".join(words)
    # a sentence ends at a full stop before a capital letter: not in "Fig. 4.1", "et al. 2018" or "e.g. x"
    sentence = re.split(r"\.\s+(?=[A-Z])", text)[0].rstrip(".")
    return sentence if len(sentence) <= 100 else sentence[:97] + "..."


def group_kind(group: str) -> str | None:
    """The registry kind a config group's choices build (None for budget, preset, launcher, experiment)."""
    from components.registry import KINDS  # the registry imports no component until one is asked for

    groups = {name: kind for _, family in family_modules() for name, kind in family.GROUPS.items()}
    kind = groups.get(group, group)
    return kind if kind in KINDS else None


def list_components() -> None:
    """Every config group of a run and of each family, every choice, and the registered component it builds."""
    from components.registry import get  # importing the components imports torch: only here

    sections = [("config", "a run"), *((f.CONFIG_NAME, f"{name}") for name, f in family_modules())]
    composed = {group for config_name, _ in sections for group in config.config_groups(config_name)}
    # A component's group on disk that no command composes yet (Chapter 4's intrinsic rewards) is listed too.
    not_composed = sorted({path.name for path in Path(CONFIG_DIR).iterdir() if path.is_dir()} - composed)
    for config_name, title in [*sections, (None, None)]:
        groups = config.config_groups(config_name) if config_name else not_composed
        if not groups:
            continue
        heading = "GROUP=CHOICE" if config_name in (None, "config") else f"{title} GROUP=CHOICE"
        print(
            f"# groups of {title} (python -m platform {heading})"
            if config_name
            else "# groups that no command composes yet (their components build from Python)"
        )
        for group in groups:
            kind = group_kind(group)
            for choice in config.group_choices(group):
                path = Path(CONFIG_DIR) / group / f"{choice}.yaml"
                line = f"{group:<18} {choice:<20} {first_comment(path)}"
                name = (yaml.safe_load(path.read_text()) or {}).get("name") if kind else None
                if kind and name:
                    entry = get(kind, name)
                    base = entry.torchrl_base
                    torchrl = f"; {entry.builds.__name__}: torchrl {base.__name__}" if base else ""
                    line += f" [{kind} {name}{torchrl}]"
                print(line)


def family_modules():
    return [(name, families.get(name)) for name in families.FAMILIES]


def full_help() -> str:
    """`--help`: the commands, then every group and its choices (run groups, then each family's), and the sweeps."""
    lines = [usage().rstrip("\n"), ""]
    for config_name, title in (("config", "run groups (GROUP=CHOICE)"), ("encoders", "encoders groups")):
        lines.append(f"{title}:" if config_name == "config" else f"{title} (python -m platform encoders GROUP=CHOICE):")
        for group in config.config_groups(config_name):
            lines.append(f"  {group:<18} {', '.join(config.group_choices(group))}")
    groups = config.config_groups()
    keys = ", ".join(str(key) for key in config.compose_run([]) if key not in groups)
    lines += ["", textwrap.fill(f"run keys: {keys}", 116, subsequent_indent="  "), ""]
    lines += [textwrap.fill(f"sweeps (sweep=NAME): {', '.join(sweep_names())}", 116, subsequent_indent="  ")]
    return "\n".join(lines) + "\n"


def command_help(command: str) -> str:
    form, what = COMMANDS[command]
    more = COMMAND_HELP.get(command)
    return f"usage: {form}\n  {what}\n" + (f"\n{more}\n" if more else "")


@hydra.main(version_base="1.3", config_path=CONFIG_DIR, config_name="config")
def app(cfg: DictConfig) -> dict | None:
    from platform.run import check_extension, closing_lines, run_identity, seed_configs  # torch
    from platform.train import run_lockstep  # torch and the components: for a run only

    with config_errors():
        validate(cfg)
        check_extension(cfg)
    configs = seed_configs(cfg)  # seeds_per_process=K: seeds s .. s+K-1, trained together (K = 1: this run)
    with config_errors():  # found once the run directory is known, e.g. a checkpoint that does not load
        summaries = run_lockstep(configs, [None] * len(configs))
    uri = config.tracking_uri(cfg)
    for seeded, summary in zip(configs, summaries):
        print(" ".join(f"{k}={v:.3f}" if isinstance(v, float) else f"{k}={v}" for k, v in summary.items()))
        print(closing_lines(seeded, summary, run_identity(seeded)[1], uri))
    return summaries[0]


def split_hydra_flags(args: list[str]) -> tuple[list[str], list[str]]:
    """(Hydra flags with their values, overrides) of a single run's command line."""
    flags, overrides, args = [], [], list(args)
    while args:
        arg = args.pop(0)
        if arg.startswith("-"):
            flags.append(arg)
            if arg in HYDRA_VALUE_FLAGS and args:
                flags.append(args.pop(0))
        else:
            overrides.append(arg)
    return flags, overrides


def check_single_run(args: list[str]) -> None:
    """Compose and check a single run's overrides before Hydra's app does, so that an unknown group, choice or key
    and a wrong run-level type are one `config error:` line. A multirun's jobs (`-m seed=0,1`) are each composed
    and validated in full first: Hydra writes multirun/ and starts job 0 before the app sees job 1."""
    flags, overrides = split_hydra_flags(args)
    with config_errors(overrides):
        if "--cfg" in flags or "-c" in flags:
            part = flags[flags.index("--cfg" if "--cfg" in flags else "-c") + 1 :][:1]
            if part[0:1] == [] or part[0] not in CFG_PARTS:
                raise ConfigError(f"--cfg: expected one of {', '.join(CFG_PARTS)}, got {' '.join(part) or 'nothing'}")
        multirun = "-m" in flags or "--multirun" in flags
        jobs = multirun_jobs(overrides) if multirun else [overrides]
        composed = [config.compose_run(job) for job in jobs]  # an unknown group, choice or key first
        if not any(flag in HYDRA_INFO_FLAGS for flag in flags):
            check_single_run_launcher(overrides)
        for cfg in composed:
            if multirun:
                validate(cfg)  # every job in full: Hydra has written multirun/ before the app sees the second
            else:
                check_run_keys(cfg)  # the app validates the rest before the run directory exists


def multirun_jobs(overrides: list[str]) -> list[list[str]]:
    """The overrides of each job of a Hydra multirun (`seed=0,1 agent=td3,as`: four jobs), as Hydra's basic
    sweeper splits them."""
    # Hydra's own splitting, so that the jobs checked are the jobs it launches.
    from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
    from hydra.core.override_parser.overrides_parser import OverridesParser

    parsed = OverridesParser.create().parse_overrides(overrides)
    return [job for batch in BasicSweeper.split_arguments(parsed, None) for job in batch]


def check_single_run_launcher(overrides: list[str]) -> None:
    """`launcher` chooses where a sweep's runs run; a single run or a Hydra multirun runs in this process,
    so a launcher override there is a one-line error instead of being ignored."""
    given = [o for o in overrides if o.lstrip("+~").partition("=")[0].split(".")[0] == "launcher"]
    given = [o for o in given if o != "launcher=local"]
    if given:
        raise ConfigError(
            f"launcher: {given[0]!r} applies to sweeps only (python -m platform sweep=NAME {given[0]}); "
            "a single run or -m runs in this process"
        )


def sweep_command(command: str, args: list[str]) -> None:
    """`plan`, `status` and `report` of a sweep, and running it (`sweep=NAME ...`), each through its kind's module."""
    names = [a.partition("=")[2] for a in args if a.startswith("sweep=")]
    allow = [a.partition("=")[2] for a in args if a.startswith("allow_long=")]
    rest = [a for a in args if not a.startswith(("sweep=", "allow_long="))]
    with config_errors(rest):
        if len(names) != 1 or not names[0]:
            raise ConfigError(f"sweep: {command} takes one sweep=NAME, e.g. sweep=smoke_grid (got {len(names)})")
        if any(a.startswith("-") for a in rest):
            flag = next(a for a in rest if a.startswith("-"))
            raise ConfigError(f"{flag}: not an option of a sweep (plan sweep=NAME previews it; -m is for single runs)")
        if allow and (command != "run" or allow[-1] not in ("true", "false")):
            raise ConfigError(f"allow_long: takes true or false, when running a sweep; got {allow[-1]!r}")
        sweep = load_sweep(names[0])
        kind = sweep_kinds.module_of(sweep)
        if command == "plan":
            print(sweep_kinds.format_plan(kind.plan(sweep, rest)))
        elif command == "status":
            print(kind.status(sweep, rest))
        elif command == "report":
            kind.report(sweep, rest)
        else:
            refusal = sweep_kinds.too_long(kind.plan(sweep, rest), allowed=allow[-1:] == ["true"])
            if refusal:
                raise ConfigError(refusal)
            if any(kind.run_sweep(sweep, rest)):
                sys.exit(1)  # the failed runs were listed; re-running the sweep retries them


def render_command(args: list[str]) -> None:
    """`render run=DIR ...`: a video of a saved agent (platform/render.py); bad input is one config error line."""
    from platform import render  # MuJoCo, torch: only for this command

    with config_errors():
        render.main(args)


def wants_help(args: list[str]) -> bool:
    return any(a in ("--help", "-h") for a in args)


def main() -> None:
    args = sys.argv[1:]
    command = args[0] if args and "=" not in args[0] and not args[0].startswith("-") else None
    known = {"help", "list", "plan", "status", "report", "render", *families.FAMILIES}
    if command is not None and command not in known:
        config.config_error_exit(f"{command}: not a command ({config.did_you_mean(command, sorted(known))}see: help)")
    rest = args[1:] if command else args
    if command == "help":
        topic = rest[0] if rest else None
        if topic is not None and topic not in COMMANDS:
            config.config_error_exit(
                f"help: no command {topic!r} ({config.did_you_mean(topic, list(COMMANDS))}see: help)"
            )
        print(command_help(topic) if topic else usage(), end="")
    elif command in families.FAMILIES:
        families.get(command).main(rest)  # another experiment family's single run (its own --help)
    elif command and wants_help(rest):
        print(command_help(command), end="")
    elif command == "list":
        if rest:
            config.config_error_exit(f"list: takes no arguments, got {' '.join(rest)}")
        list_components()
    elif command == "render":
        render_command(rest)
    elif command in ("plan", "status", "report"):
        sweep_command(command, rest)
    elif wants_help(args):
        print(full_help() if not any(a.startswith("sweep=") for a in args) else command_help("sweep"), end="")
    elif any(a.startswith("sweep=") for a in args):
        flags, overrides = split_hydra_flags(args)
        if flags[:1] in (["--cfg"], ["-c"]):
            if flags[1:2] != ["job"] or len(flags) > 2:
                config.config_error_exit(
                    f"{' '.join(flags)}: a sweep has no Hydra config of its own; "
                    "--cfg job sweep=NAME (or plan sweep=NAME) previews it"
                )
            sweep_command("plan", overrides)
        else:
            sweep_command("run", args)
    else:
        check_single_run(args)
        app()


if __name__ == "__main__":
    main()
