# TD3 (Fujimoto et al. 2018) from TorchRL's TD3Loss, with Chapter 6's preset=reference settings: the deterministic
# learner of section 4.2.2 (components/agents/online.py).
name: td3
hidden: [400, 300]    # actor and twin critics, ReLU (network=plain)
lr: 0.001             # Adam, actor and critics (SB3's default)
gamma: 0.99
tau: 0.005            # soft target update, on actor steps
batch_size: 256
buffer_size: 1000000  # transitions
random_steps: 250     # control steps of uniform-random actions (of all N worlds) before the first update
updates_per_step: 1   # gradient updates per control step of the N worlds
policy_delay: 2       # actor and targets every other update
exploration_std: 0.1  # N(0, 0.1) on every action
smoothing_std: 0.2    # target policy smoothing N(0, 0.2) ...
smoothing_clip: 0.5   # ... clipped at 0.5
alpha_init: 1.0       # read by sac only
