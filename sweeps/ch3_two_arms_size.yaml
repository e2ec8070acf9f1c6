# How many training frames the two-arm figures need (the thesis does not say): architecture A, option 1, at the
# thesis's budget per network (2500 batches of 128), against the training set's size. The figures' size is the
# smallest at which vision alone reads the left arm out clearly below chance (findings S1-S2) at d_z >= 8.
# 1 repetition: a sizing curve, not a figure. Each panel renders its own frames once (about 0.1 s a frame here).
# The first camera's panels (encoders_data=two_arms_first_camera: each arm a line 1-2 px wide) came first; the
# default camera's, which frames the arms whole at the thesis's chance level, are the ones that size the figures.
name: ch3_two_arms_size
family: encoders
title: "Two arms, option 1, A: readout errors against the number of training frames"
budget: thesis
workers: 2
repetitions: 1
records: [bench/results/ch3_two_arms_size/runs]  # finished jobs, committed: read on any clone
overrides: [encoders_data.test_size=1000]  # after each panel's own: a panel names its data
d_z: [8, 32]
architectures: [A]
panels:  # the default camera's first, 2000 frames before the others: it says the most per CPU-hour
  - {label: 2000 frames, overrides: [encoders_data=two_arms, encoders_data.size=2000]}
  # not the thesis's: the frames z-scored (encoders_data.standardize_frames), so that eq. 3.26's frame term weighs
  # as much as proprioception's; docs/chapter3.md says why
  - {label: 2000 frames z-scored, overrides: [encoders_data=two_arms, encoders_data.size=2000, encoders_data.standardize_frames=true]}
  - {label: 8000 frames, overrides: [encoders_data=two_arms, encoders_data.size=8000]}
  - {label: 8000 frames z-scored, overrides: [encoders_data=two_arms, encoders_data.size=8000, encoders_data.standardize_frames=true]}
  - {label: 500 frames, overrides: [encoders_data=two_arms, encoders_data.size=500]}
  - {label: 8000 frames first camera, overrides: [encoders_data=two_arms_first_camera, encoders_data.size=8000]}
  - {label: 2000 frames first camera, overrides: [encoders_data=two_arms_first_camera, encoders_data.size=2000]}
  - {label: 500 frames first camera, overrides: [encoders_data=two_arms_first_camera, encoders_data.size=500]}
# The size's criterion, judged in each panel (rules in platform/families/encoders_two_arms_report.py): what only
# vision carries, the left arm, reads out clearly below chance (1.0) from A's code at d_z >= 8.
findings:
  - id: S1
    claim: the left arm's joint positions (vision only) read out clearly below chance at d_z >= 8
    kind: readout_bound
    architectures: [A]
    metric: r_pos_l
    below: 0.8
    d_z_min: 8
  - id: S2
    claim: the left end-effector's position (vision only) reads out clearly below chance at d_z >= 8
    kind: readout_bound
    architectures: [A]
    metric: r_ee_l
    below: 0.8
    d_z_min: 8
