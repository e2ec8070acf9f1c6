# Sections 3.3.6-3.3.8: 32 x 64 frames of two 7-DoF arms at random poses and velocities, and the right arm's
# joint positions and velocities. Generated once per parameter set, cached as <cache_dir>/<parameters>.npz.
name: two_arms
size: 20000           # training frames
test_size: 2000       # held-out frames
seed: 0
separation: 1.2       # m between the arms' bases
pose_fraction: 0.5    # joint positions uniform in this fraction of each joint's range
cache_dir: data/encoders
vision: conv          # section 3.3.7: conv = option 1 (conv E_v, deconv D_v trained jointly); pretrained = option 2
