# Figs. 3.6, 3.8 and 3.10 (option 1, sections 3.3.6-3.3.10): two arms, vision and the right arm's proprioception,
# architectures A (joint encoding) and C (cross-modality prediction). The left arm's velocity is the control.
name: ch3_two_arms
family: encoders
title: "Two arms, option 1: readouts, frame error by half, error maps"
budget: local
repetitions: 1
# What fits here (2 shared cores; a frame costs ~0.4 s to render): 300 + 100 frames, batches of 32. The
# thesis's scale is encoders_data.size=20000 encoders_training=thesis.
overrides: [encoders_data=two_arms, encoders_data.size=300, encoders_data.test_size=100, encoders_training.batch_size=32]
d_z: [2, 8, 32]
architectures: [A, C]
panels:
  - {label: option 1, overrides: []}
