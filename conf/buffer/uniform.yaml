# Standard TD3: FIFO overwrites, uniform random batches.
name: uniform
capacity: 100000
