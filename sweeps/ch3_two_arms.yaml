# Figs. 3.6, 3.8 and 3.10 (option 1, sections 3.3.6-3.3.10): two arms, vision and the right arm's proprioception,
# architectures A (joint encoding) and C (cross-modality prediction). The left arm's velocity is the control.
name: ch3_two_arms
family: encoders
title: "Two arms, option 1: readouts, frame error by half, error maps"
budget: local
repetitions: 1
# What fits here (2 shared cores; a frame costs ~0.4 s to render): 300 + 100 frames, batches of 32. The
# thesis's scale is encoders_data.size=20000 encoders_training=thesis.
overrides: [encoders_data=two_arms_first_camera, encoders_data.size=300, encoders_data.test_size=100, encoders_training.batch_size=32]
d_z: [2, 8, 32]
architectures: [A, C]
panels:
  - {label: option 1, overrides: []}
# Section 3.4.3's statements on Figs. 3.6 and 3.8 (Fig. 3.7 and 3.9: "similar results for option 2"), with the
# thresholds they are judged by (rules in platform/families/encoders_two_arms_report.py). Readout errors are
# per-dimension test MSEs of z-scored targets: a guess scores 1.0. d_p = 14: the right arm's proprioception.
findings:
  - id: control
    claim: the left arm's velocity, in neither modality, is not recovered for any d_z (chance, 1.0)
    kind: readout_bound
    architectures: [A, C]
    metric: r_vel_l
    above: 0.9
  - id: T1
    claim: in A, information in both modalities (the right arm's joint positions) is read out better than
      information in vision only (the left arm's)
    kind: readout_order
    architectures: [A]
    lower: r_pos_r
    higher: r_pos_l
    d_z_min: 8
  - id: T2
    claim: in A, the information present in both modalities (the right arm's joint positions) is well
      reconstructed once the code can hold the proprioception (d_z >= 14)
    kind: readout_bound
    architectures: [A]
    metric: r_pos_r
    below: 0.4
    d_z_min: 14
  - id: T3
    claim: in C, the left arm's position, present only in vision, is filtered out, with MSEs greater than 0.7
      for all latent sizes
    kind: readout_bound
    architectures: [C]
    metric: r_pos_l
    above: 0.7
  - id: T4
    claim: in A, the left end-effector position is recovered for latent sizes greater than 14
    kind: readout_bound
    architectures: [A]
    metric: r_ee_l
    below: 0.5
    d_z_min: 20
  - id: T5
    claim: in both approaches, the pixels which share information with the proprioceptive modality (the right
      arm's half) are better reconstructed
    kind: readout_order
    architectures: [A, C]
    lower: frame_right
    higher: frame_left
