# Smoke version (seconds, learns nothing): 40 + 10 frames, 5 batches per network.
# Figs. 3.7, 3.9 and 3.11 (option 2, sections 3.3.7 and 3.3.10): two arms, y_v the code of a pretrained
# convolutional autoencoder, E_v = D_v = id; architectures A and C. The left arm's velocity is the control.
name: ch3_two_arms_option2_smoke
family: encoders
title: "Two arms, option 2: readouts, frame error by half, error maps"
budget: smoke
repetitions: 1
overrides: [encoders_data=two_arms, encoders_data.vision=pretrained, encoders_data.size=40, encoders_data.test_size=10]
d_z: [2, 8]
architectures: [A, C]
panels:
  - {label: option 2, overrides: []}
# Section 3.4.3's statements and thresholds, as ch3_two_arms states them.
findings_of: ch3_two_arms
