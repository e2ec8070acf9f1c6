# Fig. 3.5: r_m and r_e against d_z for n in {2, 3, 4, 5} modalities, d_m = d_e = 4 (section 3.3.5),
# architectures A, B and C, at the thesis's budget: 2500 batches of 128 per network, 3 repetitions.
# d_min = d_m + n d_e = 12, 16, 20, 24; the d_z of the 100-batch grid (ch3_fig_3_5), so the verdicts compare.
name: ch3_fig_3_5_thesis
family: encoders
title: "Fig. 3.5: readout errors r_m (red) and r_e (blue) against d_z; d_m = d_e = 4"
figure: fig_3_5
budget: thesis            # conf/encoders_training/thesis.yaml: 2500 batches of 128 per network
workers: 2                # jobs at once, one process and one thread each (launcher.workers=N overrides)
repetitions: 3
records: [bench/results/ch3_fig_3_5_thesis/runs]  # finished jobs, committed: read on any clone
d_z: [1, 4, 8, 16, 40]
architectures: [A, B, C]
panels:
  - {label: n=2, overrides: [encoders_data.n=2, encoders_data.d_e=4]}
  - {label: n=3, overrides: [encoders_data.n=3, encoders_data.d_e=4]}
  - {label: n=4, overrides: [encoders_data.n=4, encoders_data.d_e=4]}
  - {label: n=5, overrides: [encoders_data.n=5, encoders_data.d_e=4]}
# Section 3.4.2's conclusion (rules in platform/families/encoders.py).
findings:
  - id: F3
    claim: with more modalities, r_m decays faster in A and B but not in C
    kind: faster_decay_with_n
    faster: [A, B]
    unchanged: [C]
    d_z_below: 12   # the d_z below d_min at n = 2: 1, 4, 8
    margin: 0.03
