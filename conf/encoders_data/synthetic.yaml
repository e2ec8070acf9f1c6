# Section 3.3.1: x_m ~ N(0, I_{d_m}) shared, x_{e,i} ~ N(0, I_{d_e}) for each of n modalities, views through
# random 3-layer MLPs of output size d_y = k (d_m + d_e); the default experiment of section 3.3.5.
name: synthetic
n: 2
d_m: 4
d_e: 4
k: 10
train_size: 20000     # fixed training set, separate from the test set
test_size: 5000       # held-out set for r_m, r_e
stats_size: 100000    # sample on which mu_i, sigma_i are estimated
