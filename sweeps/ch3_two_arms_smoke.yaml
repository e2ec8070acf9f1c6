# Smoke version (seconds, learns nothing): 50 frames, 5 batches per network.
# Figs. 3.6, 3.8 and 3.10 (option 1, sections 3.3.6-3.3.10): two arms, vision and the right arm's proprioception,
# architectures A (joint encoding) and C (cross-modality prediction). The left arm's velocity is the control.
name: ch3_two_arms_smoke
family: encoders
title: "Two arms, option 1: readouts, frame error by half, error maps"
budget: smoke
repetitions: 1
overrides: [encoders_data=two_arms, encoders_data.size=40, encoders_data.test_size=10]
d_z: [2, 8]
architectures: [A, C]
panels:
  - {label: option 1, overrides: []}
# Section 3.4.3's statements and thresholds, as ch3_two_arms states them.
findings_of: ch3_two_arms
