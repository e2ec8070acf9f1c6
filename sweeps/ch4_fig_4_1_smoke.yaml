# Smoke version (seconds, learns nothing) of ch4_fig_4_1: one of its rows, both learners, 2 seeds, tiny worlds and
# networks; the sweep, its worker processes, MLflow, the report and the findings through the real CLI.
name: ch4_fig_4_1_smoke
family: curiosity
title: "Fig. 4.1 (e) smoke: contact probabilities per iteration under prediction-error rewards"
seeds: 2
learners: [sac, td3]
workers: 2
overrides: [episodes=3, env.num_envs=2, env.episode_steps=40, learner.random_steps=20, learner.batch_size=32,
            "learner.hidden=[16,16]", "intrinsic.hidden=[16]"]
episode_steps: 40
rows:
  - {label: maximize, panel: e, overrides: [intrinsic=maximize]}
findings:
  - {id: F1, claim: maximising the error increases cube contacts, kind: increases, row: maximize, learner: sac,
     metric: cube_contact}
  - {id: F6, claim: the deterministic learner trains less stably, kind: less_stable, rows: [maximize]}
