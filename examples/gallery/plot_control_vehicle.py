"""
Your own vehicle from python-control
====================================

Any linear vehicle with one contact point enters the wear loop through its dynamic
contact stiffness K(lambda) [N/m], the normal force's response to a unit height at the
contact.  Here a quarter car is assembled in python-control from its mass, spring and
damper matrices, handed over as a state-space system with
:meth:`stability.VehicleModel.from_control`, and analysed like the shipped models.  As a
check, it gives the shipped quarter car's band edges.
"""
# %%
# The vehicle as a state space
# ----------------------------
# Coordinates (belt, axle, body).  The road height w acts on the belt through the residual
# stiffness cr; the output is the contact force's variation cr*(w - z_belt).
import control
import matplotlib.pyplot as plt
import numpy as np

from stability import VehicleModel, load_preset, stability_map

qcar = load_preset("thesis-quarter-car")
mb, ma, ms = 4.6, 20.0, 383.0                 # [kg]
cb, cr, cs = 0.941e6, 0.299e6, 19.6e3         # [N/m]
kb, ks = 147.0, 490.0                         # [Ns/m]
M = np.diag([mb, ma, ms])
C = np.array([[kb, -kb, 0], [-kb, kb + ks, -ks], [0, -ks, ks]])
Kmat = np.array([[cb + cr, -cb, 0], [-cb, cb + cs, -cs], [0, -cs, cs]])
Minv = np.linalg.inv(M)
A = np.block([[np.zeros((3, 3)), np.eye(3)], [-Minv @ Kmat, -Minv @ C]])
B = np.concatenate([np.zeros(3), Minv @ np.array([cr, 0.0, 0.0])])[:, None]
Cout = np.array([[-cr, 0, 0, 0, 0, 0]])
D = np.array([[cr]])
vehicle = control.ss(A, B, Cout, D)

# %%
# K on the imaginary axis
# -----------------------
# To first order, spot number k is unstable where Re K(j*Omega*k) < 0: where the force
# lags the height by more than 90 degrees.
W = np.logspace(0.5, 3.5, 2000)               # [rad/s]
K = vehicle(1j * W).ravel()
fig, ax = plt.subplots(figsize=(7, 3.5))
ax.semilogx(W / (2 * np.pi), K.real / cr, label="Re K / cr")
ax.semilogx(W / (2 * np.pi), K.imag / cr, label="Im K / cr")
ax.axhline(0, color="k", lw=0.6)
ax.set_xlabel("frequency [Hz]")
ax.set_ylabel("K(jW) / cr [-]")
ax.legend()
fig.tight_layout()
plt.show()

# %%
# Into the wear loop
# ------------------
# With no masses known to the package, the static normal force Fn0 [N] is a parameter;
# the wear law's other parameters default to the thesis tyre's.
car = VehicleModel.from_control(vehicle, Fn0=(mb + ma + ms) * 9.81, r=0.3)
print(f"kappa = {float(car.kappa):.4g} m/N, Cwear = kappa*K(inf) = {float(car.cwear):.4g}")
mine = stability_map(car, 20.0, 130.0, dv=1.0, kmax=8, progress=False)
shipped = stability_map(qcar, 20.0, 130.0, dv=1.0, kmax=8, progress=False)
for a, b in zip(mine.bands, shipped.bands):
    print(f"k = {a.k}: {a.v_from:.6f} .. {a.v_to:.6f} km/h  (shipped quarter car "
          f"{b.v_from:.6f} .. {b.v_to:.6f})")
mine.plot()
plt.show()
