# Figs. 3.6, 3.8 and 3.10 (option 1, sections 3.3.6-3.3.10): two arms, vision and the right arm's proprioception,
# architectures A (joint encoding) and C (cross-modality prediction). The left arm's velocity is the control.
name: ch3_two_arms
family: encoders
title: "Two arms, option 1: readouts, frame error by half, error maps"
budget: local
repetitions: 1
overrides: [encoders_data=two_arms]
d_z: [2, 8, 16, 32]
architectures: [A, C]
panels:
  - {label: option 1, overrides: []}
