# SAC (Haarnoja et al. 2018) from TorchRL's SACLoss, with TorchRL's sota-implementations settings: the stochastic
# learner of section 4.2.2 (components/agents/online.py).
name: sac
hidden: [256, 256]    # actor and twin critics, ReLU
lr: 0.0003            # Adam, every network and the entropy temperature
gamma: 0.99
tau: 0.005            # soft target update
batch_size: 256
buffer_size: 1000000  # transitions
random_steps: 250     # control steps of uniform-random actions (of all N worlds) before the first update
updates_per_step: 1   # gradient updates per control step of the N worlds
policy_delay: 1       # actor every update
alpha_init: 1.0       # entropy temperature, tuned towards the target entropy -dim(A)
exploration_std: 0.1  # read by td3 only: SAC samples its own policy
smoothing_std: 0.2    # read by td3 only
smoothing_clip: 0.5   # read by td3 only
