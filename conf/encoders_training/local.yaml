# What the figures' grids ran here (2 shared CPU cores): the thesis's optimiser and batch size, 150 batches per network.
name: adam
batches: 150
batch_size: 128
lr: 0.001
