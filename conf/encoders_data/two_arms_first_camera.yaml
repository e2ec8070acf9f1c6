# The two-arms data seen by its first camera (components/encoders/realistic.py: FIRST_CAMERA), 3.4 m away with a
# 40 deg field of view: each arm a line 1-2 px wide. The camera of the runs in bench/results/ch3_two_arms and of the
# first size curve (bench/results/ch3_two_arms_size/first_camera).
defaults:
  - two_arms
camera_distance: 3.4
camera_height: 0.8
fovy: 40
