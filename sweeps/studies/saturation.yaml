# How often the thesis's `default` TD3 (agent=td3 target=ada_step, p_explore 0.1) saturates in the arm-and-buttons
# world, and whether it recovers: 16 seeds of the default (the original code's world and learner) and of
# experiment=previous_defaults, 8 seeds of each world or learner difference switched back alone, p_explore 1.0,
# bf16 and policy LR 1e-4; 2000 episodes, evaluated every 80. The 16 runs finished by 2026-12-15 left no run
# records; what they measured is bench/results/saturation_study/table_2026-12-15.md.
#   python -m platform plan sweep=studies/saturation
#   python -m platform sweep=studies/saturation launcher=slurm seeds_per_process=8
#   python -m platform report sweep=studies/saturation   # tables.md: saturation at 160, 400, 800, 2000 episodes
name: saturation-study
kind: grid
budget: local
seeds: 16
metric: eval/success
tables:
- kind: saturation
  title: Saturation and recovery over seeds
  episodes:
  - 160
  - 400
  - 800
  - 2000
  final:
  - success
- kind: iqm
  title: Mean evaluation success per run
rows:
- label: new default (original code's world and learner)
  overrides:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - exploration.p_explore=0.1
  seeds: 16
- label: previous world and agent (experiment=previous_defaults)
  overrides:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - experiment=previous_defaults
  - exploration.p_explore=0.1
  seeds: 16
- label: new default, agent.actor_first_round=0
  overrides:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - agent.actor_first_round=0
  - exploration.p_explore=0.1
  seeds: 8
- label: new default, env.buttons=mechanical
  overrides:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - env.buttons=mechanical
  - exploration.p_explore=0.1
  seeds: 8
- label: new default, env.base_z=0.0
  overrides:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - env.base_z=0.0
  - exploration.p_explore=0.1
  seeds: 8
- label: new default, env.home=[0,-20,0,110,0,90,0]
  overrides:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - env.home=[0,-20,0,110,0,90,0]
  - exploration.p_explore=0.1
  seeds: 8
- label: new default, env.velocity_limit=[85,85,100,75,130,135,135]
  overrides:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - env.velocity_limit=[85,85,100,75,130,135,135]
  - exploration.p_explore=0.1
  seeds: 8
- label: new default, env.torque_limit=[320,320,176,176,110,40,40]
  overrides:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - env.torque_limit=[320,320,176,176,110,40,40]
  - exploration.p_explore=0.1
  seeds: 8
- label: new default, env.state_scales=limits
  overrides:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - env.state_scales=limits
  - exploration.p_explore=0.1
  seeds: 8
- label: new default, agent.actor_loss_reduction=mean
  overrides:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - agent.actor_loss_reduction=mean
  - exploration.p_explore=0.1
  seeds: 8
- label: new default, agent.optimizer=torch_adam
  overrides:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - agent.optimizer=torch_adam
  - exploration.p_explore=0.1
  seeds: 8
- label: new default, agent.clip_smoothed_action=true
  overrides:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - agent.clip_smoothed_action=true
  - exploration.p_explore=0.1
  seeds: 8
- label: new default, exploration.noise_norm=before_clip
  overrides:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - exploration.noise_norm=before_clip
  - exploration.p_explore=0.1
  seeds: 8
- label: previous defaults, agent.actor_first_round=1
  overrides:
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
  - exploration.p_explore=0.1
  seeds: 8
- label: previous defaults, env.buttons=sensor
  overrides:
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
  - exploration.p_explore=0.1
  seeds: 8
- label: previous defaults, env.base_z=-0.079
  overrides:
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
  - exploration.p_explore=0.1
  seeds: 8
- label: previous defaults, env.home=[0,0,0,0,0,0,0]
  overrides:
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
  - exploration.p_explore=0.1
  seeds: 8
- label: previous defaults, env.velocity_limit=[110,110,128,128,204,184,184]
  overrides:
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
  - exploration.p_explore=0.1
  seeds: 8
- label: previous defaults, env.torque_limit=[176,176,100,100,100,38,38]
  overrides:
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
  - exploration.p_explore=0.1
  seeds: 8
- label: previous defaults, env.gravity_compensation=false
  overrides:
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
  - exploration.p_explore=0.1
  seeds: 8
- label: previous defaults, env.state_scales=original
  overrides:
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
  - exploration.p_explore=0.1
  seeds: 8
- label: previous defaults, agent.actor_loss_reduction=sum
  overrides:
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
  - exploration.p_explore=0.1
  seeds: 8
- label: previous defaults, agent.optimizer=keras_adam
  overrides:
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
  - exploration.p_explore=0.1
  seeds: 8
- label: previous defaults, agent.clip_smoothed_action=false
  overrides:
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
  - exploration.p_explore=0.1
  seeds: 8
- label: previous defaults, exploration.noise_norm=after_clip
  overrides:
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
  - exploration.p_explore=0.1
  seeds: 8
- label: new default, p_explore 1.0
  overrides:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - exploration.p_explore=1.0
  seeds: 8
- label: new default, precision=bf16
  overrides:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - precision=bf16
  - exploration.p_explore=0.1
  seeds: 4
- label: new default, network=low_lr (policy LR 1e-4)
  overrides:
  - agent=td3
  - target=ada_step
  - env=arm_buttons
  - env.num_threads=1
  - budget.eval_every_rounds=2
  - threads=1
  - progress=false
  - budget.episodes=2000
  - network=low_lr
  - exploration.p_explore=0.1
  seeds: 4
