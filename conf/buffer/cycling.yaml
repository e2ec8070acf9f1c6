# Thesis code: random-slot overwrites once full, batches read as consecutive chunks cycling through the buffer.
name: cycling
capacity: 100000
