# Fig. 4.1 (b-e) of section 4.2.2: the per-iteration probability of an arm-cube contact (red) and of an arm-arm
# contact (blue) against training time, with the prediction error minimised, kept near 0.01 or 0.015, or
# maximised; for the stochastic learner (SAC, the thesis's figure) and the deterministic one (TD3).
#   python -m platform plan sweep=ch4_fig_4_1
#   python -m platform sweep=ch4_fig_4_1 launcher.workers=2
name: ch4_fig_4_1
family: curiosity
title: "Fig. 4.1 (b-e): contact probabilities per iteration under prediction-error rewards"
seeds: 3
learners: [sac, td3]
workers: 2
# 30 episodes of 8 worlds x 200 control steps (6000 iterations, 48k transitions, 6000 updates) per run: the
# budget at which the 24 runs fit in about an hour of this 2-core machine.
overrides: [episodes=30]
episode_steps: 200
rows:
  - {label: minimize, panel: b, overrides: [intrinsic=minimize]}
  - {label: target 0.01, panel: c, overrides: [intrinsic=target, intrinsic.target_error=0.01]}
  - {label: target 0.015, panel: d, overrides: [intrinsic=target, intrinsic.target_error=0.015]}
  - {label: maximize, panel: e, overrides: [intrinsic=maximize]}
records: [bench/results/ch4_fig_4_1/runs]
# Section 4.2.2's findings; start / end: the first and last 20 % of a run's episodes (platform/families/
# curiosity_report.py has the rules).
findings:
  - {id: F1, claim: maximising the error increases cube contacts, kind: increases, row: maximize, learner: sac,
     metric: cube_contact}
  - {id: F2, claim: maximising the error does not reduce self-contacts, kind: not_reduced, row: maximize,
     learner: sac, metric: self_contact, tolerance: 0.2}
  - {id: F3, claim: minimising the error decreases contacts, kind: decreases, row: minimize, learner: sac,
     metric: contacts}
  - {id: F4a, claim: "a target of 0.01 decreases contacts without removing them", kind: decreases_not_vanishing,
     row: target 0.01, learner: sac, floor: 0.1}
  - {id: F4b, claim: "a target of 0.015 decreases contacts without removing them", kind: decreases_not_vanishing,
     row: target 0.015, learner: sac, floor: 0.1}
  - {id: F5, claim: "the stochastic learner settles on a high-entropy, fast-moving policy", kind: fast_high_entropy,
     row: maximize, learner: sac, action_dim: 4}
  - {id: F6, claim: the deterministic learner trains less stably, kind: less_stable,
     rows: [minimize, target 0.01, target 0.015, maximize]}
