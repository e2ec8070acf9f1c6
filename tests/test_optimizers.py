"""KerasAdam: TensorFlow/Keras's Adam ("epsilon hat"), the thesis code's optimiser, against steps computed by hand."""

import io
import math

import pytest
import torch

from components.optimizers import KerasAdam, make_optimizer


def two_steps(optimizer_class, gradients, **kw):
    param = torch.nn.Parameter(torch.tensor([1.0, 1.0], dtype=torch.float64))
    optimizer = optimizer_class([param], **kw)
    values = []
    for gradient in gradients:
        param.grad = torch.tensor(gradient, dtype=torch.float64)
        optimizer.step()
        values.append(param.detach().clone().tolist())
    return values, optimizer


def test_first_two_steps_by_hand():
    # lr 0.1, betas 0.9 / 0.999, eps 1e-7; a large gradient (2, then -1) and a tiny one (1e-6 twice), where eps counts.
    values, _ = two_steps(KerasAdam, [[2.0, 1e-6], [-1.0, 1e-6]], lr=0.1)
    # t = 1: m = 0.1 g, v = 0.001 g^2, lr_1 = 0.1 * sqrt(1 - 0.999) / (1 - 0.9) = sqrt(0.001)
    lr_1 = math.sqrt(0.001)
    large_1 = 1.0 - lr_1 * 0.2 / (math.sqrt(0.004) + 1e-7)
    tiny_1 = 1.0 - lr_1 * 1e-7 / (math.sqrt(1e-15) + 1e-7)
    assert values[0] == pytest.approx([large_1, tiny_1], abs=1e-12)
    assert tiny_1 == pytest.approx(
        1 - 0.0240, abs=1e-4
    )  # eps 1e-7 against sqrt(v) = 3.2e-8: a step of 24% of lr, not 100%
    # t = 2: m = 0.9 m + 0.1 g, v = 0.999 v + 0.001 g^2, lr_2 = 0.1 * sqrt(1 - 0.999^2) / (1 - 0.9^2)
    lr_2 = 0.1 * math.sqrt(1 - 0.999**2) / (1 - 0.81)
    large_2 = large_1 - lr_2 * (0.9 * 0.2 - 0.1) / (math.sqrt(0.999 * 0.004 + 0.001) + 1e-7)
    tiny_2 = tiny_1 - lr_2 * (0.9e-7 + 1e-7) / (math.sqrt(0.999e-15 + 1e-15) + 1e-7)
    assert values[1] == pytest.approx([large_2, tiny_2], abs=1e-12)


def test_differs_from_torch_adam_only_by_where_eps_goes():
    gradients = [[2.0, 1e-6], [-1.0, 1e-6]]
    keras, _ = two_steps(KerasAdam, gradients, lr=0.1)
    torch_adam, _ = two_steps(torch.optim.Adam, gradients, lr=0.1, eps=1e-7)
    assert keras[1][0] == pytest.approx(torch_adam[1][0], abs=1e-6)  # large gradients: eps does not matter
    assert abs(keras[0][1] - torch_adam[0][1]) > 0.05  # torch: 0.1 * 1e-6 / (1e-6 + 1e-7) = 91% of lr
    without_eps, _ = two_steps(KerasAdam, gradients, lr=0.1, eps=0.0)
    torch_without_eps, _ = two_steps(torch.optim.Adam, gradients, lr=0.1, eps=0.0)
    assert sum(without_eps, []) == pytest.approx(sum(torch_without_eps, []), abs=1e-12)


def test_state_round_trips_through_a_checkpoint():
    _, optimizer = two_steps(KerasAdam, [[2.0, 1e-6]], lr=0.1)
    buffer = io.BytesIO()
    torch.save(optimizer.state_dict(), buffer)
    buffer.seek(0)
    param = torch.nn.Parameter(optimizer.param_groups[0]["params"][0].detach().clone())
    restored = KerasAdam([param], lr=0.1)
    restored.load_state_dict(torch.load(buffer))
    original = optimizer.param_groups[0]["params"][0]
    for p, opt in ((original, optimizer), (param, restored)):
        p.grad = torch.tensor([-1.0, 1e-6], dtype=torch.float64)
        opt.step()
    assert torch.equal(original, param) and restored.state[param]["step"] == 2


def test_optimizer_choice_is_checked():
    assert isinstance(make_optimizer("keras_adam", [torch.nn.Parameter(torch.zeros(1))], 1e-3), KerasAdam)
    with pytest.raises(ValueError, match="agent.optimizer: 'sgd' is not one of torch_adam, keras_adam"):
        make_optimizer("sgd", [torch.nn.Parameter(torch.zeros(1))], 1e-3)
