"""The optimisers a learner can use: PyTorch's Adam, or Adam as TensorFlow/Keras computes it (the thesis code's)."""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable

import torch


class KerasAdam(torch.optim.Optimizer):
    """Adam with Keras's defaults and TensorFlow's "epsilon hat" form (Kingma & Ba 2015, end of section 2):

        m <- b1 m + (1 - b1) g,   v <- b2 v + (1 - b2) g^2,
        lr_t = lr * sqrt(1 - b2^t) / (1 - b1^t),   theta <- theta - lr_t * m / (sqrt(v) + eps).

    PyTorch's Adam adds eps to sqrt(v / (1 - b2^t)) instead, so here eps acts as eps / sqrt(1 - b2^t), 32x larger
    at t = 1 and fading to eps. Keras's defaults: betas 0.9 / 0.999, eps 1e-7 (the thesis code's TensorFlow Adam,
    facts file "Agent and schedule"). Each parameter keeps its own step count t, as in Keras.
    """

    def __init__(
        self, params: Iterable, lr: float = 1e-3, betas: tuple[float, float] = (0.9, 0.999), eps: float = 1e-7
    ):
        if lr <= 0 or eps < 0 or not all(0.0 <= b < 1.0 for b in betas):
            raise ValueError(
                f"KerasAdam: lr must be > 0, eps >= 0 and betas in [0, 1), got lr={lr}, betas={betas}, eps={eps}"
            )
        super().__init__(params, {"lr": lr, "betas": tuple(betas), "eps": eps})

    @torch.no_grad()
    def step(self, closure=None):
        loss = None
        if closure is not None:
            with torch.enable_grad():
                loss = closure()
        for group in self.param_groups:
            beta1, beta2 = group["betas"]
            by_step: dict[int, list[torch.Tensor]] = defaultdict(list)  # one fused update per step count
            for param in group["params"]:
                if param.grad is None:
                    continue
                state = self.state[param]
                if not state:
                    state.update(step=0, exp_avg=torch.zeros_like(param), exp_avg_sq=torch.zeros_like(param))
                state["step"] += 1
                by_step[state["step"]].append(param)
            for step, params in by_step.items():
                grads = [p.grad for p in params]
                exp_avgs = [self.state[p]["exp_avg"] for p in params]
                exp_avg_sqs = [self.state[p]["exp_avg_sq"] for p in params]
                torch._foreach_lerp_(exp_avgs, grads, 1.0 - beta1)
                torch._foreach_mul_(exp_avg_sqs, beta2)
                torch._foreach_addcmul_(exp_avg_sqs, grads, grads, value=1.0 - beta2)
                denominators = torch._foreach_sqrt(exp_avg_sqs)
                torch._foreach_add_(denominators, group["eps"])
                lr_t = group["lr"] * (1.0 - beta2**step) ** 0.5 / (1.0 - beta1**step)
                torch._foreach_addcdiv_(params, exp_avgs, denominators, value=-lr_t)
        return loss


OPTIMIZERS = {"torch_adam": torch.optim.Adam, "keras_adam": KerasAdam}


def check_optimizer(name: str) -> None:
    if name not in OPTIMIZERS:
        raise ValueError(f"agent.optimizer: {name!r} is not one of {', '.join(OPTIMIZERS)}")


def make_optimizer(name: str, params: Iterable, lr: float) -> torch.optim.Optimizer:
    """`torch_adam`: torch.optim.Adam at its defaults (betas 0.9 / 0.999, eps 1e-8); `keras_adam`: `KerasAdam`."""
    check_optimizer(name)
    return OPTIMIZERS[name](params, lr=lr)
