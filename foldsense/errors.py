"""The package's exception hierarchy.

Every error foldsense raises on purpose is a :class:`FoldsenseError`. Errors caused by a
value the caller passed are also :class:`ValueError` subclasses, so ``except ValueError``
keeps working for callers who do not care about foldsense's own types.
"""

from __future__ import annotations

__all__ = [
    "FoldsenseError",
    "InputError",
    "DepthShapeError",
    "DepthDtypeError",
    "DepthValueError",
    "DepthBinningError",
    "EmptyDepthError",
    "NoValidDepthError",
    "NoGarmentError",
    "GarmentTouchesBorderError",
    "DepthFileError",
    "GarmentMaskError",
    "IntrinsicsError",
    "ModelError",
    "SpecError",
    "MethodError",
    "SeedRangeError",
]


class FoldsenseError(Exception):
    """Base class of every error raised by foldsense."""


class InputError(FoldsenseError, ValueError):
    """The caller passed a value foldsense cannot work with."""


class DepthShapeError(InputError):
    """The depth image is not a 2-D array of a usable size."""


class DepthDtypeError(InputError):
    """The depth image does not have a numeric (integer or floating) dtype."""


class DepthValueError(InputError):
    """The depth values are not plausible (negative, or not in the stated unit)."""


class DepthBinningError(InputError):
    """A binning of the depth image that cannot be made: a factor that is not a positive integer,
    or blocks too large for the image (:func:`foldsense.depth.bin_depth`)."""


class EmptyDepthError(InputError):
    """The depth image has no pixels."""


class NoValidDepthError(InputError):
    """The depth image has too few valid readings (0, NaN and inf are missing)."""


class NoGarmentError(InputError):
    """Nothing stands above the table plane by more than the sensor noise."""


class GarmentTouchesBorderError(InputError):
    """The garment touches the image border (or the sensor's dead band), so its outline is cut."""


class DepthFileError(InputError):
    """A depth file cannot be read: unknown suffix, missing key, or not a depth image."""


class GarmentMaskError(InputError):
    """A garment mask passed in is unusable: not a 2-D boolean or integer image of the depth's shape."""


class IntrinsicsError(InputError):
    """Camera intrinsics that no pinhole camera has: a focal length that is not positive and
    finite, a principal point that is not finite, or an image size below one pixel."""


class ModelError(FoldsenseError):
    """A trained model file is missing, tampered with, or from an incompatible version."""


class SpecError(FoldsenseError, ValueError):
    """A factor-graph specification is malformed."""


class MethodError(FoldsenseError, ValueError):
    """An unknown inference method, or a bad ``n_folds``, asked of :func:`foldsense.analyze`."""


class SeedRangeError(FoldsenseError, ValueError):
    """A range of scene seeds that runs off both seed ranges, training's and evaluation's, or below 0."""
