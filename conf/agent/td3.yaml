# TD3 `default` (section 6.4.1); AS is n > 1 (6.4.2), BN a small bottleneck (6.4.4).
# Values: the thesis code's (facts file); comments give the alternative and TD3's (Fujimoto et al. 2018, SB3).
name: td3
n: 1                      # actions per movement (policy output length)
bottleneck: 200           # d_z, the tanh layer in the middle of the policy
gamma: 0.965              # per 0.2 s step (0.83666 per second); TD3: 0.99
tau: 0.01                 # soft target update; TD3: 0.005
target_smoothing_std: 0.01   # TD3: 0.2
target_smoothing_noise: truncated_normal   # truncated at 2 std (TensorFlow's truncated_normal); TD3: clipped_normal = N(0, std) clipped at +-target_smoothing_clip
target_smoothing_clip: 0.5                 # clipped_normal only; TD3: 0.5
clip_smoothed_action: false                # clip the smoothed target action to [-1, 1]: the thesis code does not, TD3 does (true)
huber_delta: 1.0          # critic loss huber: TensorFlow's default delta
critic_loss: huber        # huber: averaged over both critics (thesis code); mse: batch-mean squared error summed over both critics (TD3)
actor_critics: mean       # actor objective: mean of both critics (thesis); q1: Q1 only (TD3)
actor_loss_reduction: sum # over the batch: sum (thesis code: -sum of (Q1 + Q2)/2); mean (TD3)
target_update: every_step # soft target updates after every update (thesis code); actor_steps: on actor updates only (TD3)
optimizer: keras_adam     # keras_adam: TensorFlow's Adam, eps 1e-7 added to sqrt of the uncorrected v (thesis code); torch_adam (eps 1e-8)
batch_size: 256
critic_uses_per_item: 8   # critic steps until n_updates * batch / items collected >= 8
actor_schedule: every_other_round   # every_other_update: updates 0, 2, 4, ...; td3_policy_delay: 1, 3, 5, ... (TD3's code and SB3: policy delay 2)
actor_first_round: 1      # no actor step in rounds before this one (a round is num_envs episodes): the thesis code's actor starts in round 1; TD3: 0
schedule: rounds          # rounds: collect num_envs episodes, then all updates (thesis); interleaved: updates every update_every_steps control steps (TD3)
update_every_steps: 1     # interleaved only: control steps of the world batch between update bursts (same replay ratio)
random_warmup_steps: 0    # uniform-random actions for the first K control steps of the world batch (thesis: none; TD3 paper: 10000 env steps)
