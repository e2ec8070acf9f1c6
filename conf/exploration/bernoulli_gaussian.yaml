# Eq. 6.19 (and 6.23-6.24 for where the noise goes).
name: bernoulli_gaussian
p_explore: 0.1       # probability that a policy call explores (per env)
action_std: 0.5      # truncated-normal std of the noise on each action
z_std: 0.2           # truncated-normal std of the noise on the bottleneck z
p_noise_on_z: 0.0    # Table 6.1's p_explore,H: when exploring, probability that the noise goes on z, not on the actions
