"""Agents: TD3 and its action-sequence / bottleneck variants (one class, section 6.4), H-TD3 (6.4.5); the goal-free
SAC and TD3 learners of Chapter 4 (online.py)."""

from components.agents import htd3, online, td3  # noqa: F401  (registration happens at import)
