"""
Diagonal wear: the two-rib tyre
===============================

``examples/diagonal_wear.py``, run here as it is: the thesis tyre with a roll degree of
freedom and two ribs (the ``two-rib-tyre`` preset) with ``rib_split = 0.3``, its bands on both
branches with the phase between the ribs, and the simulated tread unrolled, where the spots
of the roll branch stand at an angle across the tread.
"""
from _gallery import run_example

run_example("diagonal_wear.py")
