# How often Table 6.1's comparable rows fail at policy LR 1e-3 in the original world
# (env.buttons=sensor, the defaults), over 2000 episodes evaluated every 2 rounds (80 episodes), so that a
# saturated policy (eval/dead_tanh_fraction) is seen when it starts and whether it ever leaves. The thesis
# counts 45-50 % of its default runs as failed (mean success <= 10 %, section 6.6, Fig. 6.7); it says AS does not fail so.
#   python -m platform plan sweep=studies/failure_rate
#   python -m platform sweep=studies/failure_rate launcher.workers=2 threads=1
name: failure-rate
kind: grid
budget: local
seeds: 16
metric: eval/success
rows:
  - label: default (ada-step TD)
    base: [agent=td3, target=ada_step, budget.episodes=2000, budget.eval_every_rounds=2, env.num_threads=1]
    param: exploration.p_explore
    values: [0.1]
  - label: AS (ada-step TD)
    base: [agent=as, target=ada_step, budget.episodes=2000, budget.eval_every_rounds=2, env.num_threads=1]
    param: agent.n
    values: [5]
    seeds: 8
  - label: BN (bottleneck size)
    base: [agent=bn, target=ada_step, exploration.p_noise_on_z=0.0, budget.episodes=2000, budget.eval_every_rounds=2,
           env.num_threads=1]
    param: agent.bottleneck
    values: [20]
    seeds: 8
# The finished runs' evaluations, committed as they come (bench/results/failure_rate/runs/): the report reads them.
records: [bench/results/failure_rate/runs]
tables:
  - kind: failure_rate
    title: Failed and stuck-saturated runs at 2000 episodes, beside the thesis's 45-50 % (section 6.6)
    rows: [default (ada-step TD), AS (ada-step TD), BN (bottleneck size)]
    thesis: {"default (ada-step TD)": "45-50 % failed", "AS (ada-step TD)": "does not fail so", "BN (bottleneck size)": "-"}
  - kind: saturation
    title: Saturated at 400, 960 and 2000 episodes (original world, policy LR 1e-3)
    rows: [default (ada-step TD), AS (ada-step TD), BN (bottleneck size)]
    episodes: [400, 960, 2000]
    final: [success, return]
  - kind: iqm
    title: Mean evaluation success per run
