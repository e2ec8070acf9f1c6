"""The fast renderer: each camera sees the planar screen through one homography, sampled with torch's grid_sample,
batched over worlds, eyes and scales (the default for training).

For a camera at centre C with rotation R (camera frame -> base frame) and intrinsics K, and the screen plane with
centre P, in-plane unit axes e1 (right), e2 (up) and normal n, the ray through pixel p = (column, row, 1) has
direction r = R K^-1 p and meets the plane at X = C + r n.(P - C) / n.r. With q = C - P and delta = n.(P - C), the
screen coordinates of X are homogeneous in p:
    (n.r) e1.(X - P) = ((e1.q) n + delta e1).r,   (n.r) e2.(X - P) = ((e2.q) n + delta e2).r,
so (a w, b w, w) = H p with H = diag(1/h, 1/h, 1) M R K^-1, M's rows (e1.q) n + delta e1, (e2.q) n + delta e2, n,
and h the screen's half side: (a, b) in [-1, 1]^2 on the screen. A pixel whose ray meets the plane behind the camera
(delta / w <= 0) or off the screen sees the black background, as MuJoCo's scene without a skybox.

Texture filtering: bilinear on a box-filtered copy of the texture per scale (a mip level), chosen so that a texel
is at most about one camera pixel: the screen subtends a fixed angle (world.py), so one level per scale serves
every distance. MuJoCo's OpenGL samples trilinearly between mip levels, hence the cross-check's tolerance.
"""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F

from components.envs.binocular.world import BinocularSpec, eye_poses, screen_pose


def inverse_intrinsics(fov: float, resolution: int) -> torch.Tensor:
    """[3, 3] K^-1: pixel (column, row, 1), pixel centres at +0.5, to the ray direction in the camera frame
    (x right, y up, looking along -z), for a square image of `resolution` px and opening angle `fov` deg."""
    tau = math.tan(math.radians(fov) / 2)
    step = 2 * tau / resolution
    return torch.tensor(
        [[step, 0.0, step / 2 - tau], [0.0, -step, tau - step / 2], [0.0, 0.0, -1.0]], dtype=torch.float64
    )


def screen_homography(
    centres: torch.Tensor,
    rotations: torch.Tensor,
    k_inv: torch.Tensor,
    screen_centre: torch.Tensor,
    screen_rotation: torch.Tensor,
    half_side: torch.Tensor,
) -> torch.Tensor:
    """[N, E, 3, 3] H of each of E cameras per world (module docstring); cameras [N, E, 3] and [N, E, 3, 3], the
    screen [N, 3], [N, 3, 3] and [N]."""
    e1, e2, n = (screen_rotation[..., :, i][:, None, :] for i in range(3))  # [N, 1, 3]
    q = centres - screen_centre[:, None, :]
    delta = -(n * q).sum(-1, keepdim=True)
    rows = torch.stack(
        (
            ((e1 * q).sum(-1, keepdim=True) * n + delta * e1) / half_side[:, None, None],
            ((e2 * q).sum(-1, keepdim=True) * n + delta * e2) / half_side[:, None, None],
            n.expand_as(q),
        ),
        dim=-2,
    )
    return rows @ rotations @ k_inv


def mip_level(spec: BinocularSpec, fov: float) -> int:
    """The box-filter level L of a scale: 2^L texels per block, 2^L the power of 2 nearest (in log2) to the texels
    one pixel spans (fine: 1.2, level 0; coarse: 3.6, level 2, with the defaults)."""
    texels_per_pixel = (fov / spec.resolution) / (spec.screen_angle / spec.texture_size)
    return max(0, round(math.log2(texels_per_pixel)))


class HomographyRenderer:
    """Renders [N, 2 eyes, 2 scales, 3, R, R] float32 images in [0, 1] of N worlds in one grid_sample per scale."""

    def __init__(
        self, spec: BinocularSpec, bank: torch.Tensor, device: torch.device | str = "cpu", prefilter: bool = True
    ):
        self.spec, self.device = spec, torch.device(device)
        textures = bank.to(self.device, torch.float32) / 255
        self.levels = []  # per scale: the filtered bank
        for fov in spec.fovs:
            block = 2 ** mip_level(spec, fov) if prefilter else 1
            self.levels.append(F.avg_pool2d(textures, block) if block > 1 else textures)
        r = spec.resolution
        rows, columns = torch.meshgrid(torch.arange(r), torch.arange(r), indexing="ij")
        self.pixels = torch.stack((columns, rows, torch.ones_like(rows)), -1).reshape(-1, 3).double().to(self.device)
        self.k_inv = [inverse_intrinsics(fov, r).to(self.device) for fov in spec.fovs]

    def render(
        self, joints: torch.Tensor, distance: torch.Tensor, screen_angles: torch.Tensor, texture: torch.Tensor
    ) -> torch.Tensor:
        """Images of the worlds at `joints` [N, 4] deg, screens `distance` [N] m away at `screen_angles` [N, 2] deg,
        showing textures `texture` [N] (indices into the bank)."""
        n, r = joints.shape[0], self.spec.resolution
        centres, rotations = eye_poses(joints.double(), self.spec.baseline)
        screen = screen_pose(distance.double(), screen_angles.double(), self.spec.screen_angle)
        front = ((screen[0][:, None, :] - centres) * screen[1][..., :, 2][:, None, :]).sum(-1)  # delta [N, 2]
        images = []
        for k_inv, level in zip(self.k_inv, self.levels):
            h = screen_homography(centres, rotations, k_inv, *screen)  # [N, 2, 3, 3]
            projected = torch.einsum("nekl,pl->nepk", h, self.pixels)  # [N, 2, R*R, 3]
            w = projected[..., 2]
            ahead = (w > 0) == (front[..., None] > 0)  # the ray meets the plane at t = delta / w > 0
            ab = projected[..., :2] / w.where(w.abs() > 1e-12, torch.full_like(w, 1e-12))[..., None]
            grid = torch.stack((ab[..., 0], -ab[..., 1]), -1).where(ahead[..., None], torch.full_like(ab, 2.0))
            sampled = F.grid_sample(
                level[texture],
                grid.reshape(n, 2 * r, r, 2).float(),
                mode="bilinear",
                padding_mode="zeros",
                align_corners=False,
            )  # [N, 3, 2R, R]: the eyes stacked along the height
            images.append(sampled.reshape(n, 3, 2, r, r).permute(0, 2, 1, 3, 4))
        return torch.stack(images, dim=2)
