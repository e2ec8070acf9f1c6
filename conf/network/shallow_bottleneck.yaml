# A 3-layer policy with the tanh z layer (200 ReLU, d_z tanh, tanh output): what network=shallow was before it
# became the thesis code's layout (network=shallow). BN and H-TD3 can use it; runs measured as `shallow`
# before are this choice and keep their run keys.
defaults:
  - mlp
  - _self_
policy_hidden_high: [200]
policy_hidden_low: []
