# The Chapter 4 world (section 4.2.2, Fig. 4.1 a): two 2-link arms with skin and three pushable cubes, planar.
# The thesis gives none of these numbers; components/envs/two_arms_cubes/model.py says why each is what it is.
name: two_arms_cubes
num_envs: 8
num_threads: null     # MuJoCo rollout threads; null: all cores
control_period: 0.05  # s per action
timestep: 0.005       # s per physics step
base_x: 0.25          # m, shoulders at (-base_x, 0) and (+base_x, 0)
link_length: 0.2      # m
link_radius: 0.02     # m, capsules
link_mass: 0.2        # kg
base_radius: 0.04     # m
elbow_range: 150.0    # +- deg; shoulders turn without limit
torque_limit: [0.5, 0.25]   # N m (shoulder, elbow): an action of +-1
damping: [0.08, 0.04]       # N m s/rad: top speed torque_limit / damping = 6.25 rad/s
armature: [0.002, 0.002]    # kg m^2
cube_size: 0.06       # m, edge
cube_mass: 0.1        # kg
floor_friction: 0.5   # mu under a cube
contact_friction: 0.5 # mu of arm-cube, cube-cube, cube-wall contacts
arena_half: [0.72, 0.47]    # m, inner half-extent of the walls in x, y
episode_steps: 200    # 10 s
cube_reach: 0.38      # m, cubes start this close to a shoulder
