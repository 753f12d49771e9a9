"""The virtual instrument: a probe with known coefficients, a turntable, stations.

Everything here is truth for tests and demos: the calibration and survey code never
import it, they only read the tables it writes.
"""
