# Section 6.5.3 / facts file: policy 200-200-d_z(tanh)-200-200-tanh, critics 4 x 500 + linear.
name: mlp
policy_hidden_high: [200, 200]   # before the bottleneck z
policy_hidden_low: [200, 200]    # after it
critic_hidden: [500, 500, 500, 500]
policy_lr: 0.001
critic_lr: 0.001
init: glorot_uniform   # Keras Dense's default, as in the thesis's TensorFlow code; torch_default: nn.Linear's
