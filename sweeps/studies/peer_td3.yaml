# The platform's side of the peer comparison with Stable-Baselines3's TD3 (bench/peers/peer_td3.py runs SB3's
# side and builds the table): preset=reference as SB3 runs it, on one dm_control world (num_envs=1), SB3's warm-up
# of 100 control steps, one update per control step (the replay ratio batch x updates / transitions = 256), SB3's
# buffer size; per task the budget at which SB3 learns it. Results: bench/results/peer_td3/ (docs/validation.md).
#   python -m platform sweep=studies/peer_td3
#   .venv/bin/python bench/peers/peer_td3.py platform && .venv/bin/python bench/peers/peer_td3.py table
name: peer-td3
kind: grid
budget: local
seeds: 5
metric: eval/success
rows:
- label: cartpole-balance
  overrides:
  - preset=reference
  - env=dmc
  - env.task=cartpole-balance
  - env.action_repeat=4
  - env.num_envs=1
  - agent.schedule=interleaved
  - agent.update_every_steps=1
  - agent.batch_size=256
  - agent.critic_uses_per_item=256
  - agent.random_warmup_steps=100
  - buffer.capacity=1000000
  - budget.episodes=40
  - budget.eval_every_rounds=4
  - threads=1
  - progress=false
- label: point_mass-easy
  overrides:
  - preset=reference
  - env=dmc
  - env.task=point_mass-easy
  - env.action_repeat=4
  - env.num_envs=1
  - agent.schedule=interleaved
  - agent.update_every_steps=1
  - agent.batch_size=256
  - agent.critic_uses_per_item=256
  - agent.random_warmup_steps=100
  - buffer.capacity=1000000
  - budget.episodes=200
  - budget.eval_every_rounds=10
  - threads=1
  - progress=false
- label: walker-walk
  overrides:
  - preset=reference
  - env=dmc
  - env.task=walker-walk
  - env.action_repeat=4
  - env.num_envs=1
  - agent.schedule=interleaved
  - agent.update_every_steps=1
  - agent.batch_size=256
  - agent.critic_uses_per_item=256
  - agent.random_warmup_steps=100
  - buffer.capacity=1000000
  - budget.episodes=40
  - budget.eval_every_rounds=4
  - threads=1
  - progress=false
