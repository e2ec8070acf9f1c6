# Fig. 5.2 of section 5.3.4: the reconstruction errors l_fine (a), l_coarse (b) and l (c) of a pathway's
# autoencoders against each joint's error, one curve per sigma of the training set's error (Algorithms 5.1, 5.2).
#   python -m platform plan sweep=ch5_fig_5_2
#   python -m platform sweep=ch5_fig_5_2 launcher.workers=2
name: ch5_fig_5_2
family: binocular_offline
title: "Fig. 5.2: reconstruction errors against the joint errors, per sigma of the training set"
seeds: 1
joints: [vergence, cyclovergence, pan, tilt]   # joint-major: a partly run sweep has whole columns of the figure
sigmas: [0, 1, 2, 4, 8, 16]
workers: 2
# 300 batches of 64 from 4000 views per run (the thesis: 50 000 batches from 10 000, ch5_fig_5_2_thesis). Measured
# here on one thread: about 1 min per parvocellular run (vergence, cyclovergence) and 2.5 min per magnocellular one
# (pan, tilt), so the 24 runs are about 45 min of one core, under 25 min with two at once on two free cores.
overrides: [batches=300, samples=4000]
records: [bench/results/ch5_fig_5_2/runs]
# Section 5.3.4's findings, on the mean curves over the test textures (platform/families/binocular_offline_report.py
# has the measures). Errors in px (px/iteration for pan, tilt), deg for cyclovergence, on the grid [-16, 16] by 1.
findings:
  - {id: F1, claim: "the curves are V-shapes centred at 0", kind: v_centred, losses: [l_fine, l_coarse, l],
     tolerance: 1.0, depth: 0.05, share: 0.75}
  - {id: F2, claim: "the V is sharper as sigma falls", kind: sharper_as_sigma_falls, loss: l, at: 4.0,
     max_correlation: -0.8, share: 0.75}
  - {id: F3, claim: "the fine scale is sharper, the coarse scale wider", kind: fine_sharper_coarse_wider, at: 2.0,
     share: 0.75}
