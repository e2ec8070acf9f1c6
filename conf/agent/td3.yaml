# TD3 `default` (section 6.4.1); AS is n > 1 (6.4.2), BN a small bottleneck (6.4.4).
name: td3
n: 1                      # actions per movement (policy output length)
bottleneck: 200           # d_z, the tanh layer in the middle of the policy
gamma: 0.965              # per 0.2 s step (0.83666 per second)
tau: 0.01                 # soft target update, after every training step
target_smoothing_std: 0.01
huber_delta: 1.0          # critic loss is Huber (TensorFlow's default delta)
batch_size: 256
critic_uses_per_item: 8   # critic steps until n_updates * batch / items collected >= 8
actor_schedule: every_other_round   # or every_other_update (TD3's policy delay)
