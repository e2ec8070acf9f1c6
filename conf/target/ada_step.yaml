# ada-step TD (eq. 6.20).
name: ada_step
alpha: soft          # binary: the explore flag; soft: 1 - exp(-||noise|| / alpha_limit) (thesis code)
alpha_limit: 0.01
flag: current        # current: step i's own noise decides (thesis); next: step i+1's (on-policy truncation)
timing: insertion    # insertion: computed once when stored (thesis code); sample: at every update (standard TD3)
