# Smoke version (seconds, learns nothing) of Fig. 3.4: r_m and r_e against the latent size d_z, for n = 2, d_m = 4 and d_e in {4, 10, 16, 22}
# Its first and last panels and its findings, tiny data and 5 batches per network, through the real CLI and MLflow.
name: ch3_fig_3_4_smoke
family: encoders
title: "Fig. 3.4: readout errors r_m (red) and r_e (blue) against d_z; n = 2, d_m = 4"
figure: fig_3_4
budget: smoke
repetitions: 2
overrides: [encoders_data.train_size=400, encoders_data.test_size=200, encoders_data.stats_size=2000]
d_z: [1, 8]
architectures: [A, B, C]
panels:
  - {label: d_e=4, overrides: [encoders_data.n=2, encoders_data.d_e=4]}
  - {label: d_e=22, overrides: [encoders_data.n=2, encoders_data.d_e=22]}
# Section 3.4.1's conclusions (rules in platform/families/encoders.py).
findings:
  - id: F1
    claim: in A and B, r_m < r_e at every d_z, with the gap largest below d_min
    kind: shared_below_exclusive
    architectures: [A, B]
  - id: F2
    claim: in C, r_e stays high at d_e = 4, for all d_z
    kind: exclusive_stays_high
    architecture: C
    panel: d_e=4
    low: 0.7
    about: 0.8
  - id: F2b
    claim: in C at d_e = 4, r_e converges around 0.8 for high d_z
    kind: exclusive_level
    architecture: C
    panel: d_e=4
    about: 0.8
    tolerance: 0.1
