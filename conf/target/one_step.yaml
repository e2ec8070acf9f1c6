# 1-step TD (eqs. 6.12-6.13). alpha and flag do not apply (alpha = 1) but are kept so presets can set them.
name: one_step
alpha: binary
alpha_limit: 0.01
flag: current
timing: insertion    # insertion: computed once when stored (thesis code); sample: at every update (standard TD3)
