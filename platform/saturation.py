"""When a policy is saturated: the one definition that `status`, the report, its findings and every table use.

A greedy policy output whose pre-tanh value is so large that float32 tanh returns exactly +-1 has no actor
gradient (section 6.6): the policy cannot move that action component any more. eval/dead_tanh_fraction is the
share of such components over an evaluation's greedy actions. A policy is saturated at an evaluation when at
least half of its components are dead: half or more of its action is then stuck at the limits, whichever
components they are. The measured shares are bimodal (in the bridge's 1152 evaluations at 40, 160 and 400
episodes, 789 are below 0.1 and 184 at or above 0.9), so the threshold's exact place matters little; at half,
every committed table that can be rebuilt (the bridge's, the peer comparison's) comes out as it was measured.
"""

from __future__ import annotations

SATURATED_FRACTION = 0.5
# The dead-gradient measure, then the one runs made before it existed logged instead: the share of |a| >= 0.99.
SATURATION_METRICS = ("dead_tanh_fraction", "saturated_actions")


def is_saturated(fraction: float) -> bool:
    return fraction >= SATURATED_FRACTION


def saturated_since(history: list[tuple[int, float]]) -> int | None:
    """The episode from which every evaluation so far was saturated (`is_saturated` on its dead fraction); None
    if the last one was not."""
    since = None
    for step, fraction in sorted(history):
        since = (step if since is None else since) if is_saturated(fraction) else None
    return since
