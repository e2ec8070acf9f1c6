"""Environments: the thesis's worlds (Chapters 4, 5 and 6) and the dm_control suite."""

from components.envs import arm_buttons, binocular, dmc, two_arms_cubes  # noqa: F401  (registration happens at import)
