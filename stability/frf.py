"""The engineer's data at the contacts: FE modal tables and measured receptances (:theory:`receptance`).

Two file formats, both CSV with a header line; lines starting with ``#`` are comments.

* **FE modal table** ``frequency_hz,damping_ratio,modal_mass_kg,shape_1,...,shape_p``: one
  row per mode n, its undamped frequency f_n [Hz] (0: a rigid-body mode), modal damping
  ratio zeta_n [-], modal mass m_n [kg] and its shape phi_n at the p contacts [-].  The
  receptance is exact and rational:

      R(lambda) = sum_n phi_n phi_n^T / (m_n*(lambda^2 + 2*zeta_n*w_n*lambda + w_n^2)) + R0

  (w_n = 2*pi*f_n, R0 an optional residual compliance [m/N] for the modes left out).
* **Measured receptances** ``frequency_hz,re_11,im_11,re_12,im_12,...``: the p x p matrix
  row-major at each frequency, as receptance [m/N], mobility [m/(N s)] or accelerance
  [m/(N s^2)]; alpha = Y/(j*w) = A/(-w^2).

A table of p < m contacts is one axle's; :func:`block_diagonal` repeats it for each axle
(tracks ordered axle 1 left, axle 1 right, axle 2 left, ...).  Bad data is refused with a
:class:`~stability.errors.ParameterError` naming the file, the line and the column.
"""
from __future__ import annotations

import csv
import io
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from .errors import ParameterError

__all__ = ["ModalTable", "FRFData", "QUANTITIES", "read_modal_table", "read_frf", "write_modal_table",
           "write_frf", "block_diagonal", "to_receptance"]

#: What a measured FRF may hold, and the power of j*w that turns it into a receptance.
QUANTITIES = {"receptance": 0, "mobility": 1, "accelerance": 2}
MODAL_COLUMNS = ("frequency_hz", "damping_ratio", "modal_mass_kg")


# ---------------------------------------------------------------- CSV reading
def _rows(path: Path):
    """(line number, list of fields) of every non-comment, non-blank line."""
    try:
        text = path.read_bytes().decode("utf-8-sig")
    except OSError as exc:
        raise ParameterError(f"cannot read '{path}': {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise ParameterError(f"'{path}' is not UTF-8 text (byte {exc.start})") from None
    out = []
    for n, line in enumerate(text.splitlines(), start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        fields_ = next(csv.reader([line]))
        out.append((n, [f.strip() for f in fields_]))
    if not out:
        raise ParameterError(f"'{path}' has no header line and no data")
    return out


def _numbers(path, rows, header):
    """The data rows as a float array (rows x columns); refuses a wrong count, text, NaN."""
    ncol = len(header)
    data = np.empty((len(rows), ncol))
    for r, (line, row) in enumerate(rows):
        if len(row) != ncol:
            what = "missing" if len(row) < ncol else "extra"
            col = min(len(row), ncol) + 1
            name = header[col - 1] if col <= ncol else "(none)"
            raise ParameterError(f"'{path}', line {line}, column {col} ({name}): a column is {what} "
                                 f"({len(row)} values for the header's {ncol})")
        for c, text in enumerate(row):
            try:
                x = float(text)
            except ValueError:
                raise ParameterError(f"'{path}', line {line}, column {c + 1} ({header[c]}): "
                                     f"{text!r} is not a number") from None
            if not math.isfinite(x):
                raise ParameterError(f"'{path}', line {line}, column {c + 1} ({header[c]}): "
                                     f"{text} is not finite")
            data[r, c] = x
    if not len(rows):
        raise ParameterError(f"'{path}' has a header but no data rows")
    return data


def _check_header(path, line, header, expected):
    for c, (got, want) in enumerate(zip(header, expected)):
        if got != want:
            raise ParameterError(f"'{path}', line {line}, column {c + 1}: header '{got}', expected "
                                 f"'{want}' (columns {','.join(expected[:4])},...)")
    if len(header) != len(expected):
        c = min(len(header), len(expected)) + 1
        what = "missing" if len(header) < len(expected) else "extra"
        raise ParameterError(f"'{path}', line {line}, column {c}: a column is {what} (expected "
                             f"{len(expected)} columns: {','.join(expected)})")


def _increasing(path, rows, f, strict: bool):
    bad = np.flatnonzero(np.diff(f) <= 0) if strict else np.flatnonzero(np.diff(f) < 0)
    if bad.size:
        i = int(bad[0]) + 1
        raise ParameterError(f"'{path}', line {rows[i][0]}, column 1 (frequency_hz): {f[i]:g} Hz after "
                             f"{f[i - 1]:g} Hz: the frequencies must be "
                             f"{'increasing' if strict else 'non-decreasing'}")


# ---------------------------------------------------------------- the modal table
@dataclass(frozen=True, eq=False)
class ModalTable:
    """An FE modal table at p contacts: the body's exact receptance (:theory:`receptance`).

    Attributes
    ----------
    frequency_hz : np.ndarray
        Undamped modal frequencies f_n [Hz] (n,); 0 is a rigid-body mode.
    damping_ratio : np.ndarray
        Modal damping ratios zeta_n [-] (n,).
    modal_mass : np.ndarray
        Modal masses m_n [kg] (n,).
    shapes : np.ndarray
        Mode shapes at the contacts phi_n,i [-] (n, p).
    residual : np.ndarray
        Residual compliance R0 [m/N] (p, p), zero by default.
    source : str
        The file it came from ("" when built in Python).
    """

    frequency_hz: np.ndarray
    damping_ratio: np.ndarray
    modal_mass: np.ndarray
    shapes: np.ndarray
    residual: np.ndarray = None
    source: str = ""

    def __post_init__(self):
        where = f"modal table '{self.source}'" if self.source else "modal table"
        f = np.atleast_1d(np.asarray(self.frequency_hz, dtype=float))
        z = np.atleast_1d(np.asarray(self.damping_ratio, dtype=float))
        mm = np.atleast_1d(np.asarray(self.modal_mass, dtype=float))
        sh = np.asarray(self.shapes, dtype=float)
        if sh.ndim == 1:
            sh = sh[:, None] if f.size == sh.size else sh[None, :]
        if f.ndim != 1 or not (f.size == z.size == mm.size == sh.shape[0]) or f.size == 0:
            raise ParameterError(f"{where}: give one frequency, damping ratio, modal mass and shape per "
                                 f"mode (got {f.size}, {z.size}, {mm.size} and {sh.shape[0]})")
        for name, a, lo_ok in (("frequency_hz", f, True), ("damping_ratio", z, True),
                               ("modal_mass_kg", mm, False)):
            bad = ~np.isfinite(a) | ((a < 0) if lo_ok else (a <= 0))
            if bad.any():
                i = int(np.argmax(bad))
                rule = ">= 0" if lo_ok else "> 0"
                raise ParameterError(f"{where}: mode {i + 1}: {name} = {a[i]:g} must be finite and {rule}")
        if not np.all(np.isfinite(sh)):
            raise ParameterError(f"{where}: the mode shapes must be finite")
        p = sh.shape[1]
        R0 = np.zeros((p, p)) if self.residual is None else np.asarray(self.residual, dtype=float)
        if R0.ndim == 0:
            R0 = float(R0) * np.eye(p)
        if R0.shape != (p, p) or not np.all(np.isfinite(R0)):
            raise ParameterError(f"{where}: the residual compliance must be a number or a {p} x {p} "
                                 "matrix of finite numbers [m/N]")
        for name, v in (("frequency_hz", f), ("damping_ratio", z), ("modal_mass", mm), ("shapes", sh),
                        ("residual", R0)):
            v = np.array(v)
            v.setflags(write=False)
            object.__setattr__(self, name, v)

    @property
    def p(self) -> int:
        """Number of contacts [-]."""
        return int(self.shapes.shape[1])

    def receptance(self, lam: ArrayLike) -> np.ndarray:
        """R(lambda) [m/N], shape ``lam.shape + (p, p)``.

        Parameters
        ----------
        lam : array_like, complex
            Physical Laplace values [rad/s].

        Returns
        -------
        np.ndarray, complex
        """
        lam = np.asarray(lam, dtype=complex)[..., None]
        w = 2 * math.pi * self.frequency_hz
        g = 1.0 / (self.modal_mass * (lam ** 2 + 2 * self.damping_ratio * w * lam + w ** 2))
        return np.einsum("...n,ni,nj->...ij", g, self.shapes, self.shapes) + self.residual

    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The receptance as x' = A x + B f, y = C x + D f (exact; two states per mode).

        Returns
        -------
        A, B, C, D : np.ndarray
            (2n, 2n), (2n, p), (p, 2n), (p, p): force f [N] in, displacement y [m] out.
        """
        n, p = self.shapes.shape
        w = 2 * math.pi * self.frequency_hz
        A = np.zeros((2 * n, 2 * n))
        A[:n, n:] = np.eye(n)
        A[n:, :n] = -np.diag(w ** 2)
        A[n:, n:] = -np.diag(2 * self.damping_ratio * w)
        B = np.vstack([np.zeros((n, p)), self.shapes / self.modal_mass[:, None]])
        C = np.hstack([self.shapes.T, np.zeros((p, n))])
        return A, B, C, self.residual.copy()


def read_modal_table(path: str | os.PathLike, residual: ArrayLike | None = None) -> ModalTable:
    """Read an FE modal table CSV (``frequency_hz,damping_ratio,modal_mass_kg,shape_1,...``).

    Parameters
    ----------
    path : str or Path
        The file.
    residual : array_like, optional
        Residual compliance R0 [m/N]: a number (times the identity) or a p x p matrix.

    Returns
    -------
    ModalTable

    Raises
    ------
    ParameterError
        Naming the file, the line and the column: a header other than the format's, a column
        missing or extra, text or NaN, frequencies decreasing, a negative frequency, damping
        or modal mass (or a zero modal mass).
    """
    path = Path(path)
    rows = _rows(path)
    (hline, header), rows = rows[0], rows[1:]
    p = len(header) - 3
    if p < 1:
        raise ParameterError(f"'{path}', line {hline}: the header needs frequency_hz,damping_ratio,"
                             "modal_mass_kg and at least one shape column shape_1")
    _check_header(path, hline, header, MODAL_COLUMNS + tuple(f"shape_{i + 1}" for i in range(p)))
    data = _numbers(path, rows, header)
    for c, name, strict in ((0, "frequency_hz", False), (1, "damping_ratio", False),
                            (2, "modal_mass_kg", True)):
        bad = data[:, c] <= 0 if strict else data[:, c] < 0
        if bad.any():
            i = int(np.argmax(bad))
            raise ParameterError(f"'{path}', line {rows[i][0]}, column {c + 1} ({name}): {data[i, c]:g} "
                                 f"must be {'> 0' if strict else '>= 0'}")
    _increasing(path, rows, data[:, 0], strict=False)      # repeated modes are legal in FE
    return ModalTable(data[:, 0], data[:, 1], data[:, 2], data[:, 3:], residual=residual, source=str(path))


# ---------------------------------------------------------------- measured FRFs
def to_receptance(values: np.ndarray, frequency_hz: np.ndarray, quantity: str) -> np.ndarray:
    """Receptance [m/N] from a measured FRF: alpha = Y/(j*w) (mobility) = A/(-w^2) (accelerance).

    Parameters
    ----------
    values : np.ndarray, complex
        The FRF, first axis over frequency.
    frequency_hz : np.ndarray
        Frequencies [Hz] (> 0 for mobility and accelerance).
    quantity : str
        "receptance" [m/N], "mobility" [m/(N s)] or "accelerance" [m/(N s^2)].

    Returns
    -------
    np.ndarray, complex
    """
    if quantity not in QUANTITIES:
        raise ParameterError(f"quantity = {quantity!r} is not allowed; use "
                             + ", ".join(repr(q) for q in QUANTITIES), name="quantity")
    jw = 2j * math.pi * np.asarray(frequency_hz, dtype=float)
    jw = jw.reshape(jw.shape + (1,) * (np.ndim(values) - 1))
    return np.asarray(values, dtype=complex) / jw ** QUANTITIES[quantity]


@dataclass(frozen=True, eq=False)
class FRFData:
    """Measured receptances at p contacts (:theory:`receptance`).

    Attributes
    ----------
    frequency_hz : np.ndarray
        Frequencies [Hz] (nf,), increasing.
    R : np.ndarray
        Receptance [m/N], complex (nf, p, p) (converted from the file's quantity).
    uncertainty : float
        The data's stated relative error eps [-] (|R_true - R| <= eps*|R|), default 0.
    quantity : str
        What the file held ("receptance", "mobility" or "accelerance").
    source : str
        The file it came from ("" when built in Python).
    """

    frequency_hz: np.ndarray
    R: np.ndarray
    uncertainty: float = 0.0
    quantity: str = "receptance"
    source: str = ""

    def __post_init__(self):
        where = f"FRF data '{self.source}'" if self.source else "FRF data"
        f = np.atleast_1d(np.asarray(self.frequency_hz, dtype=float))
        R = np.asarray(self.R, dtype=complex)
        if R.ndim == 1:
            R = R[:, None, None]
        if R.ndim != 3 or R.shape[0] != f.size or R.shape[1] != R.shape[2]:
            raise ParameterError(f"{where}: R must be (frequencies, p, p), got {R.shape} for {f.size} "
                                 "frequencies")
        if f.size < 4:
            raise ParameterError(f"{where}: {f.size} frequencies are too few to fit (give at least 4)")
        if not (np.all(np.isfinite(f)) and np.all(np.isfinite(R))):
            raise ParameterError(f"{where}: the frequencies and values must be finite")
        if np.any(np.diff(f) <= 0) or f[0] < 0:
            raise ParameterError(f"{where}: the frequencies must be >= 0 and increasing")
        u = self.uncertainty
        number = isinstance(u, (int, float)) and not isinstance(u, bool)
        if not (number and math.isfinite(u) and 0 <= u < 1):
            raise ParameterError(f"uncertainty = {u!r} must be a relative error >= 0 and < 1 "
                                 f"({where})", name="uncertainty")
        if self.quantity not in QUANTITIES:
            raise ParameterError(f"quantity = {self.quantity!r} is not allowed; use "
                                 + ", ".join(repr(q) for q in QUANTITIES), name="quantity")
        for name, v in (("frequency_hz", f), ("R", R)):
            v = np.array(v)
            v.setflags(write=False)
            object.__setattr__(self, name, v)
        object.__setattr__(self, "uncertainty", float(u))

    @property
    def p(self) -> int:
        """Number of contacts [-]."""
        return int(self.R.shape[1])

    @property
    def omega(self) -> np.ndarray:
        """Angular frequencies w = 2*pi*f [rad/s]."""
        return 2 * math.pi * self.frequency_hz


def read_frf(path: str | os.PathLike, quantity: str = "receptance", uncertainty: float = 0.0) -> FRFData:
    """Read a measured FRF CSV (``frequency_hz,re_11,im_11,re_12,im_12,...`` row-major).

    Parameters
    ----------
    path : str or Path
        The file.
    quantity : str
        "receptance" [m/N] (default), "mobility" [m/(N s)] or "accelerance" [m/(N s^2)].
    uncertainty : float
        The data's relative error [-] (default 0).

    Returns
    -------
    FRFData
        Converted to receptance [m/N].

    Raises
    ------
    ParameterError
        Naming the file, the line and the column: a header other than the format's, a column
        missing or extra (the count must be 1 + 2*p^2), text or NaN, frequencies not increasing,
        a frequency <= 0 for mobility or accelerance.
    """
    path = Path(path)
    if quantity not in QUANTITIES:
        raise ParameterError(f"quantity = {quantity!r} for '{path}' is not allowed; use "
                             + ", ".join(repr(q) for q in QUANTITIES), name="quantity")
    rows = _rows(path)
    (hline, header), rows = rows[0], rows[1:]
    p = int(round(math.sqrt(max(len(header) - 1, 0) / 2)))
    p = max(p, 1)
    expected = ("frequency_hz",) + tuple(f"{ri}_{i + 1}{j + 1}" for i in range(p) for j in range(p)
                                         for ri in ("re", "im"))
    _check_header(path, hline, header, expected)
    data = _numbers(path, rows, header)
    f = data[:, 0]
    low = f <= 0 if quantity != "receptance" else f < 0
    if low.any():
        i = int(np.argmax(low))
        raise ParameterError(f"'{path}', line {rows[i][0]}, column 1 (frequency_hz): {f[i]:g} Hz must be "
                             f"{'> 0 for a ' + quantity if quantity != 'receptance' else '>= 0'}")
    _increasing(path, rows, f, strict=True)
    vals = (data[:, 1::2] + 1j * data[:, 2::2]).reshape(-1, p, p)
    return FRFData(f, to_receptance(vals, f, quantity), uncertainty=uncertainty, quantity=quantity,
                   source=str(path))


# ---------------------------------------------------------------- writing (examples, tests)
def _write(path: Path, header: list, data: np.ndarray, comment: str) -> None:
    buf = io.StringIO()
    for line in comment.splitlines():
        buf.write(f"# {line}\n")
    buf.write(",".join(header) + "\n")
    for row in data:
        buf.write(",".join(f"{x:.12g}" for x in row) + "\n")
    tmp = path.with_name(path.name + ".part")
    tmp.write_text(buf.getvalue())
    os.replace(tmp, path)                                 # written whole or not at all


def write_modal_table(path: str | os.PathLike, table: ModalTable, comment: str = "") -> None:
    """Write a :class:`ModalTable` as CSV (the residual compliance is not part of the file).

    Parameters
    ----------
    path : str or Path
        The file to write.
    table : ModalTable
        The modes.
    comment : str
        Lines written first, each as a ``#`` comment.
    """
    header = list(MODAL_COLUMNS) + [f"shape_{i + 1}" for i in range(table.p)]
    data = np.column_stack([table.frequency_hz, table.damping_ratio, table.modal_mass, table.shapes])
    _write(Path(path), header, data, comment)


def write_frf(path: str | os.PathLike, frequency_hz: ArrayLike, R: ArrayLike, quantity: str = "receptance",
              comment: str = "") -> None:
    """Write receptances as an FRF CSV in the given quantity.

    Parameters
    ----------
    path : str or Path
        The file to write.
    frequency_hz : array_like
        Frequencies [Hz] (nf,).
    R : array_like, complex
        Receptance [m/N] (nf, p, p).
    quantity : str
        Write as "receptance", "mobility" (j*w*R) or "accelerance" (-w^2*R).
    comment : str
        Lines written first, each as a ``#`` comment.
    """
    f = np.asarray(frequency_hz, dtype=float)
    R = np.asarray(R, dtype=complex).reshape(f.size, -1)
    p = int(round(math.sqrt(R.shape[1])))
    vals = R * (2j * math.pi * f[:, None]) ** QUANTITIES[quantity]
    header = ["frequency_hz"] + [f"{ri}_{i + 1}{j + 1}" for i in range(p) for j in range(p)
                                 for ri in ("re", "im")]
    data = np.empty((f.size, 1 + 2 * p * p))
    data[:, 0] = f
    data[:, 1::2] = vals.real
    data[:, 2::2] = vals.imag
    _write(Path(path), header, data, comment)


def block_diagonal(R: np.ndarray, copies: int) -> np.ndarray:
    """One axle's p x p receptance repeated block-diagonally for ``copies`` axles.

    Parameters
    ----------
    R : np.ndarray
        Shape ``(..., p, p)``.
    copies : int
        Number of axles.

    Returns
    -------
    np.ndarray
        Shape ``(..., copies*p, copies*p)`` (tracks ordered axle 1 left, axle 1 right, ...).
    """
    p = R.shape[-1]
    out = np.zeros(R.shape[:-2] + (copies * p, copies * p), dtype=R.dtype)
    for a in range(copies):
        out[..., a * p:(a + 1) * p, a * p:(a + 1) * p] = R
    return out

