# Figs. 3.7, 3.9 and 3.11 (option 2, sections 3.3.7 and 3.3.10): two arms, where y_v is the code of 100 of a
# convolutional autoencoder pretrained on the training frames and frozen, E_v = D_v = id; architectures A and C.
# Frame errors are of the frames decoded through the pretrained decoder. The left arm's velocity is the control.
name: ch3_two_arms_option2
family: encoders
title: "Two arms, option 2: readouts, frame error by half, error maps"
budget: local
repetitions: 1
# The same frames and budget as option 1's sweep (ch3_two_arms), so the two compare row by row.
overrides: [encoders_data=two_arms_first_camera, encoders_data.vision=pretrained, encoders_data.size=300, encoders_data.test_size=100, encoders_training.batch_size=32]
d_z: [2, 8, 32]
architectures: [A, C]
panels:
  - {label: option 2, overrides: []}
# Section 3.4.3's statements and thresholds, as ch3_two_arms states them.
findings_of: ch3_two_arms
