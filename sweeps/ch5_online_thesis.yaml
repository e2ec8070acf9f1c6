# Section 5.4's online experiment with the thesis's settings throughout (section 5.4.2, Tables B.1-B.2: 20 worlds,
# episodes of 10 iterations, buffer 1000, one batch of 200 after each episode, test sets of 20 stimuli 2 m away).
# The thesis does not say how long it trained (Fig. 5.7's time axis carries no number); 5000 episodes (10^6
# transitions) is a choice here, about 8 hours on the 2-core development machine, 3 seeds.
# The findings and their thresholds are ch5_online's.
name: ch5_online_thesis
family: binocular
title: "Section 5.4: active efficient coding online, Figs. 5.5-5.8 (thesis settings, 5000 episodes)"
seeds: 3
workers: 1
overrides: [episodes=5000, eval_every=250, checkpoint_every=50]
records: [bench/results/ch5_online_thesis/records]
findings:
  - {id: F4, claim: the online agent reaches sub-pixel errors on all four joints, kind: sub_pixel_end,
     measure: "median |error| after an episode, last evaluation", threshold: 1.0}
  - {id: F5, claim: within 1-2 iterations of an episode, kind: within_iterations, iterations: 2,
     measure: "median |error| after 2 greedy iterations, last evaluation", threshold: 1.0}
  - {id: F6, claim: random weights give no V, kind: flat_untrained,
     measure: "|V depth| of the untrained mean l(e)", threshold: 0.05}
