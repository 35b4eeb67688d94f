"""Rendering point clouds into per-camera depth maps (AsyncDepth, paper eq. 1).

Shape legend: P points, N cameras, H x W pixels of the FINAL network input.

Projection: for a point p (LiDAR frame, homogeneous), ``q = lidar2img @ p`` with
``lidar2img = img_aug @ cam2img @ lidar2cam`` (the image augmentation acts on the first two
rows only), depth ``z = q[2]`` is the camera-frame z, and the pixel is
``(floor(q[0] / z), floor(q[1] / z))``. Points with ``z <= min_depth`` (behind the camera)
and points outside ``0 <= u < W, 0 <= v < H`` are dropped. When several points fall in one
pixel the FARTHEST wins (max depth, which favours the static background of past
traversals); pixels without a point are -1. The result does not depend on the order of the
points (max is order-free), the inputs are never modified, and no device is named: the
output lives where ``points`` lives.
"""
import torch

__all__ = ['render_depth', 'EMPTY_DEPTH']

EMPTY_DEPTH = -1.0


def render_depth(points, lidar2img, img_hw, min_depth=1e-5):
    """Max-depth maps of ``points`` in every camera.

    Args:
        points (Tensor): (P, >=3) points in the LiDAR frame; only x, y, z are used.
        lidar2img (Tensor): (N, 4, 4) LiDAR-to-image projections, image augmentation
            included.
        img_hw (tuple[int, int]): (H, W) of the final network input.
        min_depth (float): Points with camera z <= this are dropped.

    Returns:
        Tensor: (N, H, W) depth in metres, ``EMPTY_DEPTH`` (-1) where no point projects,
        dtype of ``points`` (float), on the device of ``points``.
    """
    if points.dim() != 2 or points.shape[1] < 3:
        raise ValueError(f'points must be (P, >=3), got shape {tuple(points.shape)}')
    if lidar2img.dim() != 3 or lidar2img.shape[1:] != (4, 4):
        raise ValueError(f'lidar2img must be (N, 4, 4), got shape {tuple(lidar2img.shape)}')
    h, w = int(img_hw[0]), int(img_hw[1])
    if h <= 0 or w <= 0:
        raise ValueError(f'img_hw must be positive, got {img_hw}')
    dtype = points.dtype if points.is_floating_point() else torch.float32
    n = lidar2img.shape[0]
    out = torch.full((n * h * w, ), EMPTY_DEPTH, dtype=dtype, device=points.device)
    if points.shape[0] == 0 or n == 0:
        return out.view(n, h, w)
    xyz1 = torch.cat([points[:, :3].to(dtype), points.new_ones(points.shape[0], 1, dtype=dtype)],
                     1)                                                    # (P, 4)
    proj = lidar2img.to(device=points.device, dtype=dtype)[:, :3, :]     # (N, 3, 4)
    q = (proj.reshape(n * 3, 4) @ xyz1.T).view(n, 3, -1)                 # one GEMM: (N, 3, P)
    out = out.view(n, h * w)
    for c in range(n):
        qx, qy, z = q[c, 0], q[c, 1], q[c, 2]
        # in front and inside the image, tested before dividing (cheap on all points)
        sel = ((z > min_depth) & (qx >= 0) & (qy >= 0) & (qx < z * w) & (qy < z * h)
               ).nonzero().squeeze(1)
        zs = z[sel]
        u, v = torch.floor(qx[sel] / zs), torch.floor(qy[sel] / zs)
        ok = (u < w) & (v < h)               # rounding at the right and bottom edges
        out[c].scatter_reduce_(0, (v[ok] * w + u[ok]).long(), zs[ok], reduce='amax',
                               include_self=True)
    return out.view(n, h, w)
