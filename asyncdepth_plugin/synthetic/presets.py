"""SynthTown presets: how big a world, how many traversals, which sensor resolution."""
from dataclasses import dataclass, replace

__all__ = ['Preset', 'PRESETS', 'get_preset']


@dataclass(frozen=True)
class Preset:
    """Size and sensor settings of a generated dataset.

    Args:
        name (str): Preset name.
        routes_per_region (int): Routes in each of the two regions (Lyft format); the
            Ithaca365 format chains all routes of one region into one loop.
        route_length (float): Length of a route in metres.
        traversals (int): Drives of every route (each a scene; different traffic, light).
        frame_hz (float): Keyframe rate (Lyft keyframes: 5 Hz).
        lyft_img_hw (tuple[int, int]): (H, W) of the Lyft-like cameras (aspect of 1024x1224).
        ithaca_img_hw (tuple[int, int]): (H, W) of the Ithaca-like cameras (1208x1920).
        lyft_beams (int): LiDAR beams of the Lyft-like rig.
        ithaca_beams (int): LiDAR beams of the Ithaca-like rig (real: 128).
        azimuth_steps (int): LiDAR columns per revolution.
        lidar_range (float): LiDAR range limit in metres.
        traffic_density (float): Scale of the number of transient objects.
        annotation_range (float): Objects within this xy distance of the ego are annotated.
        place_spacing (float): Ithaca365 keyframes are taken at fixed places along the
            route, this far apart, so every drive has a frame at every place.
    """
    name: str
    routes_per_region: int
    route_length: float
    traversals: int
    frame_hz: float
    lyft_img_hw: tuple
    ithaca_img_hw: tuple
    lyft_beams: int
    ithaca_beams: int
    azimuth_steps: int
    lidar_range: float
    traffic_density: float = 1.0
    annotation_range: float = 60.0
    place_spacing: float = 2.0


PRESETS = {
    # for tests: seconds on one core, a few MB
    'tiny': Preset('tiny', routes_per_region=1, route_length=90.0, traversals=4, frame_hz=2.5,
                   lyft_img_hw=(96, 114), ithaca_img_hw=(72, 114), lyft_beams=16,
                   ithaca_beams=24, azimuth_steps=360, lidar_range=60.0,
                   place_spacing=4.0),
    # the README demo: enough frames for a model to learn something in minutes
    'demo': Preset('demo', routes_per_region=1, route_length=200.0, traversals=5,
                   frame_hz=5.0, lyft_img_hw=(128, 153), ithaca_img_hw=(120, 192),
                   lyft_beams=32, ithaca_beams=48, azimuth_steps=720, lidar_range=80.0),
    # the CPU study: the demo's sensors (the step costs the same), 4x the roads, so that a
    # model cannot learn one route by heart (SynthTown study report, "The Lyft layout")
    'study': Preset('study', routes_per_region=4, route_length=200.0, traversals=5,
                    frame_hz=5.0, lyft_img_hw=(128, 153), ithaca_img_hw=(120, 192),
                    lyft_beams=32, ithaca_beams=48, azimuth_steps=720, lidar_range=80.0),
    # accuracy experiments: thousands of frames, >= 5 traversals of every place
    'bench': Preset('bench', routes_per_region=4, route_length=300.0, traversals=6,
                    frame_hz=5.0, lyft_img_hw=(192, 230), ithaca_img_hw=(180, 288),
                    lyft_beams=32, ithaca_beams=64, azimuth_steps=1024, lidar_range=90.0),
}


def get_preset(name: str, **overrides) -> Preset:
    """The named preset, optionally with fields replaced.

    Raises:
        KeyError: for an unknown name, listing the known ones.
    """
    if name not in PRESETS:
        raise KeyError(f'unknown preset {name!r}; known presets: {", ".join(PRESETS)}')
    return replace(PRESETS[name], **overrides) if overrides else PRESETS[name]
