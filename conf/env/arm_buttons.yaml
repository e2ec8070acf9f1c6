# The thesis's world (section 6.5.1): a 7-DoF arm and 4 latching buttons; see components/envs/arm_buttons.
# Defaults are the Chapter 6 code's world; experiment=previous_defaults selects the world measured before
# (mechanical buttons, the bent home pose, the iiwa datasheet's limits). Other WorldSpec fields: +env.<field>=...
name: arm_buttons
num_envs: 40
num_threads: null   # MuJoCo rollout threads; null: all cores
buttons: sensor     # sensor: static disc + proximity band read per control step, debounce 5; mechanical: spring caps
base_z: -0.079      # m, arm base relative to the floor top (J2 0.28 m above the floor)
home: [0, 0, 0, 0, 0, 0, 0]                          # deg, upright
velocity_limit: [110, 110, 128, 128, 204, 184, 184]  # deg/s; an action of +-1 is the limit
torque_limit: [176, 176, 100, 100, 100, 38, 38]      # N m
kv: [87, 220, 42, 122, 21, 13, 10]                   # N m s/rad, velocity servo gain: (armature + least inertia) / dt
armature: [0.8, 0.8, 0.4, 0.4, 0.2, 0.1, 0.1]        # kg m^2
gravity_compensation: true   # the servos hold gravity within the torque limits (false: the arm sags under gravity)
state_scales: original       # original: the Chapter 6 code's fixed scales; limits: range, velocity and torque limits
