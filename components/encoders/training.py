"""Training of section 3.3.5 and the readout measures of section 3.3.3, vectorised over group members.

For every latent size d_z and repetition (seed) the steps are: the predictors M_i (architecture C only), the
autoencoder E, D, then the readouts R_m and R_{e,i} on the frozen codes z. Each network gets `batches`
Adam steps on batches of `batch_size`, its loss summed over the batch and averaged over the components,
as eqs. 3.7, 3.9, 3.12, 3.13 and 3.19 are written. A member is one (seed, d_z) and all members of a job
train at once (components/encoders/grouped.py): the measured speed-up is in bench/results/ch3_speed/.

M_i does not depend on d_z, so the members of one seed share its predictors (trained once per seed).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import torch

from components.encoders.architectures import Architecture
from components.encoders.grouped import GroupedMLP, member_generator, size_mask
from components.encoders.synthetic import SyntheticData, SyntheticSpec
from components.registry import register

PREDICTOR, ENCODER, READOUT = 1, 2, 3  # network ids in a member's random stream


@dataclasses.dataclass(frozen=True)
class Schedule:
    """Section 3.3.5: Adam at `lr`, `batches` batches of `batch_size` for each network."""

    batches: int
    batch_size: int
    lr: float


@register("encoder_training", "adam", "section 3.3.5: Adam, a fixed number of batches per network")
def adam(batches: int = 2500, batch_size: int = 128, lr: float = 1e-3) -> Schedule:
    if batches < 1:
        raise ValueError(f"encoders_training.batches: expected an int >= 1, got {batches}")
    if batch_size < 1:
        raise ValueError(f"encoders_training.batch_size: expected an int >= 1, got {batch_size}")
    if not lr > 0:
        raise ValueError(f"encoders_training.lr: expected a float > 0, got {lr}")
    return Schedule(batches, batch_size, float(lr))


def batch_loss(prediction: torch.Tensor, target: torch.Tensor, sizes: Sequence[int] | None = None) -> torch.Tensor:
    """Eqs. 3.7, 3.9, 3.12, 3.13, 3.19: per member, the squared error averaged over its components and summed
    over the batch; summed over the members (their parameters are disjoint, so each gets its own gradient).
    prediction, target: (G, batch, width); `sizes[g]` <= width is member g's true output size."""
    squared = (prediction - target) ** 2
    if sizes is None:
        return squared.mean(dim=-1).sum()
    mask = size_mask(sizes, squared.shape[-1])
    return ((squared * mask).sum(dim=-1) / mask.sum(dim=-1)).sum()


def readout_error(prediction: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Eqs. 3.14-3.15: the per-data-point squared error, averaged over the components and the held-out set.
    Standard-normal targets make a constant guess of 0 (or any random guess) score about 1. (..., N, d) -> (...)."""
    return ((prediction - target) ** 2).mean(dim=(-1, -2))


def fit(
    model_params,
    forward,
    inputs: torch.Tensor,
    targets: torch.Tensor,
    owners: torch.Tensor,
    generators: Sequence[torch.Generator],
    schedule: Schedule,
    sizes: Sequence[int] | None = None,
    target_owners: torch.Tensor | None = None,
) -> None:
    """Train one group of networks: member g sees rows of inputs[owners[g]] and of targets[target_owners[g]]
    (default: owners), drawn from its own generator, so its batches do not depend on the group it is in.

    On a CPU the step is GEMM-bound (bench/results/ch3_speed/), so the rest is kept off its path: a batch is one
    index_select of precomputed flat row numbers (the same rows as indexing (owner, row)), and Adam is the fused
    kernel, one pass over each parameter instead of a dozen element-wise ops."""
    target_owners = owners if target_owners is None else target_owners
    size = inputs.shape[1]
    rows = torch.stack(
        [torch.randint(size, (schedule.batches, schedule.batch_size), generator=g) for g in generators], dim=1
    )  # (batches, G, batch_size)
    input_rows, target_rows = owners[:, None] * size + rows, target_owners[:, None] * size + rows
    flat_inputs, flat_targets = inputs.reshape(-1, inputs.shape[-1]), targets.reshape(-1, targets.shape[-1])
    batch_shape = (len(generators), schedule.batch_size, -1)
    optimiser = torch.optim.Adam(model_params, lr=schedule.lr, fused=True)
    for step in range(schedule.batches):
        x = flat_inputs.index_select(0, input_rows[step].reshape(-1)).view(batch_shape)
        y = flat_targets.index_select(0, target_rows[step].reshape(-1)).view(batch_shape)
        loss = batch_loss(forward(x), y, sizes)
        optimiser.zero_grad(set_to_none=True)
        loss.backward()
        optimiser.step()


def _apply(network, x: torch.Tensor, chunk: int = 4096) -> torch.Tensor:
    with torch.no_grad():
        return torch.cat([network(x[:, i : i + chunk]) for i in range(0, x.shape[1], chunk)], dim=1)


def cross_modality_predictions(
    datasets: Sequence[SyntheticData], spec: SyntheticSpec, schedule: Schedule
) -> tuple[torch.Tensor, torch.Tensor]:
    """Architecture C's input ⊕_i ỹ_{\\i} for each seed's train and test sets, (S, N, n (n-1) d_y), after training
    M_i: y_i -> y_{\\i} (eq. 3.19) for every seed and modality i in one group."""
    n, d_y = spec.n, spec.d_y
    members = [(s, i) for s in range(len(datasets)) for i in range(n)]
    owners = torch.tensor([s * n + i for s, i in members])

    def per_modality(split: str) -> tuple[torch.Tensor, torch.Tensor]:
        y = torch.stack([getattr(d, split).y.reshape(-1, n, d_y) for d in datasets])  # (S, N, n, d_y)
        inputs = y.permute(0, 2, 1, 3).reshape(len(datasets) * n, -1, d_y)
        others = torch.stack([torch.cat([y[:, :, j] for j in range(n) if j != i], dim=-1) for i in range(n)], dim=1)
        return inputs, others.reshape(len(datasets) * n, -1, (n - 1) * d_y)

    train_in, train_out = per_modality("train")
    predictors = GroupedMLP(d_y, (n - 1) * d_y, [member_generator(datasets[s].seed, PREDICTOR, i) for s, i in members])
    fit(
        predictors.parameters(),
        predictors,
        train_in,
        train_out,
        owners,
        [member_generator(datasets[s].seed, PREDICTOR, i, 1) for s, i in members],
        schedule,
    )
    test_in, _ = per_modality("test")

    def predicted(inputs: torch.Tensor) -> torch.Tensor:
        out = _apply(predictors, inputs).reshape(len(datasets), n, inputs.shape[1], (n - 1) * d_y)
        return out.permute(0, 2, 1, 3).reshape(len(datasets), inputs.shape[1], -1)

    return predicted(train_in), predicted(test_in)


def train_and_read_out(
    spec: SyntheticSpec,
    architecture: Architecture,
    seeds: Sequence[int],
    d_zs: Sequence[int],
    schedule: Schedule,
    members: Sequence[tuple[int, int]] | None = None,
) -> dict[tuple[int, int], dict[str, float]]:
    """r_m, r_e (and each r_{e,i}, and the autoencoder's test reconstruction loss) for every (seed, d_z) member.

    `members` restricts the group to some (seed, d_z) pairs (the speed benchmark trains them one at a time)."""
    members = list(members or [(s, d_z) for s in seeds for d_z in d_zs])
    seed_list = sorted({s for s, _ in members})
    datasets = [spec.sample(s) for s in seed_list]
    owners = torch.tensor([seed_list.index(s) for s, _ in members])
    sizes = [d_z for _, d_z in members]
    width = max(sizes)

    if architecture.cross_modal:
        ae_train, ae_test = cross_modality_predictions(datasets, spec, schedule)
    else:
        ae_train, ae_test = torch.stack([d.train.y for d in datasets]), torch.stack([d.test.y for d in datasets])
    target_train = ae_train if architecture.reconstructs == "input" else torch.stack([d.train.x for d in datasets])
    target_test = ae_test if architecture.reconstructs == "input" else torch.stack([d.test.x for d in datasets])

    encoder = GroupedMLP(
        ae_train.shape[-1], width, [member_generator(s, d_z, ENCODER, 0) for s, d_z in members], out_sizes=sizes
    )
    decoder = GroupedMLP(
        width, target_train.shape[-1], [member_generator(s, d_z, ENCODER, 1) for s, d_z in members], in_sizes=sizes
    )
    mask = size_mask(sizes, width)

    def autoencode(u: torch.Tensor) -> torch.Tensor:
        return decoder(encoder(u) * mask)

    fit(
        [*encoder.parameters(), *decoder.parameters()],
        autoencode,
        ae_train,
        target_train,
        owners,
        [member_generator(s, d_z, ENCODER, 2) for s, d_z in members],
        schedule,
    )
    test_inputs, test_targets = ae_test[owners], target_test[owners]
    reconstruction = readout_error(_apply(autoencode, test_inputs), test_targets)

    # Readouts (eqs. 3.10-3.13) on the frozen codes: R_m, then R_{e,i} for each i, each a member of its own.
    codes_train = _apply(lambda u: encoder(u) * mask, ae_train[owners])  # (G, N, width)
    codes_test = _apply(lambda u: encoder(u) * mask, test_inputs)
    n, g = spec.n, len(members)
    out_width = max(spec.d_m, spec.d_e)

    def sources(split: str) -> torch.Tensor:
        """(1 + n, G, N, out_width): x_m, then each x_{e,i}, zero-padded, for every member."""
        pad = lambda t: torch.nn.functional.pad(t, (0, out_width - t.shape[-1]))  # noqa: E731
        per_seed = torch.stack(
            [
                torch.stack([pad(getattr(d, split).x_m), *(pad(getattr(d, split).x_e[:, i]) for i in range(n))])
                for d in datasets
            ],
            dim=1,
        )  # (1 + n, S, N, out_width)
        return per_seed[:, owners]

    readout_members = [(r, j) for r in range(1 + n) for j in range(g)]
    readout_sizes = [spec.d_m if r == 0 else spec.d_e for r, _ in readout_members]
    readouts = GroupedMLP(
        width,
        out_width,
        [member_generator(*members[j], READOUT, r, 0) for r, j in readout_members],
        in_sizes=[sizes[j] for _, j in readout_members],
        out_sizes=readout_sizes,
    )
    train_targets = sources("train").reshape((1 + n) * g, -1, out_width)
    fit(
        readouts.parameters(),
        readouts,
        codes_train,
        train_targets,
        torch.tensor([j for _, j in readout_members]),
        [member_generator(*members[j], READOUT, r, 1) for r, j in readout_members],
        schedule,
        readout_sizes,
        target_owners=torch.arange((1 + n) * g),
    )

    test_codes = codes_test.repeat(1 + n, 1, 1)
    predictions = _apply(readouts, test_codes).reshape(1 + n, g, -1, out_width)
    truth = sources("test")
    r_m = readout_error(predictions[0, ..., : spec.d_m], truth[0, ..., : spec.d_m])
    r_e_i = readout_error(predictions[1:, ..., : spec.d_e], truth[1:, ..., : spec.d_e])  # (n, G)
    results = {}
    for j, member in enumerate(members):
        results[member] = {
            "r_m": float(r_m[j]),
            "r_e": float(r_e_i[:, j].mean()),
            "reconstruction": float(reconstruction[j]),
            **{f"r_e_{i}": float(r_e_i[i, j]) for i in range(n)},
        }
    return results
