"""Environments: the thesis's arm-and-buttons world and the dm_control suite."""

from components.envs import arm_buttons, dmc, two_arms_cubes  # noqa: F401  (registration happens at import)
