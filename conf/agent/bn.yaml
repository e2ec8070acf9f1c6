# BN (section 6.4.4, eqs. 6.21-6.24): AS with n = 5 and a d_z = 5 bottleneck; when exploring, the noise
# goes on z with probability exploration.p_noise_on_z (Table 6.1's p_explore,H), else on the actions.
defaults:
  - td3
  - override /exploration@_global_.exploration: bottleneck_noise
  - _self_
n: 5
bottleneck: 5
