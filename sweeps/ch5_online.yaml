# Section 5.4's online experiment (Figs. 5.5-5.8) at a budget that runs here: one seed, 400 episodes of the thesis's
# 20 worlds x 10 iterations, one update of 200 transitions after each (section 5.4.2), about 45 minutes on the
# 2-core development machine under load (an episode with its update took 5-6 s there at load 5, most of it the
# update: the encoders' forward and backward passes on 200 transitions). The test sets use 10 stimuli (the thesis
# 20) so that an evaluation costs about 25 s. The thesis gives no training length (Fig. 5.7's time axis has no
# number): ch5_online_thesis.yaml holds its settings at a longer budget.
# The findings' thresholds were set here before any run: F4 and F5 the thesis's 1 px (px/iteration for pan and
# tilt; 1 deg for cyclovergence, whose smallest action is 1.79 deg), F6 a V depth (l at the extreme errors over l
# at 0, minus 1) below 0.05 for the untrained learner.
name: ch5_online
family: binocular
title: "Section 5.4: active efficient coding online, Figs. 5.5-5.8 (budget run)"
seeds: 1
workers: 1
overrides: [episodes=400, eval_every=40, checkpoint_every=20, evaluation.stimuli=10]
records: [bench/results/ch5_online/records]
findings:
  - {id: F4, claim: the online agent reaches sub-pixel errors on all four joints, kind: sub_pixel_end,
     measure: "median |error| after an episode, last evaluation", threshold: 1.0}
  - {id: F5, claim: within 1-2 iterations of an episode, kind: within_iterations, iterations: 2,
     measure: "median |error| after 2 greedy iterations, last evaluation", threshold: 1.0}
  - {id: F6, claim: random weights give no V, kind: flat_untrained,
     measure: "|V depth| of the untrained mean l(e)", threshold: 0.05}
