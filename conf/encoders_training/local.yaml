# What the figures' grids ran here (2 shared CPU cores): the thesis's optimiser and batch size, 100 batches per network.
name: adam
batches: 100
batch_size: 128
lr: 0.001
