"""Agents: TD3 and its action-sequence / bottleneck variants (one class, section 6.4), H-TD3 (6.4.5)."""

from components.agents import htd3, td3  # noqa: F401  (registration happens at import)
