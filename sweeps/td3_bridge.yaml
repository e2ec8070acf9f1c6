# The bridge from preset=reference to the thesis's TD3: bench/td3_bridge.py's platform runs as a sweep,
# for a cluster (written by `bench/td3_bridge.py --write-sweep`: edit the bench). SB3's row is not a
# platform run: `bench/td3_bridge.py --rows sb3_rounds` runs it.
#   python -m platform sweep=td3_bridge launcher=slurm seeds_per_process=8
#   .venv/bin/python bench/td3_bridge.py --table-only   # the bridge table
name: td3-bridge
kind: grid
budget: local
seeds: 8
metric: eval/success
rows:
- label: 'cartpole: preset=reference'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  param: budget.episodes
  values:
  - 400
- label: 'cartpole: + the round schedule (40 episodes, then all updates)'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - agent.schedule=rounds
  param: budget.episodes
  values:
  - 400
- label: 'cartpole: + truncated exploration noise'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - exploration.noise=truncated_normal
  param: budget.episodes
  values:
  - 400
- label: 'cartpole: + no random warm-up'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - agent.random_warmup_steps=0
  param: budget.episodes
  values:
  - 400
- label: 'cartpole: + actor from round 1 (not round 0)'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - agent.actor_first_round=1
  param: budget.episodes
  values:
  - 400
- label: 'cartpole: + glorot-uniform init'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - network.init=glorot_uniform
  param: budget.episodes
  values:
  - 400
- label: 'cartpole: + bottleneck policy, 4x500 critics (network=mlp)'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - network=mlp
  - network.init=torch_default
  param: budget.episodes
  values:
  - 400
- label: 'cartpole: + Huber critic loss'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - agent.critic_loss=huber
  param: budget.episodes
  values:
  - 400
- label: 'cartpole: + thesis gamma 0.965, tau 0.01, smoothing truncated N(0, 0.01)'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - agent.gamma=0.965
  - agent.tau=0.01
  - agent.target_smoothing_std=0.01
  - agent.target_smoothing_noise=truncated_normal
  param: budget.episodes
  values:
  - 400
- label: 'cartpole: + actor loss on the mean of both critics'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - agent.actor_critics=mean
  param: budget.episodes
  values:
  - 400
- label: 'cartpole: + target updates after every critic step'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - agent.target_update=every_step
  param: budget.episodes
  values:
  - 400
- label: 'cartpole: + policy LR 1e-4 (vs 1e-3)'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - network.policy_lr=0.0001
  param: budget.episodes
  values:
  - 400
- label: 'cartpole: + the rest of the thesis preset'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - buffer=cycling
  - target.timing=insertion
  - target.flag=current
  - target.alpha=soft
  - exploration.p_explore=0.1
  - exploration.action_std=0.5
  - agent.actor_schedule=every_other_round
  - agent.actor_loss_reduction=sum
  - agent.optimizer=keras_adam
  - agent.clip_smoothed_action=false
  param: budget.episodes
  values:
  - 400
- label: 'cartpole: + ... + the round schedule (40 episodes, then all updates)'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - agent.schedule=rounds
  param: budget.episodes
  values:
  - 400
- label: 'cartpole: + ... + truncated exploration noise'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - agent.schedule=rounds
  - exploration.noise=truncated_normal
  param: budget.episodes
  values:
  - 400
- label: 'cartpole: + ... + no random warm-up'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - agent.schedule=rounds
  - exploration.noise=truncated_normal
  - agent.random_warmup_steps=0
  param: budget.episodes
  values:
  - 400
- label: 'cartpole: + ... + actor from round 1 (not round 0)'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - agent.schedule=rounds
  - exploration.noise=truncated_normal
  - agent.random_warmup_steps=0
  - agent.actor_first_round=1
  param: budget.episodes
  values:
  - 400
- label: 'cartpole: + ... + glorot-uniform init'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - agent.schedule=rounds
  - exploration.noise=truncated_normal
  - agent.random_warmup_steps=0
  - agent.actor_first_round=1
  - network.init=glorot_uniform
  param: budget.episodes
  values:
  - 400
- label: 'cartpole: + ... + bottleneck policy, 4x500 critics (network=mlp)'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - agent.schedule=rounds
  - exploration.noise=truncated_normal
  - agent.random_warmup_steps=0
  - agent.actor_first_round=1
  - network.init=glorot_uniform
  - network=mlp
  param: budget.episodes
  values:
  - 400
- label: 'cartpole: + ... + Huber critic loss'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - agent.schedule=rounds
  - exploration.noise=truncated_normal
  - agent.random_warmup_steps=0
  - agent.actor_first_round=1
  - network.init=glorot_uniform
  - network=mlp
  - agent.critic_loss=huber
  param: budget.episodes
  values:
  - 400
- label: 'cartpole: + ... + thesis gamma 0.965, tau 0.01, smoothing truncated N(0, 0.01)'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - agent.schedule=rounds
  - exploration.noise=truncated_normal
  - agent.random_warmup_steps=0
  - agent.actor_first_round=1
  - network.init=glorot_uniform
  - network=mlp
  - agent.critic_loss=huber
  - agent.gamma=0.965
  - agent.tau=0.01
  - agent.target_smoothing_std=0.01
  - agent.target_smoothing_noise=truncated_normal
  param: budget.episodes
  values:
  - 400
- label: 'cartpole: + ... + actor loss on the mean of both critics'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - agent.schedule=rounds
  - exploration.noise=truncated_normal
  - agent.random_warmup_steps=0
  - agent.actor_first_round=1
  - network.init=glorot_uniform
  - network=mlp
  - agent.critic_loss=huber
  - agent.gamma=0.965
  - agent.tau=0.01
  - agent.target_smoothing_std=0.01
  - agent.target_smoothing_noise=truncated_normal
  - agent.actor_critics=mean
  param: budget.episodes
  values:
  - 400
- label: 'cartpole: + ... + target updates after every critic step'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - agent.schedule=rounds
  - exploration.noise=truncated_normal
  - agent.random_warmup_steps=0
  - agent.actor_first_round=1
  - network.init=glorot_uniform
  - network=mlp
  - agent.critic_loss=huber
  - agent.gamma=0.965
  - agent.tau=0.01
  - agent.target_smoothing_std=0.01
  - agent.target_smoothing_noise=truncated_normal
  - agent.actor_critics=mean
  - agent.target_update=every_step
  param: budget.episodes
  values:
  - 400
- label: 'cartpole: + ... + the rest of the thesis preset'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - agent.schedule=rounds
  - exploration.noise=truncated_normal
  - agent.random_warmup_steps=0
  - agent.actor_first_round=1
  - network.init=glorot_uniform
  - network=mlp
  - agent.critic_loss=huber
  - agent.gamma=0.965
  - agent.tau=0.01
  - agent.target_smoothing_std=0.01
  - agent.target_smoothing_noise=truncated_normal
  - agent.actor_critics=mean
  - agent.target_update=every_step
  - buffer=cycling
  - target.timing=insertion
  - target.flag=current
  - target.alpha=soft
  - exploration.p_explore=0.1
  - exploration.action_std=0.5
  - agent.actor_schedule=every_other_round
  - agent.actor_loss_reduction=sum
  - agent.optimizer=keras_adam
  - agent.clip_smoothed_action=false
  param: budget.episodes
  values:
  - 400
- label: 'cartpole: the whole chain + policy LR 1e-4'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - agent.schedule=rounds
  - exploration.noise=truncated_normal
  - agent.random_warmup_steps=0
  - agent.actor_first_round=1
  - network.init=glorot_uniform
  - network=mlp
  - agent.critic_loss=huber
  - agent.gamma=0.965
  - agent.tau=0.01
  - agent.target_smoothing_std=0.01
  - agent.target_smoothing_noise=truncated_normal
  - agent.actor_critics=mean
  - agent.target_update=every_step
  - network.policy_lr=0.0001
  - buffer=cycling
  - target.timing=insertion
  - target.flag=current
  - target.alpha=soft
  - exploration.p_explore=0.1
  - exploration.action_std=0.5
  - agent.actor_schedule=every_other_round
  - agent.actor_loss_reduction=sum
  - agent.optimizer=keras_adam
  - agent.clip_smoothed_action=false
  param: budget.episodes
  values:
  - 400
- label: 'arm: preset=reference'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  param: budget.episodes
  values:
  - 400
- label: 'arm: + the round schedule (40 episodes, then all updates)'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - agent.schedule=rounds
  param: budget.episodes
  values:
  - 400
- label: 'arm: + truncated exploration noise'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - exploration.noise=truncated_normal
  param: budget.episodes
  values:
  - 400
- label: 'arm: + no random warm-up'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - agent.random_warmup_steps=0
  param: budget.episodes
  values:
  - 400
- label: 'arm: + actor from round 1 (not round 0)'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - agent.actor_first_round=1
  param: budget.episodes
  values:
  - 400
- label: 'arm: + glorot-uniform init'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - network.init=glorot_uniform
  param: budget.episodes
  values:
  - 400
- label: 'arm: + bottleneck policy, 4x500 critics (network=mlp)'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - network=mlp
  - network.init=torch_default
  param: budget.episodes
  values:
  - 400
- label: 'arm: + Huber critic loss'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - agent.critic_loss=huber
  param: budget.episodes
  values:
  - 400
- label: 'arm: + thesis gamma 0.965, tau 0.01, smoothing truncated N(0, 0.01)'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - agent.gamma=0.965
  - agent.tau=0.01
  - agent.target_smoothing_std=0.01
  - agent.target_smoothing_noise=truncated_normal
  param: budget.episodes
  values:
  - 400
- label: 'arm: + actor loss on the mean of both critics'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - agent.actor_critics=mean
  param: budget.episodes
  values:
  - 400
- label: 'arm: + target updates after every critic step'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - agent.target_update=every_step
  param: budget.episodes
  values:
  - 400
- label: 'arm: + policy LR 1e-4 (vs 1e-3)'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - network.policy_lr=0.0001
  param: budget.episodes
  values:
  - 400
- label: 'arm: + the rest of the thesis preset'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - buffer=cycling
  - target.timing=insertion
  - target.flag=current
  - target.alpha=soft
  - exploration.p_explore=0.1
  - exploration.action_std=0.5
  - agent.actor_schedule=every_other_round
  - agent.actor_loss_reduction=sum
  - agent.optimizer=keras_adam
  - agent.clip_smoothed_action=false
  param: budget.episodes
  values:
  - 400
- label: 'arm: + ... + the round schedule (40 episodes, then all updates)'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - agent.schedule=rounds
  param: budget.episodes
  values:
  - 400
- label: 'arm: + ... + truncated exploration noise'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - agent.schedule=rounds
  - exploration.noise=truncated_normal
  param: budget.episodes
  values:
  - 400
- label: 'arm: + ... + no random warm-up'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - agent.schedule=rounds
  - exploration.noise=truncated_normal
  - agent.random_warmup_steps=0
  param: budget.episodes
  values:
  - 400
- label: 'arm: + ... + actor from round 1 (not round 0)'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - agent.schedule=rounds
  - exploration.noise=truncated_normal
  - agent.random_warmup_steps=0
  - agent.actor_first_round=1
  param: budget.episodes
  values:
  - 400
- label: 'arm: + ... + glorot-uniform init'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - agent.schedule=rounds
  - exploration.noise=truncated_normal
  - agent.random_warmup_steps=0
  - agent.actor_first_round=1
  - network.init=glorot_uniform
  param: budget.episodes
  values:
  - 400
- label: 'arm: + ... + bottleneck policy, 4x500 critics (network=mlp)'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - agent.schedule=rounds
  - exploration.noise=truncated_normal
  - agent.random_warmup_steps=0
  - agent.actor_first_round=1
  - network.init=glorot_uniform
  - network=mlp
  param: budget.episodes
  values:
  - 400
- label: 'arm: + ... + Huber critic loss'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - agent.schedule=rounds
  - exploration.noise=truncated_normal
  - agent.random_warmup_steps=0
  - agent.actor_first_round=1
  - network.init=glorot_uniform
  - network=mlp
  - agent.critic_loss=huber
  param: budget.episodes
  values:
  - 400
- label: 'arm: + ... + thesis gamma 0.965, tau 0.01, smoothing truncated N(0, 0.01)'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - agent.schedule=rounds
  - exploration.noise=truncated_normal
  - agent.random_warmup_steps=0
  - agent.actor_first_round=1
  - network.init=glorot_uniform
  - network=mlp
  - agent.critic_loss=huber
  - agent.gamma=0.965
  - agent.tau=0.01
  - agent.target_smoothing_std=0.01
  - agent.target_smoothing_noise=truncated_normal
  param: budget.episodes
  values:
  - 400
- label: 'arm: + ... + actor loss on the mean of both critics'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - agent.schedule=rounds
  - exploration.noise=truncated_normal
  - agent.random_warmup_steps=0
  - agent.actor_first_round=1
  - network.init=glorot_uniform
  - network=mlp
  - agent.critic_loss=huber
  - agent.gamma=0.965
  - agent.tau=0.01
  - agent.target_smoothing_std=0.01
  - agent.target_smoothing_noise=truncated_normal
  - agent.actor_critics=mean
  param: budget.episodes
  values:
  - 400
- label: 'arm: + ... + target updates after every critic step'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - agent.schedule=rounds
  - exploration.noise=truncated_normal
  - agent.random_warmup_steps=0
  - agent.actor_first_round=1
  - network.init=glorot_uniform
  - network=mlp
  - agent.critic_loss=huber
  - agent.gamma=0.965
  - agent.tau=0.01
  - agent.target_smoothing_std=0.01
  - agent.target_smoothing_noise=truncated_normal
  - agent.actor_critics=mean
  - agent.target_update=every_step
  param: budget.episodes
  values:
  - 400
- label: 'arm: + ... + the rest of the thesis preset'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - agent.schedule=rounds
  - exploration.noise=truncated_normal
  - agent.random_warmup_steps=0
  - agent.actor_first_round=1
  - network.init=glorot_uniform
  - network=mlp
  - agent.critic_loss=huber
  - agent.gamma=0.965
  - agent.tau=0.01
  - agent.target_smoothing_std=0.01
  - agent.target_smoothing_noise=truncated_normal
  - agent.actor_critics=mean
  - agent.target_update=every_step
  - buffer=cycling
  - target.timing=insertion
  - target.flag=current
  - target.alpha=soft
  - exploration.p_explore=0.1
  - exploration.action_std=0.5
  - agent.actor_schedule=every_other_round
  - agent.actor_loss_reduction=sum
  - agent.optimizer=keras_adam
  - agent.clip_smoothed_action=false
  param: budget.episodes
  values:
  - 400
- label: 'arm: the whole chain + policy LR 1e-4'
  base:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - agent.schedule=rounds
  - exploration.noise=truncated_normal
  - agent.random_warmup_steps=0
  - agent.actor_first_round=1
  - network.init=glorot_uniform
  - network=mlp
  - agent.critic_loss=huber
  - agent.gamma=0.965
  - agent.tau=0.01
  - agent.target_smoothing_std=0.01
  - agent.target_smoothing_noise=truncated_normal
  - agent.actor_critics=mean
  - agent.target_update=every_step
  - network.policy_lr=0.0001
  - buffer=cycling
  - target.timing=insertion
  - target.flag=current
  - target.alpha=soft
  - exploration.p_explore=0.1
  - exploration.action_std=0.5
  - agent.actor_schedule=every_other_round
  - agent.actor_loss_reduction=sum
  - agent.optimizer=keras_adam
  - agent.clip_smoothed_action=false
  param: budget.episodes
  values:
  - 400
