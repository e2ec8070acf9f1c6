# Table 6.1 "shallow", as the thesis code built it (facts file): policy Dense 200 ReLU, Dense 200 ReLU, tanh
# output, no bottleneck layer; the thesis's critics. The platform's earlier 3-layer policy with a tanh z layer
# (200 ReLU, d_z tanh, tanh output) is network=shallow_bottleneck.
defaults:
  - plain
  - _self_
policy_hidden: [200, 200]
critic_hidden: [500, 500, 500, 500]
init: glorot_uniform
