# A dm_control suite task, to check any agent on a standard benchmark: env=dmc env.task=cheetah-run
name: dmc
task: cheetah-run
num_envs: 40
action_repeat: 1
episode_steps: null   # null: the task's own time limit
