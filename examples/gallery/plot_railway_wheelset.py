"""
A railway wheelset: polygon order against speed
===============================================

``examples/railway_wheelset.py``, run here as it is: the modal wheelset on two rails with
Hertz contact and Archard wear (the ``railway-wheelset`` preset), mapped over 100-400 km/h for
polygon orders 1-40 with the growth of the faster in-phase and anti-phase branch as colour,
the dominant order at each speed and the constant-frequency lines of the growth peaks.
"""
from _gallery import run_example

run_example("railway_wheelset.py")
