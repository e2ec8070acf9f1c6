# H-TD3 (section 6.4.5, eqs. 6.25-6.35): the BN policy sliced at z into two chained TD3s. The high level
# maps (s, g) to z with its own critics Q_H(s, g, z) and discount gamma^n; the low level decodes z into
# the n actions, with critics on (intermediate state, goal, action). Noise goes on one level at a time.
defaults:
  - override /exploration@_global_.exploration: bottleneck_noise
  - _self_
name: htd3
n: 5                      # actions per movement (one high-level step)
bottleneck: 5             # d_z, the high level's action
gamma: 0.965              # low level, per 0.2 s step; the high level uses gamma^n per movement
tau: 0.01                 # soft target update of all four target networks, after every training step
target_smoothing_std: 0.01   # on the target actions of both levels (z' and v')
huber_delta: 1.0
batch_size: 256
critic_uses_per_item: 8   # an item is one movement, used by both levels
actor_schedule: every_other_round
