# A run is one choice per group plus a few run-level keys:
#   python -m platform agent=td3 target=ada_step seed=3 budget=smoke
defaults:
  - env: arm_buttons
  - network: mlp
  - exploration: bernoulli_gaussian
  - target: ada_step
  - agent: td3          # after the groups an agent may override (bn, htd3 select exploration=bottleneck_noise)
  - buffer: cycling
  - budget: local
  - preset: thesis
  - launcher: local
  - _self_
  - experiment: null    # a small override file in conf/experiment/, e.g. experiment=demo
  - override hydra/job_logging: stdout

seed: 0
# auto: continue from this run key's last checkpoint when there is one (a finished run is not rerun);
# false: start over, in a new MLflow run. A checkpoint or finished run made at another `threads` is refused
# (the numbers depend on it); force: resume it, or take the finished run, anyway.
resume: auto
# A finished run of this same config at a smaller budget (its run directory): this run starts from that
# run's last checkpoint instead of from scratch. The result is the run a fresh start would give, because
# nothing before the smaller budget's end depends on the total budget; see platform/run.py.
extend_from: null
threads: 2          # torch intra-op threads; MuJoCo worlds use their own thread pool
# K runs of this config, seeds seed .. seed+K-1, in one process: lock-step collection and one stacked update
# (components/agents/stacked.py). Each stays a run of its own (run key, directory, MLflow run). How, not what:
# not in the run key.
seeds_per_process: 1
# stacked: the K updates as one vmapped call (for a GPU; rounds differently from K separate runs, within float
# tolerance); one_by_one: each learner updates itself, so each run is bitwise the run made alone (for CPU nodes);
# auto: stacked on a GPU, one_by_one on a CPU.
seed_updates: auto
# Where the networks, their targets and optimisers and the replay buffer live (the MuJoCo worlds stay on the CPU):
# auto: cuda if torch sees a CUDA device, else cpu. Where a run ran, not what it is: not part of the run key.
device: auto
# fp32; bf16: the networks' forward passes under torch.autocast(bfloat16), parameters and optimiser states in fp32.
# A different experiment (its own run key), off by default.
precision: fp32
progress: true      # tqdm progress bar
output_dir: runs    # run directories (checkpoint, metrics.jsonl, config.yaml), one per run key
tracking:
  uri: null         # null: a SQLite file mlflow.db in the working directory
  experiment: hrl-platform   # a sweep's runs go to an experiment named after the sweep
  ui_port: 5000       # the port of the `mlflow ui` command that a run's closing lines print
  video_episodes: 2   # worlds filmed in the evaluation video logged at the end of a run (evaluation.mp4); 0: none
  video_every: 0      # also film every k-th evaluation (artifacts videos/); 0: only at the end

hydra:
  run:
    dir: .
  sweep:
    dir: multirun
    subdir: ${hydra.job.num}
  output_subdir: null
  job:
    chdir: false
