"""``boretrace ui``: a local web page over the device client, calibration and job processing.

The server (:mod:`.server`) is a thin layer: every action calls the functions the command
line uses; see docs/ui.md.
"""
