# Fig. 4.1 (e): r = e, the forward model's prediction error (components/intrinsic.py).
name: prediction_error
mode: maximize
target_error: 0.01    # e*, read by mode=target only
hidden: [256, 256]    # the forward model's hidden layers (ReLU); it predicts s' - s
lr: 0.001             # Adam
updates: 1            # Adam steps on each batch of fresh transitions (one per world per control step)
