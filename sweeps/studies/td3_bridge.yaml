# The bridge from preset=reference (TD3 as Fujimoto et al. 2018 and SB3 ship it) to the thesis's TD3, one
# difference at a time, in dm_control cartpole-balance and the arm-and-buttons world (agent=td3 target=one_step):
# each difference alone on the reference ("+ X") and cumulatively ("+ ... + X", every difference up to X), 8 seeds,
# 400 episodes, evaluated every 40. The cumulative chain ends at exactly preset=thesis's config. SB3's row (its TD3
# on the platform's round schedule) is a peer: bench/peers/sb3_rounds.py runs it into bench/results/td3_bridge/sb3/.
# The 384 finished runs' evaluations are committed as records (bench/results/td3_bridge/runs/), which the report
# reads where MLflow has no such run. docs/validation.md reads the results.
#   python -m platform plan sweep=studies/td3_bridge
#   python -m platform sweep=studies/td3_bridge launcher=slurm seeds_per_process=8
#   python -m platform report sweep=studies/td3_bridge      # tables.md: saturation at 40, 160, 400 episodes
name: td3-bridge
kind: grid
budget: local
seeds: 8
metric: eval/success
records:
- bench/results/td3_bridge/runs
tables:
- kind: peers
  title: 'cartpole: `env=dmc env.task=cartpole-balance env.action_repeat=4 target=one_step`'
  rows:
  - 'cartpole: '
  episodes:
  - 40
  - 160
  - 400
  final:
  - return
  peers:
  - label: + SB3 itself on that schedule
    after: 'cartpole: + the round schedule (40 episodes, then all updates)'
    curves: bench/results/td3_bridge/sb3/cartpole
    note: SB3 2.9.2 TD3, train_freq 40 episodes, the platform's update count
- kind: peers
  title: 'arm: `env=arm_buttons agent=td3 target=one_step env.num_threads=1`'
  rows:
  - 'arm: '
  episodes:
  - 40
  - 160
  - 400
  final:
  - return
  - success
  peers:
  - label: + SB3 itself on that schedule
    after: 'arm: + the round schedule (40 episodes, then all updates)'
    curves: bench/results/td3_bridge/sb3/arm
    note: SB3 2.9.2 TD3, train_freq 40 episodes, the platform's update count
rows:
- label: 'cartpole: preset=reference'
  overrides:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - budget.episodes=400
- label: 'cartpole: + the round schedule (40 episodes, then all updates)'
  overrides:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - agent.schedule=rounds
  - budget.episodes=400
- label: 'cartpole: + truncated exploration noise'
  overrides:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - exploration.noise=truncated_normal
  - budget.episodes=400
- label: 'cartpole: + no random warm-up'
  overrides:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - agent.random_warmup_steps=0
  - budget.episodes=400
- label: 'cartpole: + actor from round 1 (not round 0)'
  overrides:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - agent.actor_first_round=1
  - budget.episodes=400
- label: 'cartpole: + glorot-uniform init'
  overrides:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - network.init=glorot_uniform
  - budget.episodes=400
- label: 'cartpole: + bottleneck policy, 4x500 critics (network=mlp)'
  overrides:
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
  - budget.episodes=400
- label: 'cartpole: + Huber critic loss'
  overrides:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - agent.critic_loss=huber
  - budget.episodes=400
- label: 'cartpole: + thesis gamma 0.965, tau 0.01, smoothing truncated N(0, 0.01)'
  overrides:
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
  - budget.episodes=400
- label: 'cartpole: + actor loss on the mean of both critics'
  overrides:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - agent.actor_critics=mean
  - budget.episodes=400
- label: 'cartpole: + target updates after every critic step'
  overrides:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - agent.target_update=every_step
  - budget.episodes=400
- label: 'cartpole: + policy LR 1e-4 (vs 1e-3)'
  overrides:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - network.policy_lr=0.0001
  - budget.episodes=400
- label: 'cartpole: + the rest of the thesis preset'
  overrides:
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
  - budget.episodes=400
  note: cycling buffer, targets at insertion, p_explore 0.1, std 0.5, actor every other round, summed actor loss, Keras Adam, unclipped smoothed action
- label: 'cartpole: + ... + the round schedule (40 episodes, then all updates)'
  overrides:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - target=one_step
  - agent.schedule=rounds
  - budget.episodes=400
- label: 'cartpole: + ... + truncated exploration noise'
  overrides:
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
  - budget.episodes=400
- label: 'cartpole: + ... + no random warm-up'
  overrides:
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
  - budget.episodes=400
- label: 'cartpole: + ... + actor from round 1 (not round 0)'
  overrides:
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
  - budget.episodes=400
- label: 'cartpole: + ... + glorot-uniform init'
  overrides:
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
  - budget.episodes=400
- label: 'cartpole: + ... + bottleneck policy, 4x500 critics (network=mlp)'
  overrides:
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
  - budget.episodes=400
- label: 'cartpole: + ... + Huber critic loss'
  overrides:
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
  - budget.episodes=400
- label: 'cartpole: + ... + thesis gamma 0.965, tau 0.01, smoothing truncated N(0, 0.01)'
  overrides:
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
  - budget.episodes=400
- label: 'cartpole: + ... + actor loss on the mean of both critics'
  overrides:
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
  - budget.episodes=400
- label: 'cartpole: + ... + target updates after every critic step'
  overrides:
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
  - budget.episodes=400
- label: 'cartpole: + ... + the rest of the thesis preset'
  overrides:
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
  - budget.episodes=400
  note: cycling buffer, targets at insertion, p_explore 0.1, std 0.5, actor every other round, summed actor loss, Keras Adam, unclipped smoothed action
- label: 'cartpole: the whole chain + policy LR 1e-4'
  overrides:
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
  - budget.episodes=400
- label: 'arm: preset=reference'
  overrides:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - budget.episodes=400
- label: 'arm: + the round schedule (40 episodes, then all updates)'
  overrides:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - agent.schedule=rounds
  - budget.episodes=400
- label: 'arm: + truncated exploration noise'
  overrides:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - exploration.noise=truncated_normal
  - budget.episodes=400
- label: 'arm: + no random warm-up'
  overrides:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - agent.random_warmup_steps=0
  - budget.episodes=400
- label: 'arm: + actor from round 1 (not round 0)'
  overrides:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - agent.actor_first_round=1
  - budget.episodes=400
- label: 'arm: + glorot-uniform init'
  overrides:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - network.init=glorot_uniform
  - budget.episodes=400
- label: 'arm: + bottleneck policy, 4x500 critics (network=mlp)'
  overrides:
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
  - budget.episodes=400
- label: 'arm: + Huber critic loss'
  overrides:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - agent.critic_loss=huber
  - budget.episodes=400
- label: 'arm: + thesis gamma 0.965, tau 0.01, smoothing truncated N(0, 0.01)'
  overrides:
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
  - budget.episodes=400
- label: 'arm: + actor loss on the mean of both critics'
  overrides:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - agent.actor_critics=mean
  - budget.episodes=400
- label: 'arm: + target updates after every critic step'
  overrides:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - agent.target_update=every_step
  - budget.episodes=400
- label: 'arm: + policy LR 1e-4 (vs 1e-3)'
  overrides:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - network.policy_lr=0.0001
  - budget.episodes=400
- label: 'arm: + the rest of the thesis preset'
  overrides:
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
  - budget.episodes=400
  note: cycling buffer, targets at insertion, p_explore 0.1, std 0.5, actor every other round, summed actor loss, Keras Adam, unclipped smoothed action
- label: 'arm: + ... + the round schedule (40 episodes, then all updates)'
  overrides:
  - preset=reference
  - budget.eval_every_rounds=1
  - threads=1
  - progress=false
  - env=arm_buttons
  - agent=td3
  - target=one_step
  - env.num_threads=1
  - agent.schedule=rounds
  - budget.episodes=400
- label: 'arm: + ... + truncated exploration noise'
  overrides:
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
  - budget.episodes=400
- label: 'arm: + ... + no random warm-up'
  overrides:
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
  - budget.episodes=400
- label: 'arm: + ... + actor from round 1 (not round 0)'
  overrides:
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
  - budget.episodes=400
- label: 'arm: + ... + glorot-uniform init'
  overrides:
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
  - budget.episodes=400
- label: 'arm: + ... + bottleneck policy, 4x500 critics (network=mlp)'
  overrides:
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
  - budget.episodes=400
- label: 'arm: + ... + Huber critic loss'
  overrides:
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
  - budget.episodes=400
- label: 'arm: + ... + thesis gamma 0.965, tau 0.01, smoothing truncated N(0, 0.01)'
  overrides:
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
  - budget.episodes=400
- label: 'arm: + ... + actor loss on the mean of both critics'
  overrides:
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
  - budget.episodes=400
- label: 'arm: + ... + target updates after every critic step'
  overrides:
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
  - budget.episodes=400
- label: 'arm: + ... + the rest of the thesis preset'
  overrides:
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
  - budget.episodes=400
  note: cycling buffer, targets at insertion, p_explore 0.1, std 0.5, actor every other round, summed actor loss, Keras Adam, unclipped smoothed action
- label: 'arm: the whole chain + policy LR 1e-4'
  overrides:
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
  - budget.episodes=400
