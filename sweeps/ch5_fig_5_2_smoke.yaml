# Smoke version (seconds, learns nothing) of ch5_fig_5_2: two joints (one per pathway), two sigmas, a few batches
# and a coarse test grid; the sweep, its worker processes, MLflow, the report and the findings through the real CLI.
name: ch5_fig_5_2_smoke
family: binocular_offline
title: "Fig. 5.2 smoke: reconstruction errors against the joint errors"
seeds: 1
joints: [vergence, pan]
sigmas: [0, 4]
workers: 2
overrides: [batches=4, batch_size=8, samples=32, log_every=2, env.procedural_textures=2, test_errors.low=-4,
            test_errors.high=4, test_errors.step=2]
findings:
  - {id: F1, claim: "the curves are V-shapes centred at 0", kind: v_centred, losses: [l_fine, l_coarse, l],
     tolerance: 1.0, depth: 0.05, share: 0.75}
  - {id: F2, claim: "the V is sharper as sigma falls", kind: sharper_as_sigma_falls, loss: l, at: 4.0,
     max_correlation: -0.8, share: 0.75}
  - {id: F3, claim: "the fine scale is sharper, the coarse scale wider", kind: fine_sharper_coarse_wider, at: 2.0,
     share: 0.75}
