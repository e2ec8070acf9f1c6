# The Chapter 5 world (sections 5.3.3, 5.4.2, Table B.2): two eyes on a pan-tilt head before a moving textured
# screen. components/envs/binocular/world.py (BinocularSpec) says which values are the thesis's and why the rest are
# what they are.
name: binocular
num_envs: 20          # the thesis's pool of parallel simulations (section 5.4.2)
device: cpu           # cpu or cuda: where the state lives and the homography renderer runs
baseline: 0.068       # m between the eyes
fine_fov: 9.0         # deg, fine camera's opening angle
coarse_fov: 27.0      # deg, coarse camera's
resolution: 32        # px per side, both scales
pan_range: [-10.0, 10.0]           # deg
tilt_range: [-10.0, 10.0]          # deg
vergence_range: [0.0, 20.0]        # deg
cyclovergence_range: [-10.0, 10.0] # deg
screen_distance: [0.5, 5.0]        # m, drawn at reset
screen_speed: [0.0, 4.0]           # px/iteration, drawn at reset (direction uniform in [0, 360) deg)
fixation_distance: [0.5, 5.0]      # m, the reset vergence fixates a distance drawn here
cyclovergence_reset: [-5.0, 5.0]   # deg, drawn at reset
episode_steps: 10     # iterations
screen_angle: 60.0    # deg the square screen subtends (not in the thesis)
texture_size: 256     # texels per side (not in the thesis)
procedural_textures: 16  # 1/f noise textures beside scikit-image's 12 natural images
renderer: homography  # homography (batched torch, training) or mujoco (offscreen OpenGL, the reference)
