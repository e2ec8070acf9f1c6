# The quick start's demo (experiment=demo: TD3 as SB3 ships it, cartpole-balance, 800 episodes) over 6 seeds:
# what a newcomer can count on, not one curve. Measured on 2026-12-15: bench/results/demo_reference/ (its runs'
# evaluations were not kept, only each seed's first, peak and final return there).
#   python -m platform sweep=studies/demo_seeds launcher.workers=2
#   python -m platform report sweep=studies/demo_seeds
name: demo
kind: grid
budget: local
seeds: 6
metric: eval/success
tables:
- kind: saturation
  title: experiment=demo over seeds
  episodes:
  - 40
  - 400
  - 800
  final:
  - return
- kind: iqm
  title: Mean evaluation return per run
  metric: eval/return
rows:
- label: experiment=demo
  overrides:
  - experiment=demo
  - threads=1
  - progress=false
