"""The synthetic scene generator: folded garments on a table, seen by a Kinect-type sensor.

Beside the pipeline, not inside it: it is the project's data set (training and evaluation).

>>> from foldsense.synth import make_scene
>>> scene = make_scene(7, n_folds=2)
>>> scene.depth.shape, scene.axes.shape
((480, 640), (2, 2, 2))
"""

from .garments import GARMENT_TYPES, GarmentShape, make_garment
from .scene import NoiseSource, Scene, SceneConfig, SceneError, load_scene, make_scene, save_scene
from .sensor import SensorModel, sensor_statistics

__all__ = [
    "GARMENT_TYPES",
    "GarmentShape",
    "make_garment",
    "NoiseSource",
    "Scene",
    "SceneConfig",
    "SceneError",
    "make_scene",
    "save_scene",
    "load_scene",
    "SensorModel",
    "sensor_statistics",
]
