"""boretrace: north-seeking FOG borehole survey software.

Calibration of the strapdown unit, static gyrocompass survey solution with
quality checks, and a virtual instrument to exercise both without hardware.
Conventions (frames, signs, units) are fixed in ``docs/conventions.md``.
"""

__version__ = "0.1.0"
