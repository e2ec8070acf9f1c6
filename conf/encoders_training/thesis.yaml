# Section 3.3.5: each network is trained on 2500 batches of 128 with Adam at 1e-3.
name: adam
batches: 2500
batch_size: 128
lr: 0.001
