# Eq. 6.19 (and 6.23-6.24 for where the noise goes).
name: bernoulli_gaussian
p_explore: 0.1       # probability that a policy call explores (per env); TD3: 1.0 (noise on every step)
action_std: 0.5      # std of the noise on each action; TD3: 0.1
z_std: 0.2           # std of the noise on the bottleneck z
p_noise_on_z: 0.0    # Table 6.1's p_explore,H: when exploring, probability that the noise goes on z, not on the actions
noise: truncated_normal   # truncated at 2 std (the thesis code's TensorFlow truncated_normal); normal: untruncated (TD3)
noise_norm: after_clip    # ada-step's ||noise_i|| (soft alpha): of clip(a + e) - a (the thesis code), or before_clip: of e
