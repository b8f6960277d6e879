"""Units and physical constants, stated once. SI inside the code; degrees and km/h only at the edges."""

import math

DEG = math.pi / 180.0
"""Radians per degree."""
KMH = 1.0 / 3.6
"""Metres per second per km/h."""
GRAVITY_MPS2 = 9.81
"""Gravitational acceleration [m/s^2], the value the thesis's model uses."""
