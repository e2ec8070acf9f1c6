# DQN on the codes of the two pathways' encoders, one critic per joint, rewarded by eq. 5.15 (section 5.4.1, Tables
# B.1-B.2; components/agents/aec.py).
name: dqn
gamma: 0.0            # Table B.2
epsilon: 0.05         # epsilon-greedy (section 5.4.2)
reward_scale: 600.0   # C of eq. 5.15 (Table B.2)
encoder_lr: 0.0005    # Adam (Table B.2)
critic_lr: 0.0005     # Adam (Table B.2)
batch_size: 200       # transitions (Table B.2)
buffer_size: 1000     # transitions (Table B.2)
critic_filters: 32    # of each scale's 2x2 convolution: not in the thesis
critic_hidden: 200    # FC 200 (Table B.1)
action_counts: [9, 9, 9, 5]  # pan, tilt, vergence, cyclovergence (Table B.2's action sets)
