# Learning curves to 20000 episodes in the original code's world: `bench/saturation_study.py --study
# curves` as a sweep, for a cluster whose run directories outlive a job (written by
# `bench/saturation_study.py --write-sweep`: edit the bench). Each run is hours on one core; a requeued
# job resumes it (resume=auto).
#   python -m platform sweep=curves_20k_original launcher=slurm
#   .venv/bin/python bench/saturation_study.py --study curves --table-only   # the curves table
name: curves-20k-original
kind: grid
budget: local
seeds: 3
metric: eval/success
rows:
- label: default, ada-step
  base:
  - env=arm_buttons
  - env.num_threads=1
  - threads=1
  - progress=false
  - budget.episodes=20000
  - agent=td3
  - target=ada_step
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 3
- label: AS n = 5, ada-step
  base:
  - env=arm_buttons
  - env.num_threads=1
  - threads=1
  - progress=false
  - budget.episodes=20000
  - agent=as
  - target=ada_step
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 3
- label: default, 1-step
  base:
  - env=arm_buttons
  - env.num_threads=1
  - threads=1
  - progress=false
  - budget.episodes=20000
  - agent=td3
  - target=one_step
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 3
