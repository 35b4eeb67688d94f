"""Lift-Splat geometry under autocast (``--amp``): the frustum, its BEV cells, the pooling
and the depth targets are computed in fp32 whatever the autocast state, at the paper size
(six cameras at 384 x 800, stride 8, 118 bins, 0.4 m cells)."""
import numpy as np
import torch

from asyncdepth_plugin.models import view_transform as vt_module
from asyncdepth_plugin.models.view_transform import LSSViewTransform
from asyncdepth_plugin.ops import bev_cell_index

HW, STRIDE = (384, 800), 8
FEAT_HW = (HW[0] // STRIDE, HW[1] // STRIDE)


def _ring(n=6, f=560.0):
    """(1, n, 4, 4) lidar2img of n level cameras 1.6 m above the LiDAR origin, yaw 360/n."""
    k = np.array([[f, 0, HW[1] / 2, 0], [0, f, HW[0] / 2, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
    base = np.array([[0.0, -1, 0, 0], [0, 0, -1, 1.6], [1, 0, 0, 0], [0, 0, 0, 1]])
    mats = []
    for i in range(n):
        a = 2 * np.pi * i / n
        rz = np.eye(4)
        rz[:2, :2] = [[np.cos(a), np.sin(a)], [-np.sin(a), np.cos(a)]]
        mats.append(k @ base @ rz)
    return torch.tensor(np.stack(mats)[None], dtype=torch.float32)


def _vt(**kw):
    return LSSViewTransform(in_channels=8, out_channels=4, feat_stride=STRIDE,
                            pc_range=[-51.2, -51.2, -5.0, 51.2, 51.2, 3.0],
                            cell_size=[0.4, 0.4], zbound=(-10.0, 10.0), **kw)


def test_every_frustum_point_keeps_its_bev_cell_under_bf16_autocast():
    vt, l2i = _vt(), _ring()
    ix, iy, inside = vt.frustum_cells(l2i, FEAT_HW)
    with torch.autocast('cpu', dtype=torch.bfloat16):
        ax, ay, ain = vt.frustum_cells(l2i, FEAT_HW)
    assert inside.float().mean() > 0.5
    assert torch.equal(ain, inside)
    assert torch.equal(ax[inside], ix[inside]) and torch.equal(ay[inside], iy[inside])
    # what this guards against: the same frustum built in bf16 moves points to other cells
    pts = vt.frustum(l2i.bfloat16(), FEAT_HW).float().reshape(1, -1, 3)
    bx, by, bin_ = bev_cell_index(pts, vt.pool_range, vt.cell_size)
    both = bin_ & inside
    moved = ((bx != ix) | (by != iy))[both].float().mean().item()
    assert moved > 0.01


def test_the_forward_pools_the_same_cells_in_fp32_under_autocast(monkeypatch):
    vt, l2i = _vt().eval(), _ring(n=2)
    calls = []
    real = vt_module.bev_pool

    def recording(feats, b, ix, iy, batch_size, grid_yx):
        calls.append((feats.dtype, ix.clone(), iy.clone()))
        return real(feats, b, ix, iy, batch_size, grid_yx)

    monkeypatch.setattr(vt_module, 'bev_pool', recording)
    feats = torch.randn(2, 8, *FEAT_HW)
    with torch.no_grad():
        ref, _ = vt(feats, l2i)
        with torch.autocast('cpu', dtype=torch.bfloat16):
            amp, _ = vt(feats, l2i)
    (d0, x0, y0), (d1, x1, y1) = calls
    assert d0 == d1 == torch.float32                 # pooled in fp32 under autocast too
    assert torch.equal(x0, x1) and torch.equal(y0, y1)
    assert ref.shape == amp.shape == (1, 4, 256, 256)


def test_depth_targets_are_the_same_under_autocast():
    vt, l2i = _vt(), _ring(n=2)
    g = torch.Generator().manual_seed(0)
    pts = torch.rand(20000, 3, generator=g) * torch.tensor([100.0, 100.0, 4.0]) - torch.tensor(
        [50.0, 50.0, 2.0])
    ref = vt.depth_targets([pts], l2i, FEAT_HW)
    with torch.autocast('cpu', dtype=torch.bfloat16):
        amp = vt.depth_targets([pts], l2i, FEAT_HW)
    assert amp.dtype == torch.float32 and (ref > 0).sum() > 100
    assert torch.equal(ref, amp)


def test_the_expected_depth_is_fp32_under_autocast():
    vt = _vt()
    probs = torch.softmax(torch.randn(1, vt.num_bins, 4, 4), 1).bfloat16()
    target = torch.full((1, 4, 4), 30.0)
    with torch.autocast('cpu', dtype=torch.bfloat16):
        loss = vt.depth_loss(probs, target)
    assert loss.dtype == torch.float32


def test_linspace_frustum_columns_are_the_authors():
    """pixel_positions='linspace': ray j leaves the image at linspace(0, W - 1, w)[j]
    (row likewise), the authors' frustum; 'centres': at (j + 0.5) s."""
    l2i = _ring(n=1)
    for mode, expect_u, expect_v in (
            ('linspace', torch.linspace(0, HW[1] - 1, FEAT_HW[1]),
             torch.linspace(0, HW[0] - 1, FEAT_HW[0])),
            ('centres', (torch.arange(FEAT_HW[1]) + 0.5) * STRIDE,
             (torch.arange(FEAT_HW[0]) + 0.5) * STRIDE)):
        pts = _vt(pixel_positions=mode).frustum(l2i, FEAT_HW)[0, 0]     # (D, h, w, 3)
        hom = torch.cat([pts, torch.ones_like(pts[..., :1])], -1)
        q = torch.einsum('ij,dhwj->dhwi', l2i[0, 0], hom)
        u, v = q[..., 0] / q[..., 2], q[..., 1] / q[..., 2]
        assert torch.allclose(u[5, 3], expect_u, atol=1e-2)
        assert torch.allclose(v[5, :, 7], expect_v, atol=1e-2)
    import pytest
    with pytest.raises(ValueError, match='pixel_positions'):
        _vt(pixel_positions='corners')


def test_depth_targets_keep_only_points_inside_the_raw_image():
    """depth_target_raw_bounds (the authors' raw_image_size mask): a point that the image
    augmentation moves into the final image from outside the raw one (padding, rotated-out
    corners) gives no target."""
    raw = _ring(n=1)                                     # the raw image: 384 x 800
    shift = torch.eye(4)
    shift[0, 2] = 100.0                        # the final image: raw u + 100 (on [u z, v z, z])
    final = (shift @ raw[0, 0])[None, None]
    # two points 20 m ahead: raw u = 400 (inside both) and raw u = -60 (final u = 40)
    depth, f = 20.0, 560.0
    pts = torch.tensor([[depth, 0.0, 1.6], [depth, (400 + 60) * depth / f, 1.6]])
    plain = _vt().depth_targets([pts], final, FEAT_HW)
    masked = _vt(depth_target_raw_bounds=True).depth_targets(
        [pts], final, FEAT_HW, raw=(raw, [HW]))
    assert int((plain > 0).sum()) == 2 and int((masked > 0).sum()) == 1
    kept = torch.nonzero(masked[0] > 0)[0]
    assert kept[1].item() == (400 + 100) // STRIDE                # the raw-inside point
    assert torch.allclose(masked[masked > 0], torch.tensor([depth]))
    import pytest
    with pytest.raises(ValueError, match='raw projections'):
        _vt(depth_target_raw_bounds=True).depth_targets([pts], final, FEAT_HW)
