# Seconds: checks that a composition runs at all, learns nothing.
name: adam
batches: 5
batch_size: 16
lr: 0.001
