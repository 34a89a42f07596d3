"""
The general wear loop: a fourth mass and a contact patch
========================================================

``examples/general_wear_loop.py``, run here as it is: a quarter car with a cab on a mount
(a fourth mass), entered as the TOML vehicle ``examples/cab_vehicle.toml`` and as a
python-control system built from the mass, spring and damper matrices (both give the same
roots), and the thesis tyre's map with a point contact and with a 0.12 m contact patch.
"""
from _gallery import run_example

run_example("general_wear_loop.py")
