"""The input forms of a linear delay system and their characteristic function.

Every form is reduced to one :class:`DelayProblem`: the characteristic function

    f(s) = det( sum_i A_i(s) * e^(-tau_i * s) )

with polynomial matrices A_i(s) (n x n) and delays tau_i >= 0.  Three ways in:

* :meth:`DelayProblem.from_matrices` -- the matrices A_i(s), each entry a list of
  coefficients in **ascending** powers of s (as QPmR writes them and as the
  ``delay-roots`` JSON input does);
* :meth:`DelayProblem.from_state_space` -- x'(t) = A0 x(t) + sum_i A_i x(t - tau_i),
  f(s) = det(s I - A0 - sum_i A_i e^(-tau_i s)) (always retarded);
* :meth:`DelayProblem.from_quasipolynomial` -- QPmR's input: one row of ascending
  coefficients per delay, h(s) = sum_i (sum_k c_ik s^k) e^(-tau_i s).

Time is in whatever unit the delays are given in; s is in the reciprocal unit.
Equal delays are merged (their matrices added), so the stored delays are distinct
and sorted ascending.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..errors import ParameterError
from ..results import ResultMixin

__all__ = ["MAX_DIMENSION", "DelayProblem", "json_object"]

MAX_DIMENSION = 60      # n x n matrices beyond this are refused (the engine targets n <= ~20)
MAX_DEGREE = 200        # polynomial degree of one entry


def json_object(pairs) -> dict:
    """A JSON object of a problem file, refusing a key given twice (``object_pairs_hook``).

    JSON itself keeps the last of two equal keys silently (two ``delays``: one is ignored).

    Parameters
    ----------
    pairs : list of (str, object)
        The object's members in file order.

    Returns
    -------
    dict

    Raises
    ------
    ParameterError
        A key given twice.
    """
    seen = {}
    for key, value in pairs:
        if key in seen:
            raise ParameterError(f"the problem file gives the key '{key}' twice; give each key once")
        seen[key] = value
    return seen


def _as_coefficient_array(matrices, name: str) -> np.ndarray:
    """Nested lists A_i[r][c] = [c0, c1, ...] -> array (m, n, n, degree + 1), zero padded."""
    if not isinstance(matrices, (list, tuple)) or len(matrices) == 0:
        raise ParameterError(f"{name} must be a non-empty list of square matrices")
    n = None
    deg = 0
    for i, A in enumerate(matrices):
        if not isinstance(A, (list, tuple)) or len(A) == 0:
            raise ParameterError(f"{name}[{i}] must be a non-empty square matrix (list of rows)")
        if n is None:
            n = len(A)
        if len(A) != n:
            raise ParameterError(f"{name}[{i}] is {len(A)} x ..., but {name}[0] is {n} x {n}: "
                                 "all matrices must have the same size")
        for r, row in enumerate(A):
            if not isinstance(row, (list, tuple)) or len(row) != n:
                got = len(row) if isinstance(row, (list, tuple)) else type(row).__name__
                raise ParameterError(f"{name}[{i}] row {r} has {got} entries; the matrix must be "
                                     f"square, {n} x {n}")
            for c, entry in enumerate(row):
                if isinstance(entry, (int, float)) and not isinstance(entry, bool):
                    continue                       # a constant may be written without brackets
                if (not isinstance(entry, (list, tuple)) or len(entry) == 0
                        or len(entry) > MAX_DEGREE + 1):
                    raise ParameterError(f"{name}[{i}][{r}][{c}] must be a non-empty list of at "
                                         f"most {MAX_DEGREE + 1} coefficients (ascending powers of s)")
                deg = max(deg, len(entry) - 1)
    if n > MAX_DIMENSION:
        raise ParameterError(f"matrix size {n} is outside the allowed range 1..{MAX_DIMENSION}")
    out = np.zeros((len(matrices), n, n, deg + 1), dtype=complex)
    for i, A in enumerate(matrices):
        for r, row in enumerate(A):
            for c, entry in enumerate(row):
                vals = [entry] if isinstance(entry, (int, float)) else entry
                for k, v in enumerate(vals):
                    if isinstance(v, bool) or not isinstance(v, (int, float, complex, np.number)):
                        raise ParameterError(f"{name}[{i}][{r}][{c}][{k}] = {v!r} is not a number")
                    try:
                        out[i, r, c, k] = v
                    except OverflowError:          # an integer beyond the double range
                        raise ParameterError(f"{name}[{i}][{r}][{c}][{k}] is outside the double "
                                             "range (|x| < 1.8e308)") from None
    if not np.all(np.isfinite(out)):
        raise ParameterError(f"{name} has a non-finite coefficient (inf or nan); all must be finite")
    return out


def _as_delays(delays, m: int) -> np.ndarray:
    try:
        d = np.asarray(delays, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError("delays must be a list of numbers") from None
    except OverflowError:
        raise ParameterError("delays must be finite (a delay is beyond the double range)") from None
    if d.ndim != 1 or d.size == 0:
        raise ParameterError("delays must be a non-empty list of numbers")
    if d.size != m:
        raise ParameterError(f"{d.size} delays but {m} matrices: one delay per matrix")
    if not np.all(np.isfinite(d)):
        raise ParameterError("delays must be finite")
    if np.any(d < 0):
        raise ParameterError(f"delay {d[d < 0][0]:g} is outside the allowed range: tau >= 0")
    return d


@dataclass(frozen=True, eq=False)
class DelayProblem(ResultMixin):
    """f(s) = det(sum_i A_i(s) e^(-tau_i s)): the characteristic function of a delay system.

    Attributes
    ----------
    coefs : ndarray complex, shape (m, n, n, d + 1)
        coefs[i, r, c, k] is the coefficient of s^k in entry (r, c) of A_i(s).
    delays : ndarray float, shape (m,)
        Distinct delays tau_i >= 0, ascending [time unit].
    source : str
        Which input form built it ("matrices", "state-space", "quasi-polynomial").
    """

    coefs: np.ndarray
    delays: np.ndarray
    source: str = "matrices"

    def __post_init__(self):
        c = np.array(self.coefs, dtype=complex)
        d = np.array(self.delays, dtype=float)
        if c.ndim != 4 or c.shape[1] != c.shape[2] or c.shape[0] != d.size:
            raise ParameterError("coefs must have shape (delays, n, n, degree + 1)")
        # merge equal delays and sort; drop matrices that are identically zero
        order = np.argsort(d, kind="stable")
        d, c = d[order], c[order]
        keep_d, keep_c = [], []
        for tau, A in zip(d, c):
            if keep_d and tau == keep_d[-1]:
                keep_c[-1] = keep_c[-1] + A
            else:
                keep_d.append(tau)
                keep_c.append(A.copy())
        nz = [i for i, A in enumerate(keep_c) if np.any(A != 0)]
        if not nz:
            raise ParameterError("every matrix is zero: f(s) = 0 has no isolated roots")
        c = np.array([keep_c[i] for i in nz])
        d = np.array([keep_d[i] for i in nz])
        # trim trailing zero powers
        deg = c.shape[-1] - 1
        while deg > 0 and not np.any(c[..., deg]):
            deg -= 1
        c = np.ascontiguousarray(c[..., :deg + 1])
        c.setflags(write=False)
        d.setflags(write=False)
        object.__setattr__(self, "coefs", c)
        object.__setattr__(self, "delays", d)

    # ----- constructors -----------------------------------------------------------------
    @classmethod
    def from_matrices(cls, delays: Sequence[float], matrices: Sequence) -> DelayProblem:
        """Build from delays and matrices A_i(s) (entries: ascending coefficient lists).

        Parameters
        ----------
        delays : sequence of float
            tau_i >= 0 [time unit], one per matrix.
        matrices : list of n x n nested lists
            ``matrices[i][r][c]`` is the list of coefficients of entry (r, c) of A_i in
            ascending powers of s (a bare number is a constant).  Lists may differ in length.

        Returns
        -------
        DelayProblem

        Raises
        ------
        ParameterError
            Malformed or non-square matrices, matrices of different sizes, a delay count
            that differs from the matrix count, negative or non-finite delays,
            non-finite coefficients, size above :data:`MAX_DIMENSION` or degree above
            :data:`MAX_DEGREE`.
        """
        if isinstance(matrices, np.ndarray):
            matrices = matrices.tolist()
        coefs = _as_coefficient_array(matrices, "matrices")
        d = _as_delays(delays, coefs.shape[0])
        return cls(coefs, d, "matrices")

    @classmethod
    def from_state_space(cls, A0: ArrayLike, delayed: Sequence,
                         delays: Sequence[float]) -> DelayProblem:
        """x'(t) = A0 x(t) + sum_i A_i x(t - tau_i): f(s) = det(s I - A0 - sum_i A_i e^(-tau_i s)).

        Parameters
        ----------
        A0 : array_like (n, n)
            Undelayed state matrix [1/time unit].
        delayed : sequence of array_like (n, n)
            Delayed state matrices A_i [1/time unit].
        delays : sequence of float
            tau_i >= 0 [time unit], one per delayed matrix.

        Returns
        -------
        DelayProblem
            A retarded problem (the s I term has no delay).

        Raises
        ------
        ParameterError
            Non-square or mismatched matrices, non-finite entries, a delay count that
            differs from the matrix count, negative or non-finite delays.
        """
        A0 = np.atleast_2d(np.asarray(A0, dtype=complex))
        if A0.ndim != 2 or A0.shape[0] != A0.shape[1]:
            raise ParameterError(f"A0 must be square, got shape {A0.shape}")
        n = A0.shape[0]
        mats = []
        for i, Ai in enumerate(delayed):
            Ai = np.atleast_2d(np.asarray(Ai, dtype=complex))
            if Ai.shape != (n, n):
                raise ParameterError(f"delayed matrix {i} has shape {Ai.shape}; A0 is {n} x {n}")
            mats.append(Ai)
        d = _as_delays(delays, len(mats)) if mats else np.zeros(0)
        coefs = np.zeros((1 + len(mats), n, n, 2), dtype=complex)
        coefs[0, :, :, 0] = -A0
        coefs[0, :, :, 1] = np.eye(n)
        for i, Ai in enumerate(mats):
            coefs[1 + i, :, :, 0] = -Ai
        if not np.all(np.isfinite(coefs)):
            raise ParameterError("state matrices have a non-finite entry; all must be finite")
        return cls(coefs, np.concatenate([[0.0], d]), "state-space")

    @classmethod
    def from_quasipolynomial(cls, coefs: ArrayLike, delays: Sequence[float]) -> DelayProblem:
        """QPmR's form: h(s) = sum_i (sum_k coefs[i][k] s^k) e^(-delays[i] s).

        Parameters
        ----------
        coefs : array_like (m, d + 1)
            One row of ascending coefficients per delay (``qpmr.qpmr(coefs, delays)``).
        delays : sequence of float
            tau_i >= 0 [time unit].

        Returns
        -------
        DelayProblem
            A 1 x 1 problem.

        Raises
        ------
        ParameterError
            ``coefs`` not a non-empty finite matrix of numbers, or bad delays.
        """
        try:
            c = np.atleast_2d(np.asarray(coefs, dtype=complex))
        except (TypeError, ValueError):
            raise ParameterError("coefs must be a matrix of numbers (one row per delay)") from None
        if c.ndim != 2 or c.size == 0:
            raise ParameterError("coefs must be a matrix: one row of ascending coefficients per delay")
        if not np.all(np.isfinite(c)):
            raise ParameterError("coefs has a non-finite coefficient; all must be finite")
        d = _as_delays(delays, c.shape[0])
        return cls(c[:, None, None, :], d, "quasi-polynomial")

    @classmethod
    def from_json(cls, text: str) -> DelayProblem:
        """Build from the text of a ``delay-roots`` input file (:meth:`to_json`'s form).

        Parameters
        ----------
        text : str
            JSON text of an object with ``delays`` and ``matrices`` (:meth:`from_dict`).

        Returns
        -------
        DelayProblem

        Raises
        ------
        ParameterError
            Not valid JSON, or any error of :meth:`from_dict`.
        """
        import json
        try:
            data = json.loads(text, object_pairs_hook=json_object)
        except (TypeError, json.JSONDecodeError) as exc:
            raise ParameterError(f"the problem is not valid JSON text ({exc})") from None
        return cls.from_dict(data)

    @classmethod
    def from_dict(cls, data: dict) -> DelayProblem:
        """Build from the parsed ``delay-roots`` input: ``{"delays": [...], "matrices": [...]}``.

        Parameters
        ----------
        data : dict
            Parsed JSON; ``delays`` [time unit] and ``matrices`` as in :meth:`from_matrices`
            (other keys, e.g. ``region``, are ignored).

        Returns
        -------
        DelayProblem

        Raises
        ------
        ParameterError
            Not an object, a key missing, ``delays`` not a list of numbers, or any error
            of :meth:`from_matrices`.
        """
        if not isinstance(data, dict):
            raise ParameterError("the problem must be a JSON object with 'delays' and 'matrices'")
        for key in ("delays", "matrices"):
            if key not in data:
                raise ParameterError(f"the problem has no '{key}' key")
        delays = data["delays"]
        if not isinstance(delays, list) or not all(
                isinstance(x, (int, float)) and not isinstance(x, bool) for x in delays):
            raise ParameterError("'delays' must be a list of numbers")
        return cls.from_matrices(delays, data["matrices"])

    # ----- properties -------------------------------------------------------------------
    @property
    def n(self) -> int:
        """Matrix size (1 for a quasi-polynomial)."""
        return self.coefs.shape[1]

    @property
    def degree(self) -> int:
        """Highest power of s in any entry."""
        return self.coefs.shape[-1] - 1

    @property
    def is_real(self) -> bool:
        """True when every coefficient is real: the roots come in conjugate pairs."""
        return bool(np.all(self.coefs.imag == 0))

    @property
    def tau_max(self) -> float:
        """Largest delay [time unit]."""
        return float(self.delays.max())

    def degree_bound(self) -> int:
        """Upper bound of the s-degree of f: the smaller of the row and column degree sums.

        Returns
        -------
        int
        """
        nz = np.any(self.coefs != 0, axis=0)                # (n, n, d+1)
        deg = np.where(nz.any(-1), nz.shape[-1] - 1 - np.argmax(nz[..., ::-1], -1), -1)
        rows = int(np.sum(deg.max(axis=1)))
        cols = int(np.sum(deg.max(axis=0)))
        return max(0, min(rows, cols))

    def quasipolynomial(self) -> tuple[np.ndarray, np.ndarray] | None:
        """The problem in QPmR's form (n = 1 only).

        Returns
        -------
        tuple or None
            ``(rows (m, d + 1) ascending coefficients, delays (m,) [time unit])``; None
            for a matrix problem.
        """
        if self.n != 1:
            return None
        return self.coefs[:, 0, 0, :], self.delays

    def to_dict(self) -> dict:
        """The problem in the ``delay-roots`` input form (real parts only if all real).

        Returns
        -------
        dict
            ``{"delays": [...], "matrices": [...]}``; a complex coefficient is ``[re, im]``.
        """
        def num(z):
            """One coefficient as JSON: a float if real, else ``[re, im]``.

            Parameters
            ----------
            z : complex
                The coefficient.

            Returns
            -------
            float or list of float
            """
            return float(z.real) if z.imag == 0 else [float(z.real), float(z.imag)]
        mats = [[[[num(z) for z in self.coefs[i, r, c]] for c in range(self.n)]
                 for r in range(self.n)] for i in range(self.delays.size)]
        return {"delays": [float(t) for t in self.delays], "matrices": mats}

    def __repr__(self) -> str:
        return (f"DelayProblem(n={self.n}, delays={np.array2string(self.delays, precision=4)}, "
                f"degree={self.degree}, source={self.source!r})")


def check_region(region: Sequence[float]) -> tuple[float, float, float, float]:
    """Validate a rectangle of the s-plane and return it as floats.

    Parameters
    ----------
    region : sequence of 4 float
        ``(re_min, re_max, im_min, im_max)`` [1/time unit of the delays].

    Returns
    -------
    tuple of 4 float

    Raises
    ------
    ParameterError
        Not four finite numbers, or an empty or inverted rectangle.
    """
    try:
        r = tuple(float(x) for x in region)
    except (TypeError, ValueError, OverflowError):
        raise ParameterError("region must be four finite numbers: re_min re_max im_min im_max") from None
    if len(r) != 4:
        raise ParameterError(f"region must be four numbers (re_min, re_max, im_min, im_max), got {len(r)}")
    if not all(math.isfinite(x) for x in r):
        raise ParameterError("region edges must be finite")
    if not (r[0] < r[1]):
        raise ParameterError(f"region: re_min {r[0]:g} must be < re_max {r[1]:g} (empty or inverted)")
    if not (r[2] < r[3]):
        raise ParameterError(f"region: im_min {r[2]:g} must be < im_max {r[3]:g} (empty or inverted)")
    return r
