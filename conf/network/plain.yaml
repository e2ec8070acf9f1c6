# TD3's networks (Fujimoto et al. 2018; SB3's defaults): policy Dense 400 ReLU, 300 ReLU, tanh output, with no
# bottleneck layer; twin critics 400-300 + linear. BN and H-TD3 need a bottleneck z: use mlp with them.
name: plain
policy_hidden: [400, 300]
critic_hidden: [400, 300]
policy_lr: 0.001     # SB3's default (Fujimoto et al.'s code: 3e-4)
critic_lr: 0.001
init: torch_default  # nn.Linear's, as PyTorch TD3s; glorot_uniform: Keras Dense's (the thesis code)
