# Fig. 5.2 at the thesis's budget (section 5.3.3): 24 training sets of N = 10 000 views, 50 000 batches of 64 each.
# At this machine's measured rate (about 0.13 s per parvocellular batch, 0.4 s per magnocellular one, one thread)
# that is about 2 h per parvocellular run and 5.5 h per magnocellular one: a cluster's or a GPU's sweep.
#   python -m platform sweep=ch5_fig_5_2_thesis launcher.workers=24
name: ch5_fig_5_2_thesis
family: binocular_offline
title: "Fig. 5.2 at the thesis's budget: reconstruction errors against the joint errors, per sigma"
seeds: 1
joints: [vergence, cyclovergence, pan, tilt]
sigmas: [0, 1, 2, 4, 8, 16]
workers: 2
overrides: [batches=50000, samples=10000, log_every=500, checkpoint_every=2500]
records: [bench/results/ch5_fig_5_2_thesis/runs]
findings:
  - {id: F1, claim: "the curves are V-shapes centred at 0", kind: v_centred, losses: [l_fine, l_coarse, l],
     tolerance: 1.0, depth: 0.05, share: 0.75}
  - {id: F2, claim: "the V is sharper as sigma falls", kind: sharper_as_sigma_falls, loss: l, at: 4.0,
     max_correlation: -0.8, share: 0.75}
  - {id: F3, claim: "the fine scale is sharper, the coarse scale wider", kind: fine_sharper_coarse_wider, at: 2.0,
     share: 0.75}
