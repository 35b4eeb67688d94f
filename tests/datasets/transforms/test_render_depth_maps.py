"""AsyncDepthRenderer: depth maps stay aligned with the final image under resize, crop, flip,
rotation (stock transforms), SMOKE's AffineResize / RandomShiftScale warps, and under 3D
augmentation of the current frame."""
import os.path as osp
import random

import numpy as np
import pytest
import torch
from mmdet3d.registry import DATASETS, TRANSFORMS
from mmdet3d.utils import register_all_modules

import asyncdepth_plugin  # noqa: F401

register_all_modules(init_default_scope=True)

LIDAR2CAM = np.array([[0.0, -1.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0], [1.0, 0.0, 0.0, 0.0],
                      [0.0, 0.0, 0.0, 1.0]])
K = np.array([[100.0, 0.0, 32.0], [0.0, 100.0, 24.0], [0.0, 0.0, 1.0]])


def wall(x=10.0, half=1.0, n=81):
    """A dense square wall facing the camera, x metres ahead (LiDAR frame)."""
    y, z = np.meshgrid(np.linspace(-half, half, n), np.linspace(-half, half, n))
    return np.stack([np.full(y.size, x), y.ravel(), z.ravel()], 1).astype(np.float32)


def render(**aug):
    results = dict(past_points=[wall(), np.zeros((0, 3), np.float32)],
                   past_mask=np.array([True, False]), lidar2cam=LIDAR2CAM, cam2img=K,
                   img_shape=(48, 64))      # no ori_cam2img: the augmentation keys are read
    results.update(aug)
    return TRANSFORMS.build(dict(type='AsyncDepthRenderer'))(results)


def filled_box(depth):
    v, u = np.nonzero(depth.numpy() > 0)
    return u.min(), u.max(), v.min(), v.max()


def test_where_two_walls_share_pixels_the_rule_picks_the_far_or_the_near_one():
    near, far = wall(x=10.0, half=0.5, n=41), wall(x=20.0, half=1.0, n=81)
    results = dict(past_points=[np.concatenate([far, near])], past_mask=np.array([True]),
                   lidar2cam=LIDAR2CAM, cam2img=K, img_shape=(48, 64))
    maps = {rule: TRANSFORMS.build(dict(type='AsyncDepthRenderer', reduce=rule))(
        dict(results))['past_depth'][0] for rule in ('farthest', 'nearest')}
    centre = (24, 32)                               # both walls cover the image centre
    assert maps['farthest'][centre].item() == 20.0   # the paper's rule: the background
    assert maps['nearest'][centre].item() == 10.0    # what the camera sees
    assert torch.equal(maps['farthest'] > 0, maps['nearest'] > 0)
    with pytest.raises(ValueError, match='reduce must be one of'):
        TRANSFORMS.build(dict(type='AsyncDepthRenderer', reduce='mean'))


def test_known_wall_lands_where_the_camera_sees_it():
    out = render()
    d = out['past_depth']
    assert d.shape == (2, 48, 64) and out['past_mask'].tolist() == [True, False]
    # u = 32 -+ 100 * 1 / 10 = 22..42 (both edges inside), rows likewise 14..34
    assert filled_box(d[0]) == (22, 42, 14, 34)
    assert torch.all(d[0][d[0] > 0] == 10.0) and torch.all(d[1] == -1)


def test_resize_and_flip_follow_the_image():
    half = render(scale_factor=np.array([0.5, 0.5]), img_shape=(24, 32))['past_depth'][0]
    assert half.shape == (24, 32) and filled_box(half) == (11, 21, 7, 17)
    flipped = render(flip=True, flip_direction='horizontal')['past_depth'][0]
    plain = render()['past_depth'][0]
    # u' = W - u: the wall spans u = 22..42, so 64 - 42 .. 64 - 22 = 22..42 again
    assert filled_box(flipped) == (22, 42, 14, 34)
    agree = (torch.fliplr(plain) > 0) == (flipped > 0)
    assert agree.float().mean() > 0.98
    both = render(scale_factor=np.array([0.5, 0.5]), img_shape=(24, 32), flip=True,
                  flip_direction='horizontal')['past_depth'][0]
    assert ((torch.fliplr(half) > 0) == (both > 0)).float().mean() > 0.97


K_BIG = np.array([[100.0, 0.0, 64.0], [0.0, 100.0, 48.0], [0.0, 0.0, 1.0]])


def painted_sample(**extra):
    """A 96 x 128 sample whose image is white where the pixel centre lies on a 4 m wall
    10 m ahead (u, v in [44, 84] x [28, 68]) and whose past traversal is that wall."""
    img = np.zeros((96, 128, 3), np.uint8)
    img[28:68, 44:84] = 255
    results = dict(img=img, img_shape=(96, 128), ori_shape=(96, 128),
                   past_points=[wall(half=2.0, n=201), np.zeros((0, 3), np.float32)],
                   past_mask=np.array([True, False]), lidar2cam=LIDAR2CAM, ori_cam2img=K_BIG,
                   cam2img=K_BIG.copy(), sample_idx=7, img_path='cam.jpg')
    results.update(extra)
    return results


def run_pipeline(transforms, results):
    for t in transforms + [dict(type='AsyncDepthRenderer')]:
        results = TRANSFORMS.build(t)(results)
    return results


def image_depth_iou(results):
    white, filled = results['img'][..., 0] > 127, results['past_depth'][0].numpy() > 0
    assert white.shape == filled.shape
    return (white & filled).sum() / (white | filled).sum()


RESIZE = dict(type='Resize3D', scale_factor=1.5, keep_ratio=True)
CROP = dict(type='RandomCrop3D', crop_size=(96, 72), crop_type='absolute',  # (w, h)
            rel_offset_h=(0.7, 0.7), rel_offset_w=(0.3, 0.3))
FLIP = dict(type='RandomFlip3D', flip_ratio_bev_horizontal=1.0, flip_box3d=False)


@pytest.mark.parametrize('transforms', [[RESIZE, CROP], [CROP, RESIZE], [RESIZE, CROP, FLIP],
                                        [FLIP, CROP], [CROP, FLIP, RESIZE]],
                         ids=['resize-crop', 'crop-resize', 'resize-crop-flip',
                              'flip-crop', 'crop-flip-resize'])
@pytest.mark.parametrize('centers_2d', [True, False], ids=['train', 'test'])
def test_stock_crop_resize_flip_in_any_order_keep_depth_on_the_image(transforms,
                                                                     centers_2d):
    extra = dict(centers_2d=np.zeros((0, 2)), depths=np.zeros(0)) if centers_2d else {}
    if not centers_2d and FLIP in transforms:     # the flip left cam2img as it was
        with pytest.raises(NotImplementedError, match='order'):
            run_pipeline(transforms, painted_sample(**extra))
        return
    out = run_pipeline(transforms, painted_sample(**extra))
    assert out['img_crop_offset'] is not None and np.any(out['img_crop_offset'])
    assert image_depth_iou(out) > 0.9


@pytest.mark.parametrize('rot', [0.0, 25.0, -40.0])
def test_rotation_resize_crop_flip_in_one_recorded_warp(rot):
    aug = dict(type='RandomImageAug3D', final_hw=(80, 112), resize_lim=(1.2, 1.2),
               bot_pct_lim=(0.1, 0.1), rot_lim=(rot, rot), rand_flip=True, seed=3)
    aug, renderer = TRANSFORMS.build(aug), TRANSFORMS.build(dict(type='AsyncDepthRenderer'))
    outs = [renderer(aug(painted_sample(sample_idx=i))) for i in range(6)]
    assert {o['img_aug']['flip'] for o in outs} == {True, False}      # both drawn
    for out in outs:
        assert out['past_depth'].shape == (2, 80, 112) and image_depth_iou(out) > 0.9
    if rot:
        filled = outs[0]['past_depth'][0].numpy() > 0
        v, u = np.nonzero(filled)      # really rotated: not an axis-aligned rectangle
        assert filled.sum() < 0.9 * (u.max() - u.min() + 1) * (v.max() - v.min() + 1)


def test_mmdet_rotation_that_cam2img_does_not_show_raises():
    rotate = dict(type='mmdet.Rotate', prob=1.0, level=10, min_mag=25.0, max_mag=25.0,
                  reversal_prob=0.0)
    with pytest.raises(NotImplementedError, match='rotation'):
        run_pipeline([rotate], painted_sample())


def test_recorded_matrix_crop_and_unsupported_warps():
    # img_aug_matrix (BEVFusion's convention, shift in column 3): (-4, -2) pixels
    shift = np.eye(4)
    shift[0, 3], shift[1, 3] = -4.0, -2.0
    assert filled_box(render(img_aug_matrix=shift)['past_depth'][0]) == (18, 38, 12, 32)
    # RandomCrop3D's edit of cam2img (no homography): the same shift
    k_crop = K.copy()
    k_crop[0, 2], k_crop[1, 2] = 28.0, 22.0
    cropped = render(img_crop_offset=[4, 2], cam2img=k_crop, ori_cam2img=K,
                     img_shape=(40, 56))
    assert filled_box(cropped['past_depth'][0]) == (18, 38, 12, 32)
    # without ori_cam2img the crop offset itself is read
    keys = render(img_crop_offset=[4, 2], img_shape=(40, 56))
    assert torch.equal(keys['past_depth'], cropped['past_depth'])
    with pytest.raises(NotImplementedError, match='AffineResize'):   # no size to warp from
        render(trans_mat=np.eye(3), affine_aug=False)
    with pytest.raises(ValueError, match='flip'):     # the two records disagree
        render(homography_matrix=np.diag([-1.0, 1.0, 1.0]))
    with pytest.raises(ValueError, match='scale_factor'):   # a resize no record explains
        render(scale_factor=np.array([0.5, 0.5]), ori_cam2img=K, img_shape=(24, 32))
    with pytest.raises(ValueError, match='img_aug_matrix'):
        render(img_aug_matrix=np.eye(4), cam2img=k_crop, ori_cam2img=K)


@pytest.mark.parametrize('centers_2d', [True, False], ids=['train', 'test'])
def test_mmdet_resize_which_leaves_cam2img_follows_the_homography(centers_2d):
    extra = dict(centers_2d=np.zeros((0, 2)), depths=np.zeros(0)) if centers_2d else {}
    resize = dict(type='mmdet.Resize', scale_factor=0.75, keep_ratio=True)
    for transforms in ([resize], [resize, FLIP]):
        out = run_pipeline(transforms, painted_sample(**extra))
        assert out['img'].shape[:2] == (72, 96) and image_depth_iou(out) > 0.9


def test_3d_augmentation_of_the_current_frame_leaves_the_maps(prepared_lyft):
    raw, out, _ = prepared_lyft
    load = [dict(type='LoadPointsFromFile', coord_type='LIDAR', load_dim=5, use_dim=3),
            dict(type='LoadImageFromFileMono3D'),
            dict(type='LoadPastTraversals', num_traversals=3)]
    aug = [dict(type='GlobalRotScaleTrans', rot_range=[0.3, 0.3], scale_ratio_range=[1.1, 1.1],
                translation_std=[1.0, 1.0, 0.2]),
           dict(type='RandomFlip3D', flip_ratio_bev_horizontal=0.0,
                flip_ratio_bev_vertical=1.0)]

    def first(extra):
        ds = DATASETS.build(dict(type='LyftResplitDataset',
                                 data_root=osp.join(raw, 'v1.01-train'),
                                 ann_file=osp.join(out, 'lyft_infos_train.pkl'),
                                 load_type='mv_image_based', filter_empty_gt=False,
                                 pipeline=load + extra + [dict(type='AsyncDepthRenderer')]))
        return ds[0]
    plain, augmented = first([]), first(aug)
    assert not np.allclose(plain['points'].tensor.numpy(), augmented['points'].tensor.numpy())
    assert (plain['past_depth'] > 0).sum() > 200
    assert torch.equal(plain['past_depth'], augmented['past_depth'])


def test_through_the_stock_pipeline_flip_keeps_image_and_depth_together(prepared_lyft):
    raw, out, _ = prepared_lyft
    load = [dict(type='LoadImageFromFileMono3D'),
            dict(type='LoadAnnotations3D', with_bbox=True, with_label=True,
                 with_attr_label=True, with_bbox_3d=True, with_label_3d=True,
                 with_bbox_depth=True),
            dict(type='LoadPastTraversals', num_traversals=3)]
    render_t = [dict(type='AsyncDepthRenderer')]

    def build(extra):
        return DATASETS.build(dict(type='LyftResplitDataset',
                                   data_root=osp.join(raw, 'v1.01-train'),
                                   ann_file=osp.join(out, 'lyft_infos_train.pkl'),
                                   load_type='mv_image_based', filter_empty_gt=False,
                                   pipeline=load + extra + render_t))
    plain = build([])[0]
    flipped = build([dict(type='Resize3D', scale_factor=1.0),
                     dict(type='RandomFlip3D', flip_ratio_bev_horizontal=1.0)])[0]
    assert flipped['flip'] and np.array_equal(flipped['img'], plain['img'][:, ::-1])
    d0, d1 = plain['past_depth'], flipped['past_depth']
    assert d0.shape[1:] == plain['img'].shape[:2] and (d0 > 0).sum() > 200
    agree = ((torch.flip(d0, [2]) > 0) == (d1 > 0)).float().mean()
    assert agree > 0.97
    # the mono sample's depth maps are those of its own camera
    assert plain['past_mask'].sum() >= 2


# ---- SMOKE's AffineResize / RandomShiftScale ---------------------------------------------
SMOKE_IMG_SCALE = (128, 64)       # (w, h) of SynthTown's 114 x 96 images; down ratio 4, SMOKE's
SHIFT_SCALE = dict(type='RandomShiftScale', shift_scale=(0.2, 0.4), aug_prob=1.0)
AFFINE = dict(type='AffineResize', img_scale=SMOKE_IMG_SCALE, down_ratio=4)
SMOKE_FLIP = dict(type='RandomFlip3D', flip_ratio_bev_horizontal=1.0)


def reference_warped_depth(points, cam2img, lidar2cam, warp, out_hw, flip_width=None):
    """The farthest point per pixel of ``points`` in the warped image, computed here alone:
    project with the ORIGINAL intrinsics (continuous pixels, pixel j covering [j, j + 1)),
    optionally mirror about ``flip_width``, apply cv2's ``warp`` (3 x 3, the matrix
    AffineResize gave cv2.warpAffine, which puts pixel centres on integers: shift by half a
    pixel either side), floor, z-buffer at ``out_hw``; -1 where empty."""
    k = np.eye(4)
    k[:3, :3] = np.asarray(cam2img, np.float64)[:3, :3]
    q = (k @ np.asarray(lidar2cam, np.float64) @ np.c_[points, np.ones(len(points))].T).T
    z = q[:, 2]
    front = z > 1e-5
    u, v, z = q[front, 0] / z[front], q[front, 1] / z[front], z[front]
    if flip_width is not None:
        u = flip_width - u
    uw = warp[0, 0] * (u - 0.5) + warp[0, 1] * (v - 0.5) + warp[0, 2] + 0.5
    vw = warp[1, 0] * (u - 0.5) + warp[1, 1] * (v - 0.5) + warp[1, 2] + 0.5
    h, w = out_hw
    iu, iv = np.floor(uw).astype(np.int64), np.floor(vw).astype(np.int64)
    inside = (iu >= 0) & (iu < w) & (iv >= 0) & (iv < h)
    depth = np.full(h * w, -1.0)
    np.maximum.at(depth, iv[inside] * w + iu[inside], z[inside])
    return depth.reshape(h, w)


def affine_of(results):
    """The image matrix AffineResize handed cv2.warpAffine, from AffineResize itself."""
    t = TRANSFORMS.build(AFFINE)
    h0, w0 = results['ori_shape'][:2]
    center = results.get('center', np.array([w0 / 2, h0 / 2], np.float32))
    size = results.get('size', np.array([w0, h0], np.float32))
    return t._get_transform_matrix(center, size, SMOKE_IMG_SCALE).astype(np.float64)


@pytest.mark.parametrize('steps', [[SHIFT_SCALE, AFFINE], [AFFINE],
                                   [SMOKE_FLIP, SHIFT_SCALE, AFFINE]],
                         ids=['shift-scale-affine', 'affine-alone', 'flip-shift-scale-affine'])
def test_smoke_affine_warp_renders_as_projecting_into_the_warped_image(prepared_lyft, steps):
    raw, out, _ = prepared_lyft
    load = [dict(type='LoadImageFromFileMono3D'),
            dict(type='LoadAnnotations3D', with_bbox=True, with_label=True,
                 with_attr_label=True, with_bbox_3d=True, with_label_3d=True,
                 with_bbox_depth=True),
            dict(type='LoadPastTraversals', num_traversals=3)]
    ds = DATASETS.build(dict(type='LyftResplitDataset', data_root=osp.join(raw, 'v1.01-train'),
                             ann_file=osp.join(out, 'lyft_infos_train.pkl'),
                             load_type='mv_image_based', filter_empty_gt=False,
                             pipeline=load + steps + [dict(type='AsyncDepthRenderer')]))
    moved = []
    for seed in (0, 1, 2):
        random.seed(seed)                 # RandomShiftScale draws from python's random
        np.random.seed(seed)
        res = ds[3 * seed]
        assert res['img'].shape[:2] == (64, 128) and 'trans_mat' in res
        if SHIFT_SCALE in steps:
            h0, w0 = res['ori_shape'][:2]
            assert res['affine_aug']
            moved.append(not np.allclose(res['center'], [w0 / 2, h0 / 2]) and
                         not np.allclose(res['size'], [w0, h0]))
        warp = affine_of(res)
        flip_width = res['ori_shape'][1] if res.get('flip') else None
        assert (SMOKE_FLIP in steps) == (flip_width is not None)
        shown = 0
        for t, points in enumerate(res['past_points']):
            ref = reference_warped_depth(points, res['ori_cam2img'], res['lidar2cam'], warp,
                                         (64, 128), flip_width)
            got = res['past_depth'][t].numpy().astype(np.float64)
            assert got.shape == ref.shape
            # the renderer rebuilds the warp in float64 and renders in float32, the reference
            # takes AffineResize's float32 matrix in float64: a point within ~1e-4 px of a
            # pixel edge may land on the other side, nothing else may differ
            same = np.isclose(got, ref, rtol=1e-5, atol=1e-4)
            assert same.mean() >= 0.999, (seed, t, same.mean())
            shown += int((ref > 0).sum())
        assert shown > 200                # the traversals really show in the warped image
    assert SHIFT_SCALE not in steps or any(moved)     # a draw both shifted and scaled


def test_affine_warp_keeps_depth_on_the_warped_image_content():
    """The painted wall, warped by AffineResize after RandomShiftScale, stays under its
    depth (the half-pixel convention of cv2 is handled)."""
    for seed in range(4):
        random.seed(seed)
        out = run_pipeline([SHIFT_SCALE, dict(AFFINE, img_scale=(160, 120))], painted_sample())
        assert out['img'].shape[:2] == (120, 160) and out['affine_aug']
        assert image_depth_iou(out) > 0.9


def test_warps_the_renderer_cannot_follow_raise_naming_the_transform():
    random.seed(0)
    shifted = TRANSFORMS.build(SHIFT_SCALE)(painted_sample())
    with pytest.raises(NotImplementedError, match='RandomShiftScale.*AffineResize'):
        TRANSFORMS.build(dict(type='AsyncDepthRenderer'))(shifted)   # not warped yet
    warped = TRANSFORMS.build(AFFINE)(painted_sample())
    perspective = warped['trans_mat'].copy()
    perspective[2, 0] = 1e-3
    with pytest.raises(NotImplementedError, match='AffineResize trans_mat is not .* affine'):
        TRANSFORMS.build(dict(type='AsyncDepthRenderer'))(dict(warped, trans_mat=perspective))
    rotated = warped['trans_mat'].copy()
    rotated[0, 1] = 0.1
    with pytest.raises(NotImplementedError, match='AffineResize trans_mat holds a rotation'):
        TRANSFORMS.build(dict(type='AsyncDepthRenderer'))(dict(warped, trans_mat=rotated))
    # a resize before AffineResize, without RandomShiftScale: the warped size is unknown
    with pytest.raises(NotImplementedError, match='AffineResize after a resize'):
        run_pipeline([RESIZE, AFFINE], painted_sample())
    # a record that no AffineResize of these records gives (here: another source size)
    with pytest.raises(NotImplementedError, match='does not match'):
        TRANSFORMS.build(dict(type='AsyncDepthRenderer'))(dict(warped, ori_shape=(90, 120)))
    # with RandomShiftScale's center / size a resize before the warp is followed
    random.seed(1)
    out = run_pipeline([RESIZE, SHIFT_SCALE, dict(AFFINE, img_scale=(160, 120))],
                       painted_sample())
    assert image_depth_iou(out) > 0.9


LSS_PAPER_RANGES = {
    'lss-asyncdepth_swin-t_resnet-bev_centerhead_4xb2-20e_lyft-resplit.py':
        [-51.2, -51.2, -5.0, 51.2, 51.2, 3.0],
    'lss-asyncdepth_swin-t_resnet-bev_centerhead_4xb2-20e_ithaca365.py':
        [0.0, -25.6, -5.0, 51.2, 25.6, 3.0]}


def _seen_from_10_m(point):
    """A camera 10 m behind ``point`` along LiDAR +x, looking at it: the point lands
    near the image centre, whatever its position."""
    lidar2cam = LIDAR2CAM.copy()
    lidar2cam[:3, 3] = -LIDAR2CAM[:3, :3] @ (np.asarray(point) - [10.0, 0.0, 0.0])
    return lidar2cam


@pytest.mark.parametrize('name', sorted(LSS_PAPER_RANGES))
def test_past_points_outside_the_point_cloud_range_do_not_reach_the_maps(name):
    """The Lift-Splat renderer's range (the authors' PointsRangeFilter): a point 0.1 m
    inside each of the six bounds is drawn; 0.1 m outside it, it is not."""
    from mmengine.config import Config

    from asyncdepth_plugin.engine import find_transforms
    cfg = Config.fromfile(osp.join(osp.dirname(__file__), '..', '..', '..', 'configs',
                                   'asyncdepth', name))
    rng = LSS_PAPER_RANGES[name]
    steps = [t for w in ('train', 'test') for t in find_transforms(cfg, 'AsyncDepthRenderer', w)]
    assert steps and all(list(t.point_range) == rng for t in steps)
    renderer = TRANSFORMS.build(steps[0].to_dict())
    mid = [(rng[i] + rng[i + 3]) / 2 for i in range(3)]
    for axis in range(3):
        for bound, outward in ((rng[axis], -1.0), (rng[axis + 3], 1.0)):
            for delta, drawn in ((-0.1, True), (0.1, False)):
                p = list(mid)
                p[axis] = bound + outward * delta
                results = dict(past_points=[np.array([p], np.float32)],
                               past_mask=np.array([True]), lidar2cam=_seen_from_10_m(p),
                               cam2img=K, img_shape=(48, 64))
                depth = renderer(results)['past_depth'][0]
                assert (depth > 0).sum().item() == int(drawn), (axis, p)
                assert not drawn or depth.max().item() == pytest.approx(10.0)
    # without the range (the FCOS3D pipelines, as the authors'), every point is drawn
    far = [rng[3] + 20.0, 0.0, 0.0]
    plain = TRANSFORMS.build(dict(type='AsyncDepthRenderer'))(dict(
        past_points=[np.array([far], np.float32)], past_mask=np.array([True]),
        lidar2cam=_seen_from_10_m(far), cam2img=K, img_shape=(48, 64)))
    assert plain['past_depth'][0].max().item() == pytest.approx(10.0)
    with pytest.raises(ValueError, match='point_range'):
        TRANSFORMS.build(dict(type='AsyncDepthRenderer', point_range=[0, 0, 0, 1, 1]))


def test_rotate_first_turns_the_source_about_its_centre_and_stays_aligned():
    """The authors' rotate_first: the raw image rotates about its own centre before the
    resize and crop, so the source centre lands where it lands unrotated (the final image's
    centre stays put without rotate_first); image and depth maps stay aligned."""
    from asyncdepth_plugin.datasets.transforms.image_aug import sample_image_aug
    src, final = (96, 128), (80, 112)
    args = (src, final, (1.2, 1.2), (0.1, 0.1), (25.0, 25.0), False, True)
    still, _ = sample_image_aug(*args[:4], (0.0, 0.0), False, True, np.random.default_rng(0))
    first, _ = sample_image_aug(*args, np.random.default_rng(0), rotate_first=True)
    last, _ = sample_image_aug(*args, np.random.default_rng(0), rotate_first=False)
    c_src = np.array([src[1] / 2, src[0] / 2, 1.0])
    c_fin = np.array([final[1] / 2, final[0] / 2, 1.0])
    assert np.allclose(first @ c_src, still @ c_src)
    assert np.allclose(last @ np.linalg.inv(still) @ c_fin, c_fin)
    assert not np.allclose(first, last)                    # another image: the bottom crop
    aug = TRANSFORMS.build(dict(type='RandomImageAug3D', final_hw=final, resize_lim=(1.2, 1.2),
                                bot_pct_lim=(0.1, 0.1), rot_lim=(25.0, 25.0), rand_flip=True,
                                seed=3, rotate_first=True))
    renderer = TRANSFORMS.build(dict(type='AsyncDepthRenderer'))
    for i in range(4):
        assert image_depth_iou(renderer(aug(painted_sample(sample_idx=i)))) > 0.9
