"""bambi_fw: avoidance firmware module, its harness, and the coverage flight around it.

Frames: NED (north-east-down) for every world-frame vector, FRD (forward-right-down)
for body-frame vectors, yaw in radians clockwise from north (NED convention).
"""

__version__ = "0.1.0"
