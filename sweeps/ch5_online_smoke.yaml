# Smoke version (seconds, learns nothing) of ch5_online: 2 seeds of tiny worlds and test sets; the sweep, its worker
# processes, MLflow, the report and the findings through the real CLI.
name: ch5_online_smoke
family: binocular
title: "Section 5.4 smoke: active efficient coding online, Figs. 5.5-5.8"
seeds: 2
workers: 2
overrides: [episodes=3, eval_every=2, checkpoint_every=1, env.num_envs=4, env.episode_steps=4,
            aec_learner.batch_size=8, aec_learner.buffer_size=32, evaluation.stimuli=2, evaluation.starts=3,
            evaluation.points=3, evaluation.iterations=5]
findings:
  - {id: F4, claim: the online agent reaches sub-pixel errors on all four joints, kind: sub_pixel_end,
     measure: "median |error| after an episode, last evaluation", threshold: 1.0}
  - {id: F5, claim: within 1-2 iterations of an episode, kind: within_iterations, iterations: 2,
     measure: "median |error| after 2 greedy iterations, last evaluation", threshold: 1.0}
  - {id: F6, claim: random weights give no V, kind: flat_untrained, joints: [vergence, cyclovergence],
     measure: "|V depth| of the untrained mean l(e)", threshold: 0.05}
