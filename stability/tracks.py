"""Several wear tracks: tread ribs, the two wheels of an axle (:theory:`tracks`).

Track i is a circumferential band of running surface that wears on its own (one rib
of a tyre, one wheel of an axle), with its height u_i, radius r_i, wear coefficient
kappa_i and contact patch F_i.  The mechanics couple the tracks through the dynamic
contact stiffness matrix

    f(lambda) = K(lambda) w(lambda)      K: m x m [N/m], lambda physical [rad/s]

(K_ij: force at contact i per unit height at contact j, w > 0 pushes the contact up),
and one revolution of track i lays down u_i(t) = u_i(t - T_i) - kappa_i*f_i(t).  With
equal radii the characteristic equation is det(e^(2*pi*s)*I - M(s)) = 0,
M(s) = I - diag(kappa)*F(s)*K(Omega*s)*F(s) (:mod:`stability.tracks_roots`).

Three model classes share :class:`TracksModel`'s interface (``m``, ``radii``,
``kappa``, ``patch_length``, ``wear_laws``, ``uniform_wear_per_rev``,
``state_space()``, ``K(lam)``, ``Fn0``):

* :class:`MultiTrackModel`: a user's K, from a python-control MIMO system, per-entry
  numerator/denominator lists ``[i][j]`` (descending powers of lambda) or A, B, C, D;
  kappa per track or each track's wear law (Veen, section 4; Sueoka, section 12).
* :class:`TwoRibTyreModel` (:func:`two_rib_tyre`): the thesis tyre with a roll degree of
  freedom, ribs at +-b on cr/2 each, kappa_i = 2*kappa*(1 + sigma_i*rib_split).
* :class:`WheelsetModel` (:func:`railway_wheelset`): a modal wheelset on two rails
  (rail mass on a pad, sleeper mass on ballast), linearised Hertz contact, Archard wear
  (Sueoka's law with n = 1) from a tread wear rate.

Per-track parameters take one value for all tracks or one per track; ``replace`` and
``--set`` also take ``NAME_i`` (1-based) for track (or mode) i alone, e.g.
``radius_2=0.461`` or ``mode_f_3=85``.
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields, replace as _dc_replace
from functools import cached_property
import difflib
import math

import numpy as np
from numpy.typing import ArrayLike

from .docpages import theory_page
from .errors import ParameterError
from .magic_formula import MF_CLASSES, MF_KEYS, MagicFormula
from .coupling import Body, block_state_space, couple, sum_state_space
from .frf import ModalTable, block_diagonal
from .mechanics import contact_state_space as _contact_state_space
from .mechanics import modal_form
from .models import TyreModel, rotation_speed
from .parameters import SPECS, TRACK_SPECS, real_array, validate_value
from .patch import PATCH_PRESSURES, patch_angle
from .rail import BEAM_DEFAULTS, BEAM_KEYS, FIT_FMAX, FIT_FMIN, BeamRail
from .vehicle import POLE_RHP_TOL, check_no_integrator
from .wear import (SUEOKA_LAWS, check_cwear, check_pin_and_law, check_wear_law, law_kappas, sueoka_kappa,
                   warn_cwear, wear_coefficient)

__all__ = ["TracksModel", "MultiTrackModel", "TwoRibTyreModel", "WheelsetModel", "two_rib_tyre",
           "railway_wheelset", "TRACK_KINDS", "check_key", "model_from_values", "model_title"]

def model_title(model) -> str:
    """The model in a title: its kind, and its set's name in quotes where that differs.

    Parameters
    ----------
    model : TracksModel
        A several-track model.

    Returns
    -------
    str
        e.g. ``"two-rib-tyre"`` (the preset of that name), ``"two-rib-tyre*"`` (that preset
        with parameters changed) or ``"multi-track 'cab'"``.
    """
    name = getattr(model, "name", "") or ""
    if name.rstrip("*") in ("", model.kind):          # the preset of that name (* = changed by --set)
        return model.kind + name[len(name.rstrip("*")):]
    return f"{model.kind} '{name}'"


#: The several-track model kinds (``model = ...`` in a parameter file).
TRACK_KINDS = ("multi-track", "two-rib-tyre", "railway-wheelset")
#: A modal decomposition of A is used to evaluate K when its eigenvector matrix is
#: better conditioned than this; otherwise K = C (lambda I - A)^-1 B + D by solves.
MODAL_COND_MAX = 1e8
PATCH_ANGLE_MAX = math.pi / 4      # as for one track (models.PATCH_ANGLE_MAX)
#: The railway wheelset's rails: section 14's lumped rail mass, or section 15's continuous beam.
TRACKS = ("lumped", "beam")
AXLES_MAX = 6                      # axles on one rail (a bogie has 2; 6 is three bogies' worth)
BEAM_FIT_RTOL = 1e-3               # the continuous rail's fit: exact data, so tighter than FIT_RTOL
#: Largest |entry| of K's matrices A, B, C, D [SI units]: products of a few entries (K's
#: residues, the loop's eigenvalues) must stay inside the double range; no mechanics
#: comes near it (a Hertz contact is 1e9 N/m, a modal stiffness 1e12 N/m).
MATRIX_ENTRY_MAX = 1e100
#: A direction of a realisation of K whose staircase singular value is below this,
#: relative to its block, is uncontrollable (or unobservable) and removed (:func:`_minimal`).
MINREAL_RTOL = 1e-10
#: The reduced realisation must give K to this relative accuracy at the test points.
MINREAL_CHECK_RTOL = 1e-9


# ---------------------------------------------------------------- validation helpers
def _number(name: str, value, lo: float = 0.0, hi: float = math.inf, closed: bool = False,
            unit: str = "") -> float:
    """A finite float with lo < value <= hi (lo <= value when closed), or ParameterError."""
    try:
        if isinstance(value, (bool, str)):
            raise TypeError
        x = float(value)
    except (TypeError, ValueError):
        what = f" [{unit}]" if unit else ""
        raise ParameterError(f"parameter '{name}' = {value!r} must be a number{what}") from None
    ok = math.isfinite(x) and (lo <= x if closed else lo < x) and x <= hi
    if not ok:
        op = ">=" if closed else ">"
        top = f" and <= {hi:g}" if math.isfinite(hi) else ""
        raise ParameterError(f"parameter '{name}' = {x:g} is outside the allowed range {op} {lo:g}"
                             + top + (f" {unit}" if unit else ""), name=name)
    return x


def _spec(name: str, value, label: str | None = None) -> float:
    """:func:`_number` with the range and unit of ``name``'s spec (TRACK_SPECS, else SPECS)."""
    s = TRACK_SPECS.get(name) or SPECS[name]
    return _number(label or name, value, s.lo, s.hi, s.closed, "" if s.unit == "-" else s.unit)


def _per_track(name: str, value, m: int, check=None) -> np.ndarray:
    """One value for all tracks, or exactly one per track: an (m,) float array."""
    if value is None:
        raise ParameterError(f"parameter '{name}' is missing (one value per track)")
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"parameter '{name}' = {value!r} must be a number or a list of numbers, "
                             "one per track") from None
    if a.ndim == 0:
        a = np.full(m, float(a))
    if a.ndim != 1 or a.size != m:
        raise ParameterError(f"parameter '{name}' has {a.size if a.ndim == 1 else np.shape(value)} "
                             f"values; give one per track ({m}) or one for all")
    if check is not None:
        a = np.array([check(f"{name}_{i + 1}" if m > 1 else name, x) for i, x in enumerate(a)])
    a.setflags(write=False)
    return a


def _pinned_kappa(value, m: int) -> np.ndarray:
    """A pinned kappa per track [m/N]; kappa <= 0 warned as for one track (wear.warn_cwear)."""
    k = _per_track("kappa", value, m, lambda n, x: _number(n, x, -math.inf, unit="m/N"))
    on = lambda mask: "" if mask.all() else f" on track{'s' if mask.sum() > 1 else ''} " + \
        ", ".join(str(i + 1) for i in np.flatnonzero(mask))
    if np.any(k < 0):
        warn_cwear(pinned=True, name="kappa", where=on(k < 0))
    if np.any(k == 0):
        warn_cwear(zero=True, name="kappa", where=on(k == 0))
    return k


def _per_track_optional(name, value, m):
    if value is None:
        return None
    if np.ndim(value) == 0 or all(v is not None for v in np.ravel(np.asarray(value, dtype=object))):
        return _per_track(name, value, m, lambda n, x: _number(n, x, -math.inf))
    raise ParameterError(f"parameter '{name}' must give a value for every track, or none")


def _matrix(name: str, value, rows: int | None = None, cols: int | None = None,
            meaning: str = "") -> np.ndarray:
    """K's matrix ``name`` as a finite float array of shape (rows, cols) (None: any size).

    An empty matrix (``[]``) has shape (rows, cols) when one of them is 0 (no states: a
    static K).  Booleans, strings, ragged rows, non-finite entries and entries beyond
    :data:`MATRIX_ENTRY_MAX` are refused by name.
    """
    a = real_array(value, f"K's matrix {name}")
    want = f"{'?' if rows is None else rows} x {'?' if cols is None else cols}"
    if a.size == 0 and 0 in (rows, cols):
        return np.zeros((rows or 0, cols or 0))
    if a.ndim == 0 and rows == cols == 1:
        a = a.reshape(1, 1)                # one state's A written as a number
    if a.ndim == 1 and a.size and (rows == 1 or (rows is None and cols is None)):
        a = a[None, :]                     # one row written without the outer brackets
    if a.ndim != 2 or (rows is not None and a.shape[0] != rows) or (cols is not None and a.shape[1] != cols):
        got = " x ".join(str(x) for x in a.shape) if a.ndim else "a number"
        raise ParameterError(f"K's matrix {name} must be {want}{meaning}, got {got}")
    if not np.all(np.isfinite(a)):
        raise ParameterError(f"K's matrix {name} has non-finite entries")
    big = np.abs(a) > MATRIX_ENTRY_MAX
    if np.any(big):
        raise ParameterError(f"K's matrix {name} has an entry {a[big].flat[0]:g} outside the allowed "
                             f"range |x| <= {MATRIX_ENTRY_MAX:g} (SI units)")
    return a


def _minimal(A, B, C, D):
    """A minimal realisation of K (only its controllable and observable states), or the input.

    Per-entry realisations (:func:`_realise_entries`) repeat each shared pole once per
    entry, and a user's A may hold modes that no height moves or no force sees; the root
    solvers would take those for poles of K.  The uncontrollable directions are removed
    by an orthogonal staircase on (A, B), then the unobservable ones on (A^T, C^T).  The
    reduction is kept only if K agrees with the given realisation to
    :data:`MINREAL_CHECK_RTOL` at test points near every pole and away from them.

    Returns
    -------
    A, B, C, D : np.ndarray
        The reduced realisation (same K, fewer or as many states).
    """
    n = A.shape[0]
    if n == 0:
        return A, B, C, D
    T = _reachable_basis(A, B)
    Ar, Br, Cr = T.T @ A @ T, T.T @ B, C @ T
    if Ar.shape[0]:
        T = _reachable_basis(Ar.T, Cr.T)
        Ar, Br, Cr = T.T @ Ar @ T, T.T @ Br, Cr @ T
    if Ar.shape[0] == n:
        return A, B, C, D
    p = np.linalg.eigvals(A)
    w = np.concatenate([np.abs(p[np.abs(p) > 0]), [1.0]])
    lam = np.concatenate([1j * w * 1.01, 1j * w * 0.99, p + 0.05 * w[:p.size] + 1e-3,
                          (0.5 + 1j) * np.geomspace(w.min() * 0.1, w.max() * 10, 7)])

    def K(a, b, c):
        eye = np.eye(a.shape[0])
        return np.array([D + c @ np.linalg.solve(z * eye - a, b.astype(complex)) if a.shape[0] else D
                         for z in lam])

    K0, K1 = K(A, B, C), K(Ar, Br, Cr)
    scale = np.max(np.abs(K0), axis=(1, 2)) + 1e-300
    if np.all(np.max(np.abs(K1 - K0), axis=(1, 2)) <= MINREAL_CHECK_RTOL * scale):
        return Ar, Br, Cr, D
    return A, B, C, D


def _reachable_basis(A, B):
    """An orthonormal basis (n x r) of the controllable subspace of (A, B) (block Krylov).

    Each new block A @ (last block) is orthogonalised against the basis found so far
    (twice, for accuracy); its singular values below :data:`MINREAL_RTOL` times the block's
    size before the projection are directions already reached.
    """
    n = A.shape[0]
    basis = np.zeros((n, 0))
    block = B
    while basis.shape[1] < n and block.size:
        size = np.linalg.norm(block, 2)
        if size == 0:
            break
        new = block - basis @ (basis.T @ block)
        new = new - basis @ (basis.T @ new)
        U, sv, _ = np.linalg.svd(new, full_matrices=False)
        keep = sv > MINREAL_RTOL * size
        if not np.any(keep):
            break
        block = U[:, keep]
        basis = np.hstack([basis, block])
        block = A @ block
    return basis


def _realise_entries(num, den, m):
    """A state-space realisation of K from per-entry numerator/denominator lists [i][j].

    Each entry num_ij/den_ij (descending powers of lambda) gets its observable canonical
    form, scaled so that the den is monic; the blocks are stacked (the realisation is
    not minimal, but K's values and poles are exact).  Refuses an improper entry.
    """
    blocks_A, cols_B, rows_C = [], [], []
    D = np.zeros((m, m))
    for i in range(m):
        for j in range(m):
            try:
                nu_, de = (np.trim_zeros(np.atleast_1d(real_array(c[i][j], f"K's {what}[{i}][{j}]")), "f")
                           for what, c in (("num", num), ("den", den)))
            except (TypeError, IndexError, KeyError):
                raise ParameterError(f"K's num/den must be {m} x {m} lists of coefficient lists "
                                     f"([i][j], descending powers of lambda); entry [{i}][{j}] is "
                                     "missing") from None
            for what, c in (("num", nu_), ("den", de)):
                if c.ndim != 1 or not np.all(np.isfinite(c)):
                    raise ParameterError(f"K's {what}[{i}][{j}] must be a list of finite numbers")
            if de.size == 0:
                raise ParameterError(f"K's den[{i}][{j}] must not be zero")
            if nu_.size == 0:
                continue
            while de.size > 1 and nu_.size > 1 and de[-1] == 0.0 and nu_[-1] == 0.0:
                nu_, de = nu_[:-1], de[:-1]      # a common factor lambda cancels exactly
            if nu_.size > de.size:
                raise ParameterError(
                    f"K is improper: entry [{i}][{j}] has numerator degree {nu_.size - 1} > "
                    f"denominator degree {de.size - 1} (the force would respond to the height's "
                    "derivatives without limit); give a proper K(lambda) [N/m]")
            nu_ = nu_ / de[0]
            de = de / de[0]
            q = de.size - 1
            pad = np.zeros(q + 1)
            pad[q + 1 - nu_.size:] = nu_
            D[i, j] = pad[0]
            if q == 0:
                continue
            rem = pad[1:] - pad[0] * de[1:]          # strictly proper remainder, descending
            # controllable canonical form: x' = Ac x + e_q u, y = c x
            Ac = np.zeros((q, q))
            Ac[0, :] = -de[1:]
            Ac[1:, :-1] += np.eye(q - 1)
            b = np.zeros(q)
            b[0] = 1.0
            blocks_A.append(Ac)
            cols_B.append((j, b))
            rows_C.append((i, rem))
    n = sum(a.shape[0] for a in blocks_A)
    A = np.zeros((n, n))
    B = np.zeros((n, m))
    C = np.zeros((m, n))
    k = 0
    for Ac, (j, b), (i, c) in zip(blocks_A, cols_B, rows_C):
        q = Ac.shape[0]
        A[k:k + q, k:k + q] = Ac
        B[k:k + q, j] = b
        C[i, k:k + q] = c
        k += q
    return A, B, C, D


# ---------------------------------------------------------------- shared behaviour
_ALIAS = {"kappa_pin": "kappa"}       # field -> key of replace/--set/files


class TracksModel:
    """Behaviour shared by every several-track model (:theory:`tracks`).

    Subclasses are frozen dataclasses; they provide ``_mechanics()`` (A, B, C, D),
    ``radii``, ``Fn0``, ``_kappa()``, ``wear_laws`` and ``uniform_wear_per_rev``.
    """

    #: Mechanical parameters the report's study varies (none: a user-given K has no names).
    study_parameters = ()
    #: Each track's name on plots, track 1 first (default "track i").
    track_names: tuple = ()
    #: The :class:`~stability.fit.FitReport` of every part of K fitted to data (none: K exact).
    fit_reports = ()
    #: Parameters are scalars: a design sweep solves one set at a time.
    batches = False
    #: The model was entered as its K (a user's): its sign and phase are checked.
    entered_as_K = False

    def combined_law_kappas(self) -> tuple | None:
        """Each track's (kappa_veen, kappa_s) [m/N] under the combined law, or None.

        Returns
        -------
        tuple of np.ndarray (m,) or None
            None unless some track has ``wear_law = "combined"`` and kappa is not pinned
            (:theory:`wear-laws`).
        """
        if "combined" not in tuple(self.wear_laws) or getattr(self, "kappa_pin", None) is not None:
            return None
        return self._combined_law_kappas()

    def _combined_law_kappas(self) -> tuple:
        raise NotImplementedError(f"{type(self).__name__} has no combined wear law")

    kind = ""
    #: fields holding one value per track (``NAME_i`` sets track i)
    _TRACK_FIELDS: tuple = ("patch_length",)
    #: fields holding one value per mode (``NAME_i`` sets mode i)
    _MODE_FIELDS: tuple = ()

    # ------------------------------------------------------------ mechanics
    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """K as x' = A x + B w, f = C x + D w (w (m,) heights [m], f (m,) forces [N]).

        Returns
        -------
        A, B, C, D : np.ndarray
            Float arrays (n x n, n x m, m x n, m x m), SI units.
        """
        A, B, C, D = self._ss
        return A.copy(), B.copy(), C.copy(), D.copy()

    @cached_property
    def _ss(self):
        return tuple(np.asarray(x, dtype=float) for x in self._mechanics())

    @property
    def m(self) -> int:
        """Number of tracks [-]."""
        return int(self._ss[3].shape[0])

    @cached_property
    def _modal(self):
        """(p, CV, WB) with K(lam) = D + CV diag(1/(lam - p)) WB, or None (solve instead)."""
        A, B, C, _ = self._ss
        if A.shape[0] == 0:
            return (np.zeros(0, complex), np.zeros((self.m, 0), complex), np.zeros((0, self.m), complex))
        p, V = np.linalg.eig(A)
        if not np.isfinite(np.linalg.cond(V)) or np.linalg.cond(V) > MODAL_COND_MAX:
            return None
        return p, C @ V, np.linalg.solve(V, B.astype(complex))

    @cached_property
    def _residues(self):
        """The rank-one residues R_n = CV[:, n] WB[n, :] of K's partial fractions, (npoles, m*m)."""
        p, CV, WB = self._modal
        return np.einsum("in,nj->nij", CV, WB).reshape(p.size, self.m ** 2)

    def _partial_sum(self, g, shape):
        """sum_n g[..., n] * R_n, (shape + (m, m)) (a loop over the few poles beats a GEMM here)."""
        R = self._residues
        out = np.zeros(shape + (R.shape[1],), complex)
        for n in range(R.shape[0]):
            out += g[..., n:n + 1] * R[n]
        return out.reshape(shape + self._ss[3].shape)

    def poles(self) -> np.ndarray:
        """Poles of K [rad/s] (eigenvalues of A; the mechanics' modes).

        Returns
        -------
        np.ndarray, complex
        """
        return np.linalg.eigvals(self._ss[0]) if self._ss[0].size else np.zeros(0, complex)

    def K(self, lam: ArrayLike) -> np.ndarray:
        """Dynamic contact stiffness matrix K(lambda) [N/m] (:theory:`tracks`).

        Parameters
        ----------
        lam : array_like, complex
            Physical Laplace values [rad/s], any shape.

        Returns
        -------
        np.ndarray, complex, shape ``lam.shape + (m, m)``
            K_ij: force at contact i [N] per unit height at contact j [m].
        """
        lam = np.asarray(lam, dtype=complex)
        A, B, C, D = self._ss
        modal = self._modal
        if modal is not None:
            p, CV, WB = modal
            return D + self._partial_sum(1.0 / (lam[..., None] - p), lam.shape)
        n = A.shape[0]
        Z = lam[..., None, None] * np.eye(n) - A
        return D + C @ np.linalg.solve(Z, np.broadcast_to(B, Z.shape[:-2] + B.shape))

    def dK(self, lam: ArrayLike) -> np.ndarray:
        """dK/dlambda [N/m per rad/s] at physical Laplace values (shape ``lam.shape + (m, m)``).

        Parameters
        ----------
        lam : array_like, complex
            Physical Laplace values [rad/s].

        Returns
        -------
        np.ndarray, complex
        """
        lam = np.asarray(lam, dtype=complex)
        modal = self._modal
        if modal is not None:
            p, CV, WB = modal
            return self._partial_sum(-1.0 / (lam[..., None] - p) ** 2, lam.shape)
        A, B, C, _ = self._ss
        n = A.shape[0]
        Z = lam[..., None, None] * np.eye(n) - A
        X = np.linalg.solve(Z, np.broadcast_to(B, Z.shape[:-2] + B.shape))
        return -C @ np.linalg.solve(Z, X)

    @property
    def K_inf(self) -> np.ndarray:
        """K at infinite frequency, the matrix D [N/m] (m x m)."""
        return self._ss[3].copy()

    def _check_mechanics(self) -> None:
        p = self.poles()
        check_no_integrator(p, "K")
        bad = p[p.real > POLE_RHP_TOL * np.maximum(np.abs(p), 1.0)]
        if bad.size:
            raise ParameterError(
                f"K is unstable: it has poles in the open right half plane "
                f"({', '.join(f'{x:.4g}' for x in bad[:3])} rad/s); its wear loop has no stable "
                "reference to grow from")

    #: Half-width of the locus' det A view in omega = Im s [1/rad] (as the quarter car's).
    thesis_range = 15.0
    #: Length of the default initiation step along the circumference [m] (:class:`simulate.Initiation`).
    initiation_length = 0.01
    #: The default initiation's height against the contact's static deflection min_i Fn0_i/K_ii(inf):
    #: the thesis' 1 mm bump on the thesis tyre's 13.4 mm (Fn0/cr) is 7.5 % of it.
    INITIATION_DEFLECTION = 0.075

    @property
    def initiation_height(self) -> float:
        """Height of the default initiation step [m], scaled to the contacts' static deflection.

        ``INITIATION_DEFLECTION`` of min_i Fn0_i/K_ii(inf): a tyre rib's millimetre, a steel
        wheel's micrometres (the railway wheelset: 3.75 um on its 50 um Hertz deflection).
        """
        deflection = np.asarray(self.Fn0, float) / np.abs(np.diag(self.K_inf))
        return float(self.INITIATION_DEFLECTION * np.min(deflection))

    def modes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Modal form of :meth:`state_space`: xi' = lam*xi + b*w, f = c xi + D w (the simulator's).

        Returns
        -------
        lam : np.ndarray complex (n,)
            Poles [rad/s].
        b : np.ndarray complex (n, m)
            Input weights of the modes [per m of height of each track].
        c : np.ndarray complex (m, n)
            Output weights: the m contact forces [N per modal unit].
        D : np.ndarray (m, m)
            Feedthrough K(inf) [N/m].

        Raises
        ------
        ConvergenceError
            If the state matrix is defective (no diagonal, modal form).
        """
        return modal_form(*self.state_space())

    @property
    def output_names(self) -> tuple:
        """Names of the outputs of :meth:`state_space`: the m contact forces ``f1 .. fm``."""
        return tuple(f"f{i + 1}" for i in range(self.m))

    def det_A_unit(self) -> tuple[float, str]:
        """The divisor and unit label of det A = det(diag(e^(2*pi*rho_i*s)) - M(s)) for plots.

        Returns
        -------
        scale : float
            1 (det A is dimensionless: M = I - diag(kappa) F K F).
        unit : str
            "-".
        """
        return 1.0, "-"

    # ------------------------------------------------------------ tracks
    @property
    def r(self) -> float:
        """Radius of track 1 [m]: time is normalised by its rotation (:theory:`tracks`)."""
        return float(self.radii[0])

    @property
    def rho(self) -> np.ndarray:
        """Radius ratios rho_i = r_i/r_1 [-] (m,)."""
        return self.radii / self.radii[0]

    @property
    def equal_radii(self) -> bool:
        """True when every track has track 1's radius (one delay: :theory:`tracks`)."""
        return bool(np.all(self.radii == self.radii[0]))

    def Omega(self, speed: ArrayLike) -> np.ndarray:
        """Track 1's rotation speed V/r_1 [rad/s] at a forward speed [km/h].

        Parameters
        ----------
        speed : array_like
            Forward speed [km/h].

        Returns
        -------
        np.ndarray
            Omega [rad/s].
        """
        return rotation_speed(speed, self.r)

    @property
    def phi(self) -> np.ndarray:
        """Patch half-angles a_i/r_i [rad] (m,) (:theory:`patch`)."""
        return patch_angle(self.patch_length, self.radii)

    @property
    def kappa(self) -> np.ndarray:
        """Linear wear coefficient per track kappa_i [m/N] (m,)."""
        return self._kappa_cached

    @cached_property
    def _kappa_cached(self):
        k = np.asarray(self._kappa(), dtype=float)
        k = np.broadcast_to(k, (self.m,)).copy()
        if not np.all(np.isfinite(k)):
            raise ParameterError(f"the wear coefficients kappa = {k.tolist()} m/N are not finite")
        # the one-track rule |Cwear| < 1 (stability.wear.check_cwear) for the loop's static gain:
        # every eigenvalue of diag(kappa)*K(inf) (whose eigenvalues 1 - c are M(inf)'s)
        D = self._ss[3]
        with np.errstate(all="ignore"):
            kD = k[:, None] * D
        c = np.linalg.eigvals(kD) if D.size and np.all(np.isfinite(kD)) else \
            np.full(self.m, math.inf) if D.size else np.zeros(0)
        how = ("pinned kappa" if getattr(self, "kappa_pin", None) is not None else "the wear laws' kappa")
        check_cwear(np.abs(c), f"{how} = [{', '.join(f'{x:.4g}' for x in k)}] m/N: the largest |eigenvalue| "
                    f"of diag(kappa)*K(inf), K(inf) diagonal [{', '.join(f'{x:.4g}' for x in np.diag(D))}] "
                    f"N/m, so |kappa_i| < about {1.0 / max(float(np.max(np.abs(np.diag(D)))), 1e-300):.3g} "
                    "m/N")
        k.setflags(write=False)
        return k

    @property
    def cwear(self) -> np.ndarray:
        """Thesis-visible wear coefficient per track, kappa_i*K_ii(inf) [-] (m,)."""
        return self.kappa * np.diag(self._ss[3])

    @property
    def shape(self) -> tuple:
        """Broadcast shape of array parameters: () (several-track models take scalars)."""
        return ()

    @property
    def fn(self) -> float:
        """Highest undamped natural frequency of K's poles [Hz]."""
        p = self.poles()
        p = p[np.abs(p) > 0]
        return float(np.max(np.abs(p)) / (2 * math.pi)) if p.size else math.nan

    def _check_tracks(self) -> None:
        radii = self.radii
        if np.any(radii <= 0):
            i = int(np.argmax(radii <= 0))
            raise ParameterError(f"radius of track {i + 1} = {radii[i]:g} m must be positive "
                                 "(allowed > 0.01 and <= 5 m)")
        for i, r in enumerate(radii):
            _spec("r", r, f"radius_{i + 1}")
        if self.m < 2:
            raise ParameterError("a several-track model needs m >= 2 tracks; one track is the "
                                 f"vehicle model (model = 'vehicle', {theory_page('general-loop')})")
        if self.patch_pressure not in PATCH_PRESSURES:
            raise ParameterError(f"patch_pressure = {self.patch_pressure!r} is not allowed; use "
                                 + " or ".join(repr(p) for p in PATCH_PRESSURES))
        if np.any(self.phi >= PATCH_ANGLE_MAX):
            i = int(np.argmax(self.phi >= PATCH_ANGLE_MAX))
            raise ParameterError(f"patch_length_{i + 1} = {self.patch_length[i]} m covers more than a "
                                 f"quarter of the circumference of r = {radii[i]} m (phi = a/r < pi/4)")

    # ------------------------------------------------------------ parameters
    def _field_names(self) -> tuple:
        return tuple(f.name for f in fields(self))

    def valid_keys(self) -> tuple:
        """Names ``replace`` and ``--set`` accept for this model.

        Returns
        -------
        tuple of str
            Fields (``kappa`` for the pin), ``NAME_i`` for per-track and per-mode fields,
            Magic Formula coefficients where the model has one.
        """
        keys = [k for k in self._field_names() if k != "kappa_pin"] + ["kappa"]
        count = {f: self.m for f in self._TRACK_FIELDS}
        count.update({f: len(getattr(self, f)) for f in self._MODE_FIELDS})
        for f, n in count.items():
            keys += [f"{_ALIAS.get(f, f)}_{i + 1}" for i in range(n)]
        if "mf" in keys:
            keys += list(self.mf.coefficients()) + ["mf_variant"]
        return tuple(k for k in keys if k != "mf")

    def check_parameter(self, name: str) -> None:
        """Raise ParameterError unless ``name`` is a parameter of this model.

        Parameters
        ----------
        name : str
            Parameter name (a field, ``kappa``, ``NAME_i`` or a Magic Formula coefficient).

        Raises
        ------
        ParameterError
            With a "did you mean" hint.
        """
        keys = self.valid_keys()
        if name in keys:
            return
        near = difflib.get_close_matches(name, keys, n=1, cutoff=0.5)
        hint = f"; did you mean '{near[0]}'?" if near else ""
        raise ParameterError(f"unknown parameter '{name}' for the {self.kind} model{hint}")

    def replace(self, **changes):
        """A validated copy with parameters changed (:theory:`tracks` names).

        Parameters
        ----------
        **changes
            Fields by name (SI units, angles in deg); ``kappa`` pins the wear
            coefficient(s) [m/N]; ``NAME_i`` (1-based) changes track or mode i of a
            per-track or per-mode field (``radius_2``, ``mode_f_3``); Magic Formula
            coefficients and ``mf_variant`` go to the Magic Formula.

        Returns
        -------
        TracksModel
            The same class, validated (name suffixed with ``*`` unless given).

        Raises
        ------
        ParameterError
            For an unknown name or a value outside its range.
        """
        own: dict = {}
        mf_changes: dict = {}
        names = self._field_names()
        indexed = self._TRACK_FIELDS + self._MODE_FIELDS
        for key, value in changes.items():
            self.check_parameter(key)
            if key == "kappa":
                own["kappa_pin"] = value
            elif key in names:
                own[key] = value
            elif "mf" in names and (key in self.mf.coefficients() or key == "mf_variant"):
                mf_changes["variant" if key == "mf_variant" else key] = value
            else:
                base, _, idx = key.rpartition("_")
                base = {v: k for k, v in _ALIAS.items()}.get(base, base)
                assert base in indexed
                cur = own.get(base, getattr(self, base))
                if cur is None:
                    raise ParameterError(f"'{key}' sets one track of '{_ALIAS.get(base, base)}', "
                                         "which has no value yet; give all tracks' values first")
                n = self.m if base in self._TRACK_FIELDS else len(cur)
                arr = list(np.broadcast_to(np.asarray(cur, dtype=object), (n,))) if np.ndim(cur) == 0 \
                    else list(cur)
                arr[int(idx) - 1] = value
                own[base] = tuple(arr)
        if mf_changes:
            own["mf"] = self.mf.replace(**mf_changes)
        own.setdefault("name", self.name if self.name.endswith("*") else self.name + "*")
        return _dc_replace(self, **own)

    def replace_unchecked(self, **changes):
        """:meth:`replace` (several-track models are small; every copy is validated).

        Parameters
        ----------
        **changes
            As :meth:`replace`.

        Returns
        -------
        TracksModel
        """
        return self.replace(**changes)

    def parameters(self) -> dict:
        """All parameters as a flat dict (lists for per-track and per-mode values).

        Returns
        -------
        dict
        """
        out = {}
        for name in self._field_names():
            v = getattr(self, name)
            if name == "mf":
                out.update({k: float(x) for k, x in v.coefficients().items()})
                out["mf_variant"] = v.variant
                continue
            if v is None:
                continue
            out["kappa" if name == "kappa_pin" else name] = _plain(v)
        out["m"] = self.m
        out["radii"] = self.radii.tolist()
        out["kappa_tracks"] = self.kappa.tolist()
        return out


def _plain(v):
    if isinstance(v, str):
        return v
    if isinstance(v, (tuple, list, np.ndarray)):
        return [_plain(x) for x in v]
    if isinstance(v, (int, float, np.floating, np.integer)):
        return float(v)
    return v


def _wear_laws_of(wear_law, m) -> tuple:
    laws = (wear_law,) * m if isinstance(wear_law, str) else tuple(wear_law)
    if len(laws) != m:
        raise ParameterError(f"parameter 'wear_law' has {len(laws)} values; give one per track "
                             f"({m}) or one for all")
    return laws


# ---------------------------------------------------------------- a user's K
@dataclass(frozen=True, eq=False)
class MultiTrackModel(TracksModel):
    """A user-given m x m dynamic contact stiffness K with m wear tracks (:theory:`tracks`).

    Build it with :meth:`from_control`, :meth:`from_coefficients` or
    :meth:`from_state_space` (the constructor takes the state-space matrices).

    Attributes
    ----------
    A, B, C, D : np.ndarray
        K as x' = A x + B w, f = C x + D w (w [m], f [N]); n x n, n x m, m x n, m x m.
    radius : np.ndarray
        Radius of each track r_i [m] (m,).
    Fn0 : np.ndarray
        Static normal force per track [N] (m,).
    kappa_pin : np.ndarray or None
        The wear coefficient per track [m/N] (key ``kappa``); None: each track's wear law.
    wear_law : str or tuple of str
        "veen" or "sueoka", one for all tracks or one per track (used when kappa is not given).
    nu, n, alpha, gamma : float or per track
        Wear-law parameters [m/N], [-], toe and camber [deg] (sections 4 and 12).
    uniform_wear, a_s, a_c : float or per track, optional
        Sueoka's parameters (tread life [mm per 1000 km], or a_s, a_c [per rad]).
    mf : MagicFormula
        Lateral force characteristic of Veen's law.
    patch_length : np.ndarray
        Contact patch length 2a_i per track [m] (m,) (0: point contact).
    patch_pressure : str
        "uniform" or "parabolic", one for all tracks.
    name : str
        Label of the parameter set.
    """

    A: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    B: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    C: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    D: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    radius: object = 0.3
    Fn0: object = 4000.0
    kappa_pin: object = None
    wear_law: object = "veen"
    nu: object = 1.09e-13
    n: object = 1.0
    alpha: object = -1.0
    gamma: object = 0.0
    uniform_wear: object = None
    a_s: object = None
    a_c: object = None
    mf: MagicFormula = field(default_factory=MagicFormula)
    patch_length: object = 0.0
    patch_pressure: str = "uniform"
    name: str = "multi-track"
    kind = "multi-track"
    entered_as_K = True
    _TRACK_FIELDS = ("radius", "Fn0", "kappa_pin", "wear_law", "nu", "n", "alpha", "gamma",
                     "uniform_wear", "a_s", "a_c", "patch_length")

    def __post_init__(self):
        D = _matrix("D", self.D)
        m = D.shape[0]
        if D.shape != (m, m) or m == 0:
            raise ParameterError(f"K's matrix D = K(inf) must be square, m x m (m tracks: heights in, "
                                 f"forces out), got {' x '.join(str(x) for x in D.shape)}")
        if m == 1:
            raise ParameterError("K is 1 x 1: one wear track is the vehicle model (model = 'vehicle', "
                                 f"VehicleModel; {theory_page('general-loop')}), not a multi-track one")
        a = real_array(self.A, "K's matrix A")
        n = a.shape[0] if a.ndim == 2 else (1 if a.size == 1 else 0 if a.size == 0 else -1)
        A = _matrix("A", self.A, n, n, " (square: one row and column per state)") if n >= 0 else \
            _matrix("A", self.A, a.size, a.size, " (square)")
        B = _matrix("B", self.B, n, m, f" ({n} states x {m} tracks)")
        C = _matrix("C", self.C, m, n, f" ({m} tracks x {n} states)")
        A, B, C, D = _minimal(A, B, C, D)
        for name, v in (("A", A), ("B", B), ("C", C), ("D", D)):
            v.setflags(write=False)
            object.__setattr__(self, name, v)
        object.__setattr__(self, "radius", _per_track("radius", self.radius, m))
        object.__setattr__(self, "Fn0", _per_track(
            "Fn0", self.Fn0, m, lambda k, x: _spec("Fn0", x, k)))
        laws = _wear_laws_of(self.wear_law, m)
        if self.kappa_pin is not None:
            check_pin_and_law(laws, True)
            object.__setattr__(self, "kappa_pin", _pinned_kappa(self.kappa_pin, m))
        object.__setattr__(self, "wear_law", laws if len(set(laws)) > 1 else laws[0])
        for name in ("nu", "n", "alpha", "gamma"):
            object.__setattr__(self, name, _per_track(name, getattr(self, name), m,
                                                      lambda k, x, nm=name: float(validate_value(nm, x))))
        for name in ("uniform_wear", "a_s", "a_c"):
            object.__setattr__(self, name, _per_track_optional(name, getattr(self, name), m))
        object.__setattr__(self, "patch_length", _per_track(
            "patch_length", self.patch_length, m,
            lambda k, x: float(validate_value("patch_length", x))))
        if not isinstance(self.mf, MF_CLASSES):
            raise ParameterError("mf must be a MagicFormula, MagicFormula52 or MagicFormula6")
        for k, v in self.mf.coefficients().items():     # as the one-track models check theirs
            validate_value(k, v)
        if self.kappa_pin is None:
            mixed = len(set(laws)) > 1         # Sueoka's keys given for all: Veen's tracks ignore them
            for i, law in enumerate(laws):
                pick = lambda a: None if a is None or (mixed and law == "veen") else float(a[i])
                check_wear_law(law, pick(self.uniform_wear), pick(self.a_s), pick(self.a_c))
        self._check_tracks()
        self._check_mechanics()

    def _mechanics(self):
        return self.A, self.B, self.C, self.D

    @property
    def radii(self) -> np.ndarray:
        """Track radii r_i [m] (m,)."""
        return self.radius

    @property
    def wear_laws(self) -> tuple:
        """The wear law of each track ("veen" or "sueoka")."""
        return _wear_laws_of(self.wear_law, self.m)

    def _combined_law_kappas(self) -> tuple:
        return self._law_kappas()

    def _law_kappas(self) -> tuple:
        """Each track's (kappa_veen, kappa_s) [m/N] (:theory:`wear-laws`): the combined
        law has both, Veen's law only the first, Sueoka's only the second."""
        kv, ks = np.zeros(self.m), np.zeros(self.m)
        for i, law in enumerate(self.wear_laws):
            if law in SUEOKA_LAWS:
                pick = lambda a: None if a is None else float(a[i])
                ks[i] = sueoka_kappa(self.n[i], self.nu[i], self.Fn0[i], self.radius[i], self.alpha[i],
                                     self.gamma[i], pick(self.uniform_wear), pick(self.a_s), pick(self.a_c))
            if law in ("veen", "combined"):
                kv[i] = wear_coefficient(self.nu[i], 1.0, self.Fn0[i], self.n[i], self.mf,
                                         self.alpha[i], self.gamma[i])
        return kv, ks

    def _kappa(self):
        if self.kappa_pin is not None:
            return self.kappa_pin
        kv, ks = self._law_kappas()
        return kv + ks

    @property
    def uniform_wear_per_rev(self) -> np.ndarray:
        """Uniform wear U0_i per revolution of track i [m] (0 for Veen's law): kappa_s = n*U0/Fn0."""
        if self.kappa_pin is not None:
            return np.array([self.kappa[i] * self.Fn0[i] / self.n[i] if law == "sueoka" else 0.0
                             for i, law in enumerate(self.wear_laws)])
        return self._law_kappas()[1] * self.Fn0 / self.n

    # ------------------------------------------------------------ construction
    @classmethod
    def from_state_space(cls, A: ArrayLike, B: ArrayLike, C: ArrayLike, D: ArrayLike,
                         **parameters) -> MultiTrackModel:
        """Several tracks from K as x' = A x + B w, f = C x + D w.

        Parameters
        ----------
        A, B, C, D : array_like
            n x n, n x m, m x n, m x m; w (m,) contact heights [m], f (m,) forces [N].
        **parameters
            radius (or radii) [m] (required: one or one per track), kappa [m/N] or the wear-law
            parameters (Fn0 [N], nu [m/N], n, alpha, gamma [deg], wear_law, ...),
            patch_length [m], patch_pressure, mf, name.

        Returns
        -------
        MultiTrackModel

        Raises
        ------
        ParameterError
            Non-square or unstable K, m = 1, parameters of the wrong length or range.
        """
        if "radii" in parameters:                   # the interface's name for the same list
            if "radius" in parameters:
                raise ParameterError("give the track radii as 'radius' or 'radii', not both")
            parameters["radius"] = parameters.pop("radii")
        from .parameters import check_keywords
        check_keywords(parameters, [f.name for f in fields(cls) if f.name not in ("A", "B", "C", "D",
                                                                              "kappa_pin")] + ["kappa"],
                       "the multi-track model (MultiTrackModel)", {"r": "radius", "kappa_pin": "kappa"})
        if "radius" not in parameters:
            raise ParameterError("a multi-track model needs its track radii 'radius' [m]")
        if "kappa" in parameters:
            parameters["kappa_pin"] = parameters.pop("kappa")
        return cls(A=A, B=B, C=C, D=D, **parameters)

    @classmethod
    def from_coefficients(cls, num, den, **parameters) -> MultiTrackModel:
        """Several tracks from per-entry numerator and denominator lists ``num[i][j]``.

        Parameters
        ----------
        num, den : list of lists of array_like
            m x m lists of coefficient lists of K_ij(lambda), descending powers of
            lambda [rad/s] (python-control's order), K in N/m.
        **parameters
            As :meth:`from_state_space`.

        Returns
        -------
        MultiTrackModel

        Raises
        ------
        ParameterError
            Non-square lists, an improper entry, or as :meth:`from_state_space`.
        """
        try:
            m = len(num)
            rows_ok = all(len(row) == m for row in num) and len(den) == m and all(len(r) == m for r in den)
        except TypeError:
            raise ParameterError("K's num and den must be lists of lists [i][j] of coefficient "
                                 "lists") from None
        if not rows_ok:
            raise ParameterError("K must be square: num and den must be m x m lists [i][j] "
                                 f"(got {len(num)} rows of lengths {[len(r) for r in num]})")
        A, B, C, D = _realise_entries(num, den, m)
        return cls.from_state_space(A, B, C, D, **parameters)

    @classmethod
    def from_control(cls, system, **parameters) -> MultiTrackModel:
        """Several tracks from a python-control MIMO ``TransferFunction`` or ``StateSpace``.

        Parameters
        ----------
        system : control.TransferFunction or control.StateSpace
            Continuous time, m inputs (heights w [m]) and m outputs (forces f [N]).
        **parameters
            As :meth:`from_state_space`.

        Returns
        -------
        MultiTrackModel

        Raises
        ------
        ParameterError
            Discrete time, non-square, or as :meth:`from_state_space`.
        """
        import control

        dt = getattr(system, "dt", 0)
        if dt not in (0, None):
            raise ParameterError(f"K must be continuous-time, got a discrete-time system (dt = {dt})")
        if system.ninputs != system.noutputs:
            raise ParameterError(f"K must be square (m height inputs, m force outputs), got "
                                 f"{system.ninputs} inputs and {system.noutputs} outputs")
        if isinstance(system, control.StateSpace):
            return cls.from_state_space(system.A, system.B, system.C, system.D, **parameters)
        if isinstance(system, control.TransferFunction):
            return cls.from_coefficients(system.num, system.den, **parameters)
        raise ParameterError(f"K must be a control.TransferFunction or StateSpace, got "
                             f"{type(system).__name__}")


# ---------------------------------------------------------------- two-rib tyre
@dataclass(frozen=True, eq=False)
class TwoRibTyreModel(TracksModel):
    """The thesis tyre with a roll degree of freedom and two ribs (:theory:`tracks`).

    Ribs at lateral offsets +b (track 1) and -b (track 2), each on cr/2:
    f_i = (cr/2)*(w_i - z - sigma_i*b*theta), sigma = (+1, -1);
    mb*z'' + kb*z' + cb*z = f_1 + f_2;  Ix*theta'' + kth*theta' + cth*theta = b*(f_1 - f_2);
    kappa_i = 2*kappa*(1 + sigma_i*rib_split), kappa the thesis tyre's (eq. 3.22 / cr).
    The tyre fields are those of :class:`~stability.models.TyreModel` (Table 3.1).

    Attributes
    ----------
    mb, cb, cr, kb, nu, n, r, Fl0, alpha, gamma, g, mf, Cwear, wear_law, uniform_wear, a_s, a_c
        As :class:`~stability.models.TyreModel` (kg, N/m, Ns/m, m/N, -, m, N, deg, m/s^2).
    kappa_pin : float or None
        Pinned tyre wear coefficient kappa [m/N] (key ``kappa``); the ribs get 2*kappa*(1 +- eps).
    Ix : float
        Roll inertia of the belt ring [kg m^2] (assumption: mb*r^2/2).
    b : float
        Lateral offset of each rib from the centre [m] (assumption 0.07).
    cth : float
        Roll stiffness [Nm/rad] (assumption 2.4e4: roll frequency about 55.4 Hz).
    kth : float
        Roll damping [Nms/rad] (assumption 1.0: about 0.7 % damping).
    rib_split : float
        Asymmetry eps of the ribs' wear coefficients, |eps| < 1 [-] (default 0).
    patch_length : float or per rib
        Contact patch length 2a per rib [m].
    patch_pressure : str
        "uniform" or "parabolic".
    name : str
        Label.
    """

    mb: float = 4.6
    cb: float = 0.941e6
    cr: float = 0.299e6
    kb: float = 147.0
    nu: float = 1.09e-13
    n: float = 1.0
    r: float = 0.300
    Fl0: float = 3955.0
    alpha: float = -1.0
    gamma: float = 0.0
    g: float = 9.81
    mf: MagicFormula = field(default_factory=MagicFormula)
    Cwear: float | None = None
    wear_law: str = "veen"
    uniform_wear: float | None = None
    a_s: float | None = None
    a_c: float | None = None
    kappa_pin: float | None = None
    Ix: float = 0.21
    b: float = 0.07
    cth: float = 2.4e4
    kth: float = 1.0
    rib_split: float = 0.0
    patch_length: object = 0.0
    patch_pressure: str = "uniform"
    name: str = "two-rib-tyre"
    kind = "two-rib-tyre"
    track_names = ("rib 1 (+b)", "rib 2 (-b)")
    _TRACK_FIELDS = ("patch_length",)

    def __post_init__(self):
        _ = self.tyre                                  # validates the tyre's fields
        for name in ("Ix", "b", "cth", "kth"):
            object.__setattr__(self, name, _spec(name, getattr(self, name)))
        eps = self.rib_split
        if isinstance(eps, (int, float, np.integer, np.floating)) and not isinstance(eps, bool) \
                and not abs(float(eps)) < 1:                  # nan and inf too
            raise ParameterError(f"parameter 'rib_split' = {float(eps):g} is outside the allowed range "
                                 "|rib_split| < 1 (kappa_i = 2*kappa*(1 +- rib_split) must stay > 0)",
                                 name="rib_split")
        eps = _number("rib_split", eps, -math.inf)            # a number at all
        object.__setattr__(self, "rib_split", eps)
        object.__setattr__(self, "patch_length", _per_track(
            "patch_length", self.patch_length, 2, lambda k, x: float(validate_value("patch_length", x))))
        self._check_tracks()

    @cached_property
    def tyre(self) -> TyreModel:
        """The one-track thesis tyre with the same parameters (its K is K11 + K12, doubled)."""
        return TyreModel(mb=self.mb, cb=self.cb, cr=self.cr, kb=self.kb, nu=self.nu, n=self.n, r=self.r,
                         Fl0=self.Fl0, alpha=self.alpha, gamma=self.gamma, g=self.g, mf=self.mf,
                         Cwear=self.Cwear, wear_law=self.wear_law, uniform_wear=self.uniform_wear,
                         a_s=self.a_s, a_c=self.a_c, kappa_pin=self.kappa_pin, name=self.name)

    def _mechanics(self):
        b = self.b
        M = np.diag([self.mb, self.Ix])
        Cd = np.diag([self.kb, self.kth])
        Ks = np.diag([self.cb, self.cth])
        G = np.array([[1.0, b], [1.0, -b]])
        return _contact_state_space(M, Cd, Ks, G, self.cr / 2.0)

    @property
    def radii(self) -> np.ndarray:
        """Rib radii [m]: both the tyre's r."""
        return np.full(2, float(self.r))

    @property
    def Fn0(self) -> np.ndarray:
        """Static force per rib [N]: half the tyre's Fn0 = Fl0 + mb*g (eq. 3.4)."""
        return np.full(2, float(self.tyre.Fn0) / 2.0)

    @property
    def sigma(self) -> np.ndarray:
        """Side of each rib, (+1, -1)."""
        return np.array([1.0, -1.0])

    def _kappa(self):
        return 2.0 * float(self.tyre.kappa) * (1.0 + self.sigma * self.rib_split)

    def _combined_law_kappas(self) -> tuple:
        """Each rib's (kappa_veen, kappa_s): the tyre's, per rib 2*(1 + sigma_i*rib_split) of it."""
        kv, ks = (float(x) for x in law_kappas(self.tyre))
        side = 2.0 * (1.0 + self.sigma * self.rib_split)
        return kv * side, ks * side

    #: Mechanical parameters the report's study varies (x0.8, x1.2), beside ``rib_split``.
    study_parameters = ("mb", "cb", "cr", "kb", "Ix", "cth", "b")

    @property
    def wear_laws(self) -> tuple:
        """The wear law of each rib (the tyre's)."""
        return (self.wear_law,) * 2

    @property
    def uniform_wear_per_rev(self) -> np.ndarray:
        """Uniform wear per revolution of each rib [m] (0 for Veen's law; Sueoka: kappa_i*Fn0_i/n)."""
        if self.wear_law == "veen":
            return np.zeros(2)
        ks = float(law_kappas(self.tyre)[1])             # the tyre's Sueoka term, split as kappa is
        return 2.0 * ks * (1.0 + self.sigma * self.rib_split) * self.Fn0 / self.n

    @property
    def initiation_height(self) -> float:
        """The thesis tyre's initiation height [m] (1 mm: its ribs are that tyre's)."""
        return self.tyre.initiation_height

    @property
    def roll_frequency(self) -> float:
        """Undamped roll frequency sqrt((cth + cr*b^2)/Ix)/(2*pi) [Hz]."""
        return math.sqrt((self.cth + self.cr * self.b ** 2) / self.Ix) / (2 * math.pi)


# ---------------------------------------------------------------- railway wheelset
_DEFAULT_SHAPES = ((1.0, 1.0), (1.0, -1.0), (1.0, 1.0), (1.0, -1.0))


@dataclass(frozen=True, eq=False)
class WheelsetModel(TracksModel):
    """A modal railway wheelset on two rails, Hertz contact, Archard wear (:theory:`tracks`).

    f_i = kH*(w_i - sum_n phi_n,i*q_n + z_r,i);  m_n*(q_n'' + 2*zeta_n*w_n*q_n' + w_n^2*q_n) = phi_n . f;
    m_r*z_r,i'' = -f_i - k_p*(z_r,i - z_s,i) - c_p*(z_r,i' - z_s,i');
    m_s*z_s,i'' = k_p*(z_r,i - z_s,i) + c_p*(z_r,i' - z_s,i') - k_b*z_s,i - c_b*z_s,i'.
    Wear: Archard's law = Sueoka's with n = 1, kappa = U0/Fn0, U0 = h*1e-3*(2*pi*r)/1e6.
    Defaults are section 14's (a high-speed wheelset; assumptions).

    Attributes
    ----------
    r : float
        Wheel radius of track 1 (left wheel) [m].
    dr : float
        r_2 - r_1 [m] (0: equal radii; a worn wheel differs by a millimetre).
    Fn0 : float or per wheel
        Static wheel load [N].
    kH : float
        Linearised Hertz stiffness [N/m].
    m_r, k_p, c_p : float
        Rail mass [kg], pad stiffness [N/m] and damping [Ns/m].
    m_s, k_b, c_b : float
        Sleeper mass [kg], ballast stiffness [N/m] and damping [Ns/m].
    uniform_wear : float
        Tread wear rate h [mm per 1000 km].
    kappa_pin : float or per wheel, optional
        Pinned wear coefficient [m/N] (key ``kappa``).
    mode_shape : tuple of (float, float)
        Each mode's shape at the two contacts (left, right) [-].
    mode_mass : tuple of float
        Modal masses m_n [kg].
    mode_f : tuple of float
        Undamped modal frequencies f_n [Hz].
    mode_zeta : tuple of float
        Modal damping ratios zeta_n [-].
    patch_length : float or per wheel
        Contact patch length 2a [m] (0: point contact).
    patch_pressure : str
        "uniform" or "parabolic".
    name : str
        Label.
    track : str
        "lumped" (section 14's rail mass on a pad, the default) or "beam" (the continuous
        rail of :mod:`stability.rail`, fitted over [fit_fmin, fit_fmax]).
    axles : int
        Number of axles N on the rails (2N tracks: axle 1 left, axle 1 right, axle 2 left, ...);
        each its own copy of the modes; the beam couples the axles on one rail.
    wheelbase : float
        Distance between neighbouring axles [m].
    EI, m_rail, k_pad, c_pad, m_sleeper, k_ballast, c_ballast : float
        The continuous rail per metre of track (``track = "beam"``): EI [N m^2], m' [kg/m],
        k_p' [N/m^2], c_p' [N s/m^2], m_s' [kg/m], k_b' [N/m^2], c_b' [N s/m^2].
    fit_fmin, fit_fmax : float
        The continuous rail's fit band [Hz] (default 1-2000 Hz: order 40 at 400 km/h is 1540 Hz).
    fit_tol : float
        Relative RMS tolerance of the continuous rail's fit [-] (default 1e-3: the rail is
        exact, not noisy, so a tighter fit than the data default costs little).
    """

    r: float = 0.46
    dr: float = 0.0
    Fn0: object = 70e3
    kH: float = 1.4e9
    m_r: float = 150.0
    k_p: float = 1.5e8
    c_p: float = 5e4
    m_s: float = 160.0
    k_b: float = 1e8
    c_b: float = 8e4
    uniform_wear: float = 0.01
    kappa_pin: object = None
    mode_shape: tuple = _DEFAULT_SHAPES
    mode_mass: tuple = (1800.0, 1780.0, 520.0, 610.0)
    mode_f: tuple = (6.0, 8.0, 82.0, 155.0)
    mode_zeta: tuple = (0.2, 0.2, 0.01, 0.01)
    patch_length: object = 0.0
    patch_pressure: str = "uniform"
    name: str = "railway-wheelset"
    track: str = "lumped"
    axles: int = 1
    wheelbase: float = 2.5
    EI: float = BEAM_DEFAULTS["EI"]
    m_rail: float = BEAM_DEFAULTS["m_rail"]
    k_pad: float = BEAM_DEFAULTS["k_pad"]
    c_pad: float = BEAM_DEFAULTS["c_pad"]
    m_sleeper: float = BEAM_DEFAULTS["m_sleeper"]
    k_ballast: float = BEAM_DEFAULTS["k_ballast"]
    c_ballast: float = BEAM_DEFAULTS["c_ballast"]
    fit_fmin: float = FIT_FMIN
    fit_fmax: float = FIT_FMAX
    fit_tol: float = BEAM_FIT_RTOL
    kind = "railway-wheelset"
    _TRACK_FIELDS = ("Fn0", "kappa_pin", "patch_length")
    _MODE_FIELDS = ("mode_shape", "mode_mass", "mode_f", "mode_zeta")

    @property
    def track_names(self) -> tuple:
        """Each track's name: the wheel, and its axle when there are several."""
        if self.axles == 1:
            return ("left wheel (1)", "right wheel (2)")
        return tuple(f"axle {i // 2 + 1} {'left' if i % 2 == 0 else 'right'} ({i + 1})"
                     for i in range(2 * self.axles))

    def _check_rail(self):
        if self.track not in TRACKS:
            raise ParameterError(f"track = {self.track!r} is not allowed; use "
                                 + " or ".join(repr(t) for t in TRACKS), name="track")
        ax = self.axles
        if isinstance(ax, (bool, str)) or not isinstance(ax, (int, float, np.integer, np.floating)) \
                or ax != int(ax) or not 1 <= ax <= AXLES_MAX:
            raise ParameterError(f"parameter 'axles' = {ax!r} must be a whole number from 1 to {AXLES_MAX}",
                                 name="axles")
        object.__setattr__(self, "axles", int(ax))
        for name in BEAM_KEYS + ("wheelbase", "fit_fmin", "fit_fmax", "fit_tol"):
            object.__setattr__(self, name, float(validate_value(name, getattr(self, name))))
        if not self.fit_fmin < self.fit_fmax:
            raise ParameterError(f"fit_fmin = {self.fit_fmin:g} Hz must be below fit_fmax = "
                                 f"{self.fit_fmax:g} Hz", name="fit_fmin")
        m = 2 * self.axles
        for name in ("Fn0", "kappa_pin", "patch_length"):      # one common value follows a change of axles
            v = getattr(self, name)
            if v is not None and np.ndim(v) == 1 and len(v) != m and len(set(np.ravel(v).tolist())) == 1:
                object.__setattr__(self, name, float(np.ravel(v)[0]))

    def __post_init__(self):
        self._check_rail()
        m = 2 * self.axles
        object.__setattr__(self, "r", _spec("r", self.r))
        object.__setattr__(self, "dr", _number("dr", self.dr, -self.r + 0.01, 5.0 - self.r, True, "m"))
        for name in ("kH", "m_r", "k_p", "c_p", "m_s", "k_b", "c_b", "uniform_wear"):
            object.__setattr__(self, name, _spec(name, getattr(self, name)))
        object.__setattr__(self, "Fn0", _per_track("Fn0", self.Fn0, m, lambda k, x: _spec("Fn0", x, k)))
        if self.kappa_pin is not None:
            object.__setattr__(self, "kappa_pin", _pinned_kappa(self.kappa_pin, m))
        self._check_modes()
        object.__setattr__(self, "patch_length", _per_track(
            "patch_length", self.patch_length, m, lambda k, x: float(validate_value("patch_length", x))))
        self._check_tracks()

    def _check_modes(self):
        lists = {k: tuple(getattr(self, k)) if np.ndim(getattr(self, k)) else (getattr(self, k),)
                 for k in ("mode_mass", "mode_f", "mode_zeta")}
        shapes = getattr(self, "mode_shape")
        try:
            shapes = tuple(tuple(float(x) for x in s) for s in shapes)
        except (TypeError, ValueError):
            raise ParameterError("mode_shape must be a list of shapes, each (left, right) numbers") from None
        nmodes = max(len(v) for v in lists.values())
        if nmodes == 0 or len(shapes) == 0:
            raise ParameterError("the wheelset needs at least one mode: give mode_shape (left, right), "
                                 "mode_mass, mode_f and mode_zeta, one entry per mode")
        if len(shapes) < nmodes:
            raise ParameterError(f"wheelset mode {len(shapes) + 1} has no shape: give mode_shape "
                                 f"(left, right) for each of the {nmodes} modes")
        for k, v in lists.items():
            if len(v) != len(shapes):
                raise ParameterError(f"{k} has {len(v)} values for {len(shapes)} mode shapes; give "
                                     "one per mode")
        for i, s in enumerate(shapes):
            if len(s) != 2 or not all(math.isfinite(x) for x in s) or s == (0.0, 0.0):
                raise ParameterError(f"mode_shape_{i + 1} = {s} must be two finite numbers (left, "
                                     "right), not both zero")
        object.__setattr__(self, "mode_shape", shapes)
        object.__setattr__(self, "mode_mass", tuple(
            _spec("mode_mass", x, f"mode_mass_{i + 1}") for i, x in enumerate(lists["mode_mass"])))
        object.__setattr__(self, "mode_f", tuple(
            _spec("mode_f", x, f"mode_f_{i + 1}") for i, x in enumerate(lists["mode_f"])))
        object.__setattr__(self, "mode_zeta", tuple(
            _spec("mode_zeta", x, f"mode_zeta_{i + 1}") for i, x in enumerate(lists["mode_zeta"])))

    def _mechanics(self):
        if self.track == "beam":                           # K = (I/kH + R_wheelset + R_rail)^-1
            parts = [b.state_space() for b in self.bodies]
            return couple(sum_state_space(parts), np.full(self.m_tracks, self.kH))
        return block_state_space(self._lumped_axle(), self.axles)

    @property
    def m_tracks(self) -> int:
        """Number of tracks 2*axles [-] (known before K is built)."""
        return 2 * self.axles

    @cached_property
    def modal_table(self) -> ModalTable:
        """One wheelset's modes at its two contacts as an FE modal table (:mod:`stability.frf`)."""
        return ModalTable(self.mode_f, self.mode_zeta, self.mode_mass, np.array(self.mode_shape))

    @cached_property
    def rail(self) -> BeamRail:
        """The continuous rail's parameters (``track = "beam"``)."""
        return BeamRail(**{k: getattr(self, k) for k in BEAM_KEYS})

    @cached_property
    def bodies(self) -> tuple:
        """The receptance bodies of ``track = "beam"``: the wheelsets' modes and the fitted rail
        (:mod:`stability.coupling`); () for the lumped rail (exact, no fit)."""
        if self.track != "beam":
            return ()
        fit = self.rail.fit(self.axles, self.wheelbase, self.fit_fmin, self.fit_fmax, self.fit_tol)
        return (Body("wheelset", self.modal_table, copies=self.axles, kind="modes"),
                Body("rail", fit, kind="beam"))

    @property
    def fit_reports(self) -> tuple:
        """The continuous rail's :class:`~stability.fit.FitReport` (empty for the lumped rail)."""
        return tuple(b.report for b in self.bodies if b.report is not None)

    @property
    def study_parameters(self) -> tuple:
        """Mechanical parameters the report's study varies (x0.8, x1.2): the contact and the track."""
        if self.track == "beam":
            return ("kH", "EI", "m_rail", "k_pad", "c_pad", "k_ballast")
        return ("kH", "m_r", "k_p", "c_p", "m_s", "k_b")

    def _lumped_axle(self):
        Phi = np.array(self.mode_shape).T                  # (2, N): Phi[i, n] = phi_n,i
        N = Phi.shape[1]
        mn = np.array(self.mode_mass)
        wn = 2 * math.pi * np.array(self.mode_f)
        zn = np.array(self.mode_zeta)
        # dofs: q_1..q_N, z_r1, z_r2, z_s1, z_s2
        nd = N + 4
        M = np.diag(np.concatenate([mn, [self.m_r] * 2, [self.m_s] * 2]))
        Ks = np.zeros((nd, nd))
        Cd = np.zeros((nd, nd))
        Ks[:N, :N] = np.diag(mn * wn ** 2)
        Cd[:N, :N] = np.diag(2 * zn * wn * mn)
        for i in range(2):
            r_, s_ = N + i, N + 2 + i
            for mat, kp, kb in ((Ks, self.k_p, self.k_b), (Cd, self.c_p, self.c_b)):
                mat[r_, r_] += kp
                mat[r_, s_] -= kp
                mat[s_, r_] -= kp
                mat[s_, s_] += kp + kb
        G = np.zeros((2, nd))
        G[:, :N] = Phi
        G[0, N] = G[1, N + 1] = -1.0
        return _contact_state_space(M, Cd, Ks, G, self.kH)

    @property
    def radii(self) -> np.ndarray:
        """Wheel radii (r, r + dr) [m], repeated for each axle."""
        return np.tile([self.r, self.r + self.dr], self.axles)

    def _kappa(self):
        if self.kappa_pin is not None:
            return self.kappa_pin
        return sueoka_kappa(1.0, 0.0, self.Fn0, self.radii, 0.0, 0.0, uniform_wear=self.uniform_wear)

    @property
    def wear_laws(self) -> tuple:
        """Archard's law is Sueoka's global law with n = 1: "sueoka" on every wheel."""
        return ("sueoka",) * self.m_tracks

    @property
    def uniform_wear_per_rev(self) -> np.ndarray:
        """U0_i = kappa_i*Fn0_i per revolution of wheel i [m] (Archard, n = 1)."""
        return self.kappa * self.Fn0

    def receptances(self, lam: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Wheelset and rail receptances at the contacts [m/N] (:theory:`tracks`'s second form).

        R_wheelset = sum_n phi_n phi_n^T/(m_n*(lam^2 + 2*zeta_n*w_n*lam + w_n^2)) (upward
        displacement per upward force), one block per axle; R_rail = diag(1/(m_r*lam^2 +
        kp*(m_s*lam^2 + kb)/(m_s*lam^2 + kp + kb))), kp = k_p + c_p*lam, kb = k_b + c_b*lam
        (downward per downward force) for the lumped rail, the exact (unfitted) alpha(x_i - x_j)
        of :class:`stability.rail.BeamRail` for ``track = "beam"``, so K = (I/kH + R_wheelset +
        R_rail)^-1 (for the beam: before the fit).

        Parameters
        ----------
        lam : array_like, complex
            Physical Laplace values [rad/s].

        Returns
        -------
        R_wheelset, R_rail : np.ndarray, complex, shape ``lam.shape + (2, 2)``
        """
        lam = np.asarray(lam, dtype=complex)[..., None, None]
        Rw = 0
        for s, mn, f, z in zip(self.mode_shape, self.mode_mass, self.mode_f, self.mode_zeta):
            w = 2 * math.pi * f
            ph = np.array(s)
            Rw = Rw + np.outer(ph, ph) / (mn * (lam ** 2 + 2 * z * w * lam + w ** 2))
        m = self.m_tracks
        Rw = block_diagonal(Rw * np.ones((2, 2)), self.axles)
        if self.track == "beam":
            return Rw, self.rail.receptance(lam[..., 0, 0], self.axles, self.wheelbase)
        kp = self.k_p + self.c_p * lam
        kb = self.k_b + self.c_b * lam
        rr = 1.0 / (self.m_r * lam ** 2 + kp * (self.m_s * lam ** 2 + kb) / (self.m_s * lam ** 2 + kp + kb))
        return Rw, rr * np.eye(m)


# ---------------------------------------------------------------- builders
def two_rib_tyre(**overrides) -> TwoRibTyreModel:
    """The two-rib tyre of :theory:`tracks` (thesis tyre + roll, ribs at +-b).

    Parameters
    ----------
    **overrides
        Any field of :class:`TwoRibTyreModel` (``rib_split``, ``b``, ``Ix``, ``cth``,
        ``kth``, the tyre's Table 3.1 values; ``kappa`` pins the tyre's kappa [m/N]).

    Returns
    -------
    TwoRibTyreModel

    Raises
    ------
    ParameterError
        |rib_split| >= 1 or any value out of range.
    """
    name = overrides.pop("name", "two-rib-tyre")
    return TwoRibTyreModel().replace(**overrides, name=name) if overrides else TwoRibTyreModel()


def railway_wheelset(**overrides) -> WheelsetModel:
    """The railway wheelset of :theory:`tracks` (four modes on two rails, Hertz, Archard).

    Parameters
    ----------
    **overrides
        Any field of :class:`WheelsetModel` (``dr``, ``kH``, ``mode_f_3``, ``uniform_wear``, ...).

    Returns
    -------
    WheelsetModel

    Raises
    ------
    ParameterError
        A mode without a shape, or any value out of range.
    """
    name = overrides.pop("name", "railway-wheelset")
    return WheelsetModel().replace(**overrides, name=name) if overrides else WheelsetModel()


# ---------------------------------------------------------------- parameter files
_PROTOTYPES = {}


def _prototype(kind: str):
    if kind not in _PROTOTYPES:
        _PROTOTYPES[kind] = {"two-rib-tyre": TwoRibTyreModel, "railway-wheelset": WheelsetModel}[kind]()
    return _PROTOTYPES[kind]


_MULTI_TRACK_KEYS = ("radius", "kappa", "Fn0", "wear_law", "nu", "n", "alpha", "gamma", "uniform_wear",
                     "a_s", "a_c", "patch_length", "patch_pressure", "mf_variant") + MF_KEYS


def check_key(key: str, kind: str) -> None:
    """Raise ParameterError unless ``key`` may appear in a ``kind`` parameter set.

    Parameters
    ----------
    key : str
        Parameter name.
    kind : str
        One of :data:`TRACK_KINDS`.

    Raises
    ------
    ParameterError
        With a "did you mean" hint.
    """
    if kind == "multi-track":
        if key not in _MULTI_TRACK_KEYS:
            near = difflib.get_close_matches(key, _MULTI_TRACK_KEYS, n=1, cutoff=0.5)
            hint = f"; did you mean '{near[0]}'?" if near else ""
            raise ParameterError(f"unknown parameter '{key}' for the multi-track model{hint}")
        return
    _prototype(kind).check_parameter(key)


def model_from_values(kind: str, values: dict, name: str = "custom"):
    """Build a several-track model from a parameter set (:theory:`tracks`).

    Parameters
    ----------
    kind : str
        One of :data:`TRACK_KINDS`.
    values : dict
        Parameters by name; for ``multi-track`` K in ``values["_vehicle"]`` ({"num",
        "den"} as [i][j] lists, or {"A", "B", "C", "D"}) and the [tracks] keys merged in.
    name : str
        Name of the set.

    Returns
    -------
    TracksModel

    Raises
    ------
    ParameterError
        A bad key or value.
    """
    values = dict(values)
    if kind == "multi-track":
        form = values.pop("_vehicle", None)
        if form is None:
            raise ParameterError("a multi-track set needs a [vehicle] table (A, B, C, D or num, den)")
        mf_kw = {k: values.pop(k) for k in list(values) if k in MF_KEYS}
        if "mf_variant" in values:
            mf_kw["variant"] = values.pop("mf_variant")
        for key in values:
            check_key(key, kind)
        extra = dict(mf=MagicFormula(**mf_kw), name=name, **values)
        if "num" in form:
            return MultiTrackModel.from_coefficients(form["num"], form["den"], **extra)
        return MultiTrackModel.from_state_space(form["A"], form["B"], form["C"], form["D"], **extra)
    if kind not in ("two-rib-tyre", "railway-wheelset"):
        raise ParameterError(f"unknown several-track model {kind!r}; use one of {', '.join(TRACK_KINDS)}")
    mf_keys = {k: values.pop(k) for k in list(values) if k in MF_KEYS}
    model = _prototype(kind)
    if kind == "two-rib-tyre" and (mf_keys or "mf_variant" in values):
        kw = dict(mf_keys)
        if "mf_variant" in values:
            kw["variant"] = values.pop("mf_variant")
        values["mf"] = MagicFormula(**kw)
    elif mf_keys:
        raise ParameterError(f"'{next(iter(mf_keys))}' is not a parameter of the {kind} model")
    mf = values.pop("mf", None)
    if mf is not None:
        model = _dc_replace(model, mf=mf)
    return model.replace(**values, name=name)
