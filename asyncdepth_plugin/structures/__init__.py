from .box_transforms import transform_lidar_boxes

__all__ = ['transform_lidar_boxes']
