"""Reading input files (parameter sets, .tir files, profiles) without ever blocking.

A FIFO, a terminal or another device given as an input file would make a plain
``open().read()`` wait for a writer that never comes (or read forever from
``/dev/zero``).  :func:`read_input` opens with ``O_NONBLOCK``, checks on the open
descriptor that it is a regular file, and reads at most :data:`INPUT_MAX_BYTES`:
anything else is refused in one line (:class:`~stability.errors.ParameterError`,
exit 2 in the commands).
"""
from __future__ import annotations

import os
import stat

from .errors import ParameterError

__all__ = ["read_input", "INPUT_MAX_BYTES"]

#: Largest input file read [bytes]: a parameter set, a .tir file or a profile scan is
#: kilobytes to a few megabytes; more is not such a file.
INPUT_MAX_BYTES = 64 * 2 ** 20


def read_input(path: str | os.PathLike, what: str) -> bytes:
    """The bytes of a regular input file, refused in one line if it is anything else.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    what : str
        What the file is, for the message (e.g. ``"property file"``).

    Returns
    -------
    bytes
        The whole file.

    Raises
    ------
    ParameterError
        The file cannot be opened or read, is not a regular file (a FIFO, a device, a
        folder, a socket), or is larger than :data:`INPUT_MAX_BYTES`.
    """
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0)
    try:
        fd = os.open(path, flags)
    except OSError as exc:
        raise ParameterError(f"cannot read {what} '{path}': {exc.strerror}") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            kind = ("a folder" if stat.S_ISDIR(st.st_mode) else
                    "a FIFO (named pipe)" if stat.S_ISFIFO(st.st_mode) else
                    "a device" if stat.S_ISCHR(st.st_mode) or stat.S_ISBLK(st.st_mode) else
                    "a socket" if stat.S_ISSOCK(st.st_mode) else "not a regular file")
            raise ParameterError(f"cannot read {what} '{path}': it is {kind}, not a regular file")
        if st.st_size > INPUT_MAX_BYTES:
            raise ParameterError(f"cannot read {what} '{path}': {st.st_size / 2 ** 20:.3g} MiB is "
                                 f"more than the {INPUT_MAX_BYTES / 2 ** 20:g} MiB such a file can be")
        chunks, total = [], 0
        while True:
            try:
                b = os.read(fd, 1 << 20)
            except OSError as exc:
                raise ParameterError(f"cannot read {what} '{path}': {exc.strerror}") from None
            if not b:
                break
            chunks.append(b)
            total += len(b)
            if total > INPUT_MAX_BYTES:
                raise ParameterError(f"cannot read {what} '{path}': more than the "
                                     f"{INPUT_MAX_BYTES / 2 ** 20:g} MiB such a file can be")
        return b"".join(chunks)
    finally:
        os.close(fd)
