# @package _global_
# The platform's defaults before the Chapter 6 code's details were read (python -m platform
# experiment=previous_defaults): the runs measured then, with their run keys (tracking.KEYS_ADDED_LATER).
env:
  buttons: mechanical
  base_z: 0.0
  home: [0, -20, 0, 110, 0, 90, 0]
  velocity_limit: [85, 85, 100, 75, 130, 135, 135]
  torque_limit: [320, 320, 176, 176, 110, 40, 40]
  kv: [86, 86, 40, 54, 19, 6.8, 6.8]
  armature: [0.8, 0.8, 0.4, 0.4, 0.2, 0.1, 0.1]
  gravity_compensation: true
  state_scales: limits
