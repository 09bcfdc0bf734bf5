"""Every input file is checked before it is opened: a regular file, within the size limit.

``open`` on a FIFO blocks until a writer comes (forever, for a model file nobody
writes), and ``/dev/zero`` or ``/dev/urandom`` never end.  So each reader of
:mod:`antires_sym.io` calls :func:`input_file` first: the path is ``stat``-ed
(symbolic links resolved), and anything but a regular file -- a FIFO, a
socket, a character or block device, a directory -- is refused before
``open``; a regular file larger than the size limit in force is refused before
it is read.  The limit is :func:`antires_sym.work.current_limits`' megabytes
(``--max-megabytes`` / ``$ANTIRES_MAX_MEGABYTES``, default
:data:`~antires_sym.work.DEFAULT_MAX_MEGABYTES`): a file's exact content
takes at least its own size in memory.  A regular file is read at disk
speed, so within the size limit the time is bounded too.
"""

import os
import stat

from ..errors import InputError, WorkLimitError

__all__ = ["input_file", "KINDS"]

KINDS = ((stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISCHR, "a character device"),
         (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"), (stat.S_ISDIR, "a directory"))
"""The special kinds of file, as a message names them."""


def kind(mode):
    """What a file of this ``st_mode`` is, in words (``"a regular file"``, ``"a FIFO (named pipe)"``, ...)."""
    for test, name in KINDS:
        if test(mode):
            return name
    return "a regular file" if stat.S_ISREG(mode) else "a special file"


def input_file(path, what="input file", *, max_megabytes=None, missing=None):
    """``path`` if it is a regular file (links followed) within the size limit, else a named error.

    Parameters
    ----------
    path : str or os.PathLike
    what : str
        What the file is, for the messages ("model file", "matrix file").
    max_megabytes : float, optional
        The size limit; default the one in force (module docstring).
    missing : type, optional
        The exception for a file that does not exist (default
        :class:`~antires_sym.errors.InputError`); ``FileNotFoundError`` lets
        a caller that words its own message catch it.

    Raises
    ------
    InputError
        The file does not exist, or is not a regular file.
    WorkLimitError
        The file is larger than the limit.

    Examples
    --------
    >>> input_file("/dev/null", "model file")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    antires_sym.errors.InputError: model file /dev/null is a character device, not a regular file: ...
    """
    from ..work import current_limits

    path = os.fspath(path)
    try:
        st = os.stat(path)  # follows symbolic links: a link to /dev/zero is a character device
    except FileNotFoundError:
        if missing is FileNotFoundError:
            raise
        raise (missing or InputError)(f"{what} {path} does not exist") from None
    except (OSError, ValueError) as exc:  # a loop of links, a name too long, a NUL in the name
        raise InputError(f"cannot read the {what} {path}: {getattr(exc, 'strerror', None) or exc}") from None
    if not stat.S_ISREG(st.st_mode):
        target = os.path.realpath(path)
        via = f" (a link to {target})" if target != os.path.abspath(path) else ""
        raise InputError(f"{what} {path}{via} is {kind(st.st_mode)}, not a regular file: only regular files "
                         "are read")
    limit = current_limits()[1] if max_megabytes is None else max_megabytes
    if st.st_size / 1e6 > limit:
        raise WorkLimitError(f"{what} {path} is {st.st_size / 1e6:.0f} MB, above the limit of {limit:g} MB "
                             "(--max-megabytes / $ANTIRES_MAX_MEGABYTES)")
    return path
