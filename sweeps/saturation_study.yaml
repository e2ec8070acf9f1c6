# How often the thesis's default TD3 saturates, and whether it recovers: bench/saturation_study.py's
# runs as a sweep, for a cluster (written by `bench/saturation_study.py --write-sweep`: edit the bench).
#   python -m platform sweep=saturation_study launcher=slurm seeds_per_process=8
#   .venv/bin/python bench/saturation_study.py --direction both --table-only   # the saturation table
name: saturation-study
kind: grid
budget: local
seeds: 16
metric: eval/success
rows:
- label: new default (original code's world and learner)
  base:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 16
- label: previous world and agent (experiment=previous_defaults)
  base:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - experiment=previous_defaults
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 16
- label: new default, agent.actor_first_round=0
  base:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - agent.actor_first_round=0
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 8
- label: new default, env.buttons=mechanical
  base:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - env.buttons=mechanical
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 8
- label: new default, env.base_z=0.0
  base:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - env.base_z=0.0
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 8
- label: new default, env.home=[0,-20,0,110,0,90,0]
  base:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - env.home=[0,-20,0,110,0,90,0]
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 8
- label: new default, env.velocity_limit=[85,85,100,75,130,135,135]
  base:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - env.velocity_limit=[85,85,100,75,130,135,135]
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 8
- label: new default, env.torque_limit=[320,320,176,176,110,40,40]
  base:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - env.torque_limit=[320,320,176,176,110,40,40]
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 8
- label: new default, env.state_scales=limits
  base:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - env.state_scales=limits
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 8
- label: new default, agent.actor_loss_reduction=mean
  base:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - agent.actor_loss_reduction=mean
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 8
- label: new default, agent.optimizer=torch_adam
  base:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - agent.optimizer=torch_adam
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 8
- label: new default, agent.clip_smoothed_action=true
  base:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - agent.clip_smoothed_action=true
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 8
- label: new default, exploration.noise_norm=before_clip
  base:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - exploration.noise_norm=before_clip
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 8
- label: previous defaults, agent.actor_first_round=1
  base:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - experiment=previous_defaults
  - agent.actor_first_round=1
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 8
- label: previous defaults, env.buttons=sensor
  base:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - experiment=previous_defaults
  - env.buttons=sensor
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 8
- label: previous defaults, env.base_z=-0.079
  base:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - experiment=previous_defaults
  - env.base_z=-0.079
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 8
- label: previous defaults, env.home=[0,0,0,0,0,0,0]
  base:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - experiment=previous_defaults
  - env.home=[0,0,0,0,0,0,0]
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 8
- label: previous defaults, env.velocity_limit=[110,110,128,128,204,184,184]
  base:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - experiment=previous_defaults
  - env.velocity_limit=[110,110,128,128,204,184,184]
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 8
- label: previous defaults, env.torque_limit=[176,176,100,100,100,38,38]
  base:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - experiment=previous_defaults
  - env.torque_limit=[176,176,100,100,100,38,38]
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 8
- label: previous defaults, env.gravity_compensation=false
  base:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - experiment=previous_defaults
  - env.gravity_compensation=false
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 8
- label: previous defaults, env.state_scales=original
  base:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - experiment=previous_defaults
  - env.state_scales=original
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 8
- label: previous defaults, agent.actor_loss_reduction=sum
  base:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - experiment=previous_defaults
  - agent.actor_loss_reduction=sum
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 8
- label: previous defaults, agent.optimizer=keras_adam
  base:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - experiment=previous_defaults
  - agent.optimizer=keras_adam
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 8
- label: previous defaults, agent.clip_smoothed_action=false
  base:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - experiment=previous_defaults
  - agent.clip_smoothed_action=false
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 8
- label: previous defaults, exploration.noise_norm=after_clip
  base:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - experiment=previous_defaults
  - exploration.noise_norm=after_clip
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 8
- label: new default, p_explore 1.0
  base:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  param: exploration.p_explore
  values:
  - 1.0
  seeds: 8
- label: new default, precision=bf16
  base:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - precision=bf16
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 4
- label: new default, network=low_lr (policy LR 1e-4)
  base:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - network=low_lr
  param: exploration.p_explore
  values:
  - 0.1
  seeds: 4
