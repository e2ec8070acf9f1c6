# Table 6.1 "shallow": a 3-layer policy (200 ReLU, d_z tanh, tanh output).
defaults:
  - mlp
  - _self_
policy_hidden_high: [200]
policy_hidden_low: []
