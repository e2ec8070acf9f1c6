"""How far a reader has to go: the repository functions behind the critic's regression target, and the frames
from the command line to an optimiser step. Both are measured by running the real code, not by reading it.

    .venv/bin/python bench/diagnostics/call_paths.py [--out bench/results/call_paths.json]

Critic path ("what does the critic regress on?"). The default run (`platform.config.compose_run` with
`budget=smoke`, which changes only the episode count and the number of worlds: agent `td3` with n = 1,
`target=ada_step`, `timing=insertion`, the thesis preset) is built by `platform.train.build_run`, one exploring
episode is collected untraced (`platform.train.run_episodes`), and `sys.setprofile` then records every function
whose code lives under components/ or platform/ while

  (a) `agent.make_items(episode)` turns the episode into replay items with their stored targets, and
  (b) the loss module's critic loss `value_loss(batch)` is computed on a batch sampled from those items.

What a reader counts (`reader` in the result): every such function once, with

- comprehensions, generator expressions and lambdas counted as part of the function they are written in;
- code without a source line of its own left out: what `dataclasses` generates (`__init__`, `__eq__`), whose
  code objects are named "<string>";
- the networks' forward passes left out (a `forward` in components/networks.py, and the functions of that file
  that run inside one): they say what Q and pi compute, which is the same for every loss, not what the critic
  regresses on. They are listed apart (`networks`), and `all` counts everything that ran.

Properties count like any function (a reader follows them too); none is on this path today.

CLI path. A real smoke run (`python -m platform budget=smoke`, in a temporary directory's output and MLflow
store) runs in a subprocess with a global optimiser step pre-hook
(`torch.optim.optimizer.register_optimizer_step_pre_hook`). At the first optimiser step the hook takes the
Python stack and keeps the repository frames from `platform/__main__.py` down to the frame that calls
`optimizer.step()` (inclusive), then ends the process. The step itself is not a frame of the path: it is
reported apart (`step`: the optimiser's class and where its `step` is defined; the thesis preset's Keras Adam
is components/optimizers.py).

Results: `--out` (default bench/results/call_paths.json).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))  # before torch imports the stdlib `platform`: this package keeps its API
from platform.config import compose_run  # noqa: E402
from platform.train import build_run, run_episodes  # noqa: E402

import torch  # noqa: E402

RESULT = ROOT / "bench" / "results" / "call_paths.json"
REPOSITORY_CODE = (ROOT / "components", ROOT / "platform")
NETWORKS_FILE = ROOT / "components" / "networks.py"
FOLDED = ("<listcomp>", "<dictcomp>", "<setcomp>", "<genexpr>", "<lambda>")
DEFAULT_RUN = ["budget=smoke"]  # the default run; smoke: 4 worlds, 12 episodes


def in_repository(filename: str) -> bool:
    path = Path(filename)
    return path.is_absolute() and any(path.is_relative_to(folder) for folder in REPOSITORY_CODE)


def function_name(code) -> str:
    """The function a code object is read as: a comprehension or lambda is part of the function around it."""
    parts = code.co_qualname.split(".")
    while parts and (parts[-1] in FOLDED or parts[-1] == "<locals>"):
        parts.pop()
    return ".".join(parts) or code.co_qualname


def in_forward_pass(frame) -> bool:
    """Whether `frame` runs inside a network's forward pass: a `forward` of components/networks.py on its stack."""
    while frame is not None:
        if frame.f_code.co_name == "forward" and Path(frame.f_code.co_filename) == NETWORKS_FILE:
            return True
        frame = frame.f_back
    return False


def traced_functions(call) -> dict[tuple[str, str], tuple[int, bool]]:
    """Every repository function `call()` runs: (file relative to the root, qualified name) -> (first line,
    whether it is part of a network's forward pass)."""
    seen: dict[tuple[str, str], tuple[int, bool]] = {}

    def profile(frame, event, _arg):
        if event == "call" and in_repository(frame.f_code.co_filename):
            code = frame.f_code
            key = (str(Path(code.co_filename).relative_to(ROOT)), function_name(code))
            if key not in seen:
                seen[key] = (code.co_firstlineno, Path(code.co_filename) == NETWORKS_FILE and in_forward_pass(frame))

    sys.setprofile(profile)
    try:
        call()
    finally:
        sys.setprofile(None)
    return seen


def summary(functions: list[tuple[str, str]]) -> dict:
    files = sorted({file for file, _ in functions})
    return {
        "functions": len(functions),
        "files": len(files),
        "file_list": files,
        "list": [f"{f}:{n}" for f, n in functions],
    }


def critic_path() -> dict:
    cfg = compose_run(DEFAULT_RUN)
    env, agent, buffer = build_run(cfg)
    episode, _ = run_episodes(env, agent, explore=True)
    episode = episode.to(agent.device)
    made = {}
    items_part = traced_functions(lambda: made.setdefault("items", agent.make_items(episode)))
    buffer.extend(made["items"])
    batch = agent.loss_module.with_smoothing_noise(buffer.sample(agent.batch_size))
    loss_part = traced_functions(lambda: agent.loss_module.value_loss(batch))
    env.close()
    ran = {**items_part, **loss_part}
    ordered = sorted(ran, key=lambda key: (key[0], ran[key][0]))
    networks = [key for key in ordered if ran[key][1]]
    reader = [key for key in ordered if not ran[key][1]]
    return {
        "config": {
            "overrides": DEFAULT_RUN,
            "agent": cfg.agent.name,
            "n": cfg.agent.n,
            "target": cfg.target.name,
            "timing": cfg.target.timing,
            "preset": cfg.preset,
        },
        "reader": summary(reader),
        "networks": summary(networks),
        "all": summary(ordered),
        "make_items": summary(sorted(items_part, key=lambda key: (key[0], items_part[key]))),
        "value_loss": summary(sorted(loss_part, key=lambda key: (key[0], loss_part[key]))),
    }


# Run in a subprocess, from the repository root: the hook, then platform/__main__.py as `python -m platform` runs it.
HOOKED_CLI = textwrap.dedent(
    """
    import inspect, json, os, runpy, sys
    from pathlib import Path
    from torch.optim.optimizer import register_optimizer_step_pre_hook

    ROOT, OUT = Path.cwd(), Path(os.environ["CALL_PATHS_OUT"])

    def at_first_step(optimizer, args, kwargs):
        frame, stack = sys._getframe(1), []
        while frame is not None:
            stack.append([frame.f_code.co_filename, frame.f_code.co_qualname, frame.f_lineno])
            frame = frame.f_back
        stack.reverse()
        step = inspect.unwrap(type(optimizer).step)
        OUT.write_text(json.dumps({
            "stack": stack,
            "optimizer": type(optimizer).__qualname__,
            "step_file": inspect.getsourcefile(step),
        }))
        sys.stdout.flush()
        os._exit(0)

    register_optimizer_step_pre_hook(at_first_step)
    sys.argv = ["platform", *sys.argv[1:]]
    runpy.run_module("platform", run_name="__main__", alter_sys=True)
    """
)


def cli_path() -> dict:
    with tempfile.TemporaryDirectory() as scratch:
        out = Path(scratch) / "stack.json"
        overrides = [
            *DEFAULT_RUN,
            f"output_dir={scratch}/runs",
            f"tracking.uri=sqlite:///{scratch}/mlflow.db",
            "tracking.video_episodes=0",
            "progress=false",
        ]
        env = {**os.environ, "CALL_PATHS_OUT": str(out), "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
        command = [sys.executable, "-c", HOOKED_CLI, *overrides]
        done = subprocess.run(command, cwd=ROOT, env=env, capture_output=True, text=True, timeout=900)
        if not out.exists():
            raise RuntimeError(f"the run made no optimiser step (exit {done.returncode}): {done.stderr[-2000:]}")
        captured = json.loads(out.read_text())
    stack = captured["stack"]
    entry = next(i for i, (file, _, _) in enumerate(stack) if Path(file) == ROOT / "platform" / "__main__.py")
    frames = [
        {"file": str(Path(file).relative_to(ROOT)), "function": name, "line": line}
        for file, name, line in stack[entry:]
        if in_repository(file)
    ]
    step_file = Path(captured["step_file"])
    return {
        "command": f"python -m platform {' '.join(DEFAULT_RUN)} (output and MLflow store in a temporary directory)",
        "frames": len(frames),
        "files": len({frame["file"] for frame in frames}),
        "file_list": sorted({frame["file"] for frame in frames}),
        "path": [f"{frame['file']}:{frame['line']} {frame['function']}" for frame in frames],
        "other_frames_between": len(stack) - entry - len(frames),
        "step": {
            "optimizer": captured["optimizer"],
            "defined_in": str(step_file.relative_to(ROOT)) if in_repository(str(step_file)) else str(step_file),
        },
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=RESULT)
    args = parser.parse_args()
    torch.set_num_threads(1)
    result = {"critic_path": critic_path(), "cli_path": cli_path()}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=1) + "\n")
    critic, cli = result["critic_path"], result["cli_path"]
    print(
        f"critic path: {critic['reader']['functions']} functions in {critic['reader']['files']} files "
        f"({critic['all']['functions']} in {critic['all']['files']} with the networks' forward passes)"
    )
    print(f"CLI to optimizer.step(): {cli['frames']} frames in {cli['files']} files")
    print(f"written: {args.out}")


if __name__ == "__main__":
    main()
