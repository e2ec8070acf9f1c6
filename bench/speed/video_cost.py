"""What the end-of-run evaluation video costs, against the duration of a local-budget run.

    python bench/speed/video_cost.py <run dir> [episodes] [repeats]

Films `episodes` worlds (default: tracking.video_episodes of conf/config.yaml) of the run's final agent and
writes the MP4, exactly as platform/run.py does at the end of every run, `repeats` times in this process; the
reference duration is the wall time of bench/results/local_budget_4buttons (first to last metrics.jsonl record).
Writes bench/results/video_cost.json.
"""

from __future__ import annotations

import json
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("MUJOCO_GL", "egl")

from platform import render, tracking  # noqa: E402

import torch  # noqa: E402
from omegaconf import OmegaConf  # noqa: E402

LOCAL_RUN = ROOT / "bench" / "results" / "local_budget_4buttons"


def main() -> None:
    run_dir = Path(sys.argv[1])
    episodes = (
        int(sys.argv[2]) if len(sys.argv) > 2 else OmegaConf.load(ROOT / "conf" / "config.yaml").tracking.video_episodes
    )
    repeats = int(sys.argv[3]) if len(sys.argv) > 3 else 3
    cfg = OmegaConf.load(run_dir / "config.yaml")
    state = torch.load(run_dir / render.FINAL_AGENT, weights_only=False)
    seconds = []
    with tempfile.TemporaryDirectory() as tmp:
        for index in range(repeats):
            started = time.perf_counter()
            filmed = render.film(cfg, state, episodes=episodes)
            path = render.write_video(filmed.frames, Path(tmp) / f"v{index}.mp4", fps=filmed.fps)
            seconds.append(time.perf_counter() - started)
        size = path.stat().st_size
    times = [record["time"] for record in tracking.read_metrics(LOCAL_RUN)]
    local_s = times[-1] - times[0]
    result = {
        "run_dir": str(run_dir),
        "episodes": episodes,
        "frames": len(filmed.frames),
        "frame_shape": list(filmed.frames[0].shape),
        "video_bytes": size,
        "seconds": seconds,
        "local_budget_run_s": local_s,
        "share_of_local_run_percent": 100 * max(seconds) / local_s,
        "torch_threads": torch.get_num_threads(),
    }
    out = ROOT / "bench" / "results" / "video_cost.json"
    out.write_text(json.dumps(result, indent=1) + "\n")
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
