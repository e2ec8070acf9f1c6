# Eqs. 6.23-6.24 for BN and H-TD3: when exploring, noise on z (std z_std) with probability p_noise_on_z,
# else on the actions (std action_std). Table 6.1 sweeps p_noise_on_z (p_explore,H) in 0, 0.2, 0.5, 0.8, 1.
defaults:
  - bernoulli_gaussian
  - _self_
p_noise_on_z: 0.5
