# Table 6.1 "low LR": policy learning rate 1e-4.
defaults:
  - mlp
  - _self_
policy_lr: 0.0001
