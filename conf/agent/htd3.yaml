# H-TD3 (section 6.4.5, eqs. 6.25-6.35): the BN policy sliced at z into two chained TD3s. The high level
# maps (s, g) to z with its own critics Q_H(s, g, z) and discount gamma^n; the low level decodes z into
# the n actions, with critics on (intermediate state, goal, action). Noise goes on one level at a time.
# Every TD3 option of td3.yaml applies to both levels: gamma is the low level's per 0.2 s step (the high
# level uses gamma^n per movement), tau updates all four target networks, the target smoothing acts on z'
# and v' alike, and an item (one movement) is used by both levels.
defaults:
  - td3
  - override /exploration@_global_.exploration: bottleneck_noise
  - _self_
name: htd3
n: 5                      # actions per movement (one high-level step)
bottleneck: 5             # d_z, the high level's action
