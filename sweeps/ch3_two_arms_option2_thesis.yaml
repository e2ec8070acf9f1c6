# Figs. 3.7, 3.9 and 3.11 (option 2, sections 3.3.6-3.4.3) at the thesis's budget: 2500 batches of 128 per network,
# 3 repetitions, architectures A and C, on 20000 training frames (the thesis does not give its number; the
# sizing curve ch3_two_arms_size chose it) and 2000 test frames. A cluster's: see docs/chapter3.md for its cost.
name: ch3_two_arms_option2_thesis
family: encoders
title: "Two arms, option 2, thesis budget: readouts, frame error by half, error maps"
budget: thesis
workers: 2
repetitions: 3
records: [bench/results/ch3_two_arms_option2_thesis/runs]  # finished jobs, committed: read on any clone
overrides: [encoders_data=two_arms, encoders_data.vision=pretrained, encoders_data.size=20000, encoders_data.test_size=2000]
d_z: [2, 8, 14, 20, 32]
architectures: [A, C]
panels:
  - {label: option 2, overrides: []}
# Section 3.4.3's statements and thresholds, as ch3_two_arms states them.
findings_of: ch3_two_arms
