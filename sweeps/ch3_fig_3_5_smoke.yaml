# Smoke version (seconds, learns nothing) of Fig. 3.5: r_m and r_e against d_z for n in {2, 3, 4, 5} modalities, d_m = d_e = 4 (section 3.3.5),
# Its first and last panels and its findings, tiny data and 5 batches per network, through the real CLI and MLflow.
name: ch3_fig_3_5_smoke
family: encoders
title: "Fig. 3.5: readout errors r_m (red) and r_e (blue) against d_z; d_m = d_e = 4"
figure: fig_3_5
budget: smoke
repetitions: 2
overrides: [encoders_data.train_size=400, encoders_data.test_size=200, encoders_data.stats_size=2000]
d_z: [1, 8]
architectures: [A, B, C]
panels:
  - {label: n=2, overrides: [encoders_data.n=2, encoders_data.d_e=4]}
  - {label: n=5, overrides: [encoders_data.n=5, encoders_data.d_e=4]}
# Section 3.4.2's conclusion (rules in platform/families/encoders.py).
findings:
  - id: F3
    claim: with more modalities, r_m decays faster in A and B but not in C
    kind: faster_decay_with_n
    faster: [A, B]
    unchanged: [C]
    d_z_below: 12
    margin: 0.03
