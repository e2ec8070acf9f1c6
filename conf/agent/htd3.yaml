# H-TD3 (section 6.4.5, eqs. 6.25-6.35): the BN policy sliced at z into two chained TD3s. The high level
# maps (s, g) to z with its own critics Q_H(s, g, z) and discount gamma^n; the low level decodes z into
# the n actions, with critics on (intermediate state, goal, action). Noise goes on one level at a time.
# Every TD3 option applies to both levels; conf/agent/td3.yaml says what each one is and its TD3 value.
defaults:
  - override /exploration@_global_.exploration: bottleneck_noise
  - _self_
name: htd3
n: 5                      # actions per movement (one high-level step)
bottleneck: 5             # d_z, the high level's action
gamma: 0.965              # low level, per 0.2 s step; the high level uses gamma^n per movement
tau: 0.01                 # soft target update of all four target networks
target_smoothing_std: 0.01   # on the target actions of both levels (z' and v')
target_smoothing_noise: truncated_normal
target_smoothing_clip: 0.5
clip_smoothed_action: false  # z' and v' alike
huber_delta: 1.0
critic_loss: huber
actor_critics: mean
actor_loss_reduction: sum
target_update: every_step
optimizer: keras_adam
batch_size: 256
critic_uses_per_item: 8   # an item is one movement, used by both levels
actor_schedule: every_other_round
actor_first_round: 1
schedule: rounds
update_every_steps: 1
random_warmup_steps: 0
