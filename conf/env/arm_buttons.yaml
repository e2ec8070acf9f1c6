# The thesis's world (section 6.5.1): a 7-DoF arm and 4 latching push buttons; see components/envs/arm_buttons.
name: arm_buttons
num_envs: 40
num_threads: null   # MuJoCo rollout threads; null: all cores
