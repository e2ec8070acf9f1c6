# Sections 3.3.6-3.3.8: 32 x 64 frames of two 7-DoF arms at random poses and velocities, and the right arm's
# joint positions and velocities. Generated once per parameter set, cached as <cache_dir>/<parameters>.npz.
name: two_arms
size: 20000           # training frames
test_size: 2000       # held-out frames
seed: 0
separation: 1.2       # m between the arms' bases
pose_fraction: 0.5    # joint positions uniform in this fraction of each joint's range
# The thesis does not give its camera. This one frames both arms whole and makes the mean-frame error of each half
# about the thesis's chance level of 0.027 (section 3.4.3; bench/diagnostics/two_arms_chance.py --cameras).
camera_distance: 1.7  # m in front of the arms' plane, looking at them 7 deg down
camera_height: 0.95   # m
fovy: 45              # deg, vertical field of view
cache_dir: data/encoders
vision: conv          # section 3.3.7: conv = option 1 (conv E_v, deconv D_v trained jointly); pretrained = option 2
# Not the thesis's (which leaves the frames' scale unsaid), an option: true z-scores the frames (minus the mean frame,
# over one pixel std), as eq. 3.3 does the synthetic modalities, so that eq. 3.26's frame term weighs as much as
# proprioception's. Frame errors are still reported in [-1, 1] pixel units. docs/chapter3.md says why.
standardize_frames: false
