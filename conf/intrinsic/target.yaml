# Fig. 4.1 (c, d): r = -|e - e*|, e* = 0.01 (c); intrinsic.target_error=0.015 gives (d).
name: prediction_error
mode: target
target_error: 0.01    # e*, read by mode=target only
hidden: [256, 256]    # the forward model's hidden layers (ReLU); it predicts s' - s
lr: 0.001             # Adam
updates: 1            # Adam steps on each batch of fresh transitions (one per world per control step)
