"""Research components of Chapter 6: envs, networks, buffers, exploration, critic targets, agents.

Nothing here imports `platform/`; every component is registered by name in `components.registry`.
"""
