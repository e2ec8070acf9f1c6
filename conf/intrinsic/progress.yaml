# Fig. 4.2 (c): r = e before minus e after the forward model's update on the same transitions (learning progress).
name: prediction_error
mode: progress
target_error: 0.01    # e*, read by mode=target only
hidden: [256, 256]    # the forward model's hidden layers (ReLU); it predicts s' - s
lr: 0.001             # Adam
updates: 1            # Adam steps on each batch of fresh transitions (one per world per control step)
