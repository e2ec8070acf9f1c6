# Fig. 3.4: r_m and r_e against the latent size d_z, for n = 2, d_m = 4 and d_e in {4, 10, 16, 22}
# (section 3.3.5), architectures A, B and C, at the thesis's budget: 2500 batches of 128 per network, 3 repetitions.
# d_min = d_m + n d_e = 12, 24, 36, 48; the d_z of the 100-batch grid (ch3_fig_3_4), so the verdicts compare.
name: ch3_fig_3_4_thesis
family: encoders
title: "Fig. 3.4: readout errors r_m (red) and r_e (blue) against d_z; n = 2, d_m = 4"
figure: fig_3_4
budget: thesis            # conf/encoders_training/thesis.yaml: 2500 batches of 128 per network
workers: 2                # jobs at once, one process and one thread each (launcher.workers=N overrides)
repetitions: 3
records: [bench/results/ch3_fig_3_4_thesis/runs]  # finished jobs, committed: read on any clone
d_z: [1, 4, 8, 16, 32, 64]
architectures: [A, B, C]
panels:
  - {label: d_e=4, overrides: [encoders_data.n=2, encoders_data.d_e=4]}
  - {label: d_e=10, overrides: [encoders_data.n=2, encoders_data.d_e=10]}
  - {label: d_e=16, overrides: [encoders_data.n=2, encoders_data.d_e=16]}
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
