"""Output files: checked before any work, written atomically.

Every file the package writes (figures, ``search --out``, sweep tables, the
``paper --plots`` set) goes through this module, in two steps:

1. :func:`check_output` (or :func:`check_directory`) *before* the work starts:
   the path names a file (not a directory, not an empty name), its folder
   exists and is writable, and its extension is one the writer supports.  A
   bad path is an :class:`~antires_sym.errors.OutputError` (exit status 2)
   after no time spent.
2. :func:`atomic_write` (or :func:`save_figure`, :class:`FileSet`) *after*: the
   content goes to a hidden temporary file in the target folder, which is
   renamed over the target only once it is complete (``os.replace``, atomic
   on POSIX and Windows within one file system).  A failure or an interrupt
   leaves the old file (or no file), never half of a new one.

:class:`FileSet` does the same for a set of files: all are written under
temporary names first and renamed together at the end, so a failure while
writing leaves none of the new set; should a rename itself fail, the error
lists exactly which of the files were put in place.

An existing target that is not a regular file (a FIFO, a device node such as
``/dev/null``, a socket) is refused, never replaced; a symbolic link to a
regular file is followed (the file it names is replaced, the link is kept).
A temporary file is created and registered for its cleanup, and a set of
files renamed, inside :func:`antires_sym._signals.critical`: under the CLI's
SIGTERM handler a termination runs the same cleanup as an error.

Examples
--------
>>> import os, tempfile
>>> d = tempfile.mkdtemp()
>>> path = check_output(os.path.join(d, "result.json"), suffixes=(".json",))
>>> with atomic_write(path) as fh:
...     _ = fh.write('{"ok": true}')
>>> open(path).read(), sorted(os.listdir(d))
('{"ok": true}', ['result.json'])
>>> check_output(d)  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
antires_sym.errors.OutputError: output file ... is a directory; give a file name
"""

import contextlib
import os
import stat

from ._signals import critical
from .errors import OutputError

__all__ = ["check_output", "check_directory", "atomic_write", "save_figure", "FileSet", "FIGURE_SUFFIXES"]

#: The figure formats of matplotlib's Agg, PDF, PS, SVG and PGF backends (``savefig`` picks the
#: format from the suffix); checked here without importing matplotlib.
FIGURE_SUFFIXES = (".png", ".pdf", ".svg", ".svgz", ".eps", ".ps", ".jpg", ".jpeg", ".tif", ".tiff",
                   ".webp", ".pgf", ".raw", ".rgba")


def check_output(path, *, what="output file", suffixes=None, default_suffix=None):
    """The path a result will be written to, checked before the work that makes it.

    Parameters
    ----------
    path : str or os.PathLike
    what : str
        What the file is, for the messages (``"--plot"``, ``"--out"``).
    suffixes : sequence of str, optional
        The accepted extensions (lower case, with the dot); ``None`` accepts any.
    default_suffix : str, optional
        Appended to a name without extension (``fig`` -> ``fig.png``); the
        returned path is the one written, so the caller reports the right name.

    Returns
    -------
    str
        The path to write.

    Raises
    ------
    OutputError
        The path is empty or a directory, names no file (``DIR/``), its folder
        does not exist or is not writable, the file exists and is not writable,
        or its extension is not accepted.
    """
    path = os.fspath(path)
    if not path:
        raise OutputError(f"{what or 'output file'}: the file name is empty")
    if os.path.isdir(path):
        raise OutputError(f"{_named(what, path)} is a directory; give a file name")
    folder, name = os.path.split(path)
    if not name or name in (".", ".."):
        raise OutputError(f"{_named(what, path)} names a folder, not a file; give a file name")
    stem, ext = os.path.splitext(name)
    if not ext and default_suffix is not None:
        ext = default_suffix
        path, name = path + ext, name + ext
    if suffixes is not None and ext.lower() not in suffixes:
        raise OutputError(f"{_named(what, path)}: unsupported extension {ext or '(none)'!r}; use one of "
                          f"{', '.join(suffixes)}")
    _check_folder(folder or ".", what, path)
    _check_regular(path, what)
    if os.path.exists(path) and not os.access(path, os.W_OK):
        raise OutputError(f"{_named(what, path)} exists and is not writable")
    return path


_KINDS = ((stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISCHR, "a character device"),
          (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"), (stat.S_ISDIR, "a directory"))


def _kind(mode):
    return next((text for test, text in _KINDS if test(mode)), "not a regular file")


def _check_regular(path, what="output file"):
    """Refuse an existing ``path`` (a link followed) that is not a regular file: it is never replaced."""
    try:
        mode = os.stat(path).st_mode
    except OSError:  # absent (or a dangling link: the file it names is created)
        return
    if not stat.S_ISREG(mode):
        raise OutputError(f"{_named(what, path)} exists and is {_kind(mode)}, not a regular file: it is never "
                          "replaced; give the name of a regular file")


def _named(what, path):
    return f"{what} {path!r}" if what else repr(path)


def check_directory(directory, *, what="output directory", create=True):
    """A folder that files will be written to, checked (and created) before the work.

    Returns the directory.  ``create`` makes it, with its parents, when it does
    not exist (before the work, so an impossible one fails at once).
    """
    directory = os.fspath(directory)
    if not directory:
        raise OutputError(f"{what}: the directory name is empty")
    if os.path.exists(directory) and not os.path.isdir(directory):
        raise OutputError(f"{what} {directory!r} exists and is not a directory")
    if not os.path.isdir(directory):
        if not create:
            raise OutputError(f"{what} {directory!r} does not exist")
        try:
            os.makedirs(directory, exist_ok=True)
        except OSError as exc:
            raise OutputError(f"cannot create the {what} {directory!r}: {exc.strerror or exc}") from None
    _check_folder(directory, what, directory)
    return directory


def _check_folder(folder, what, path):
    if not os.path.isdir(folder):
        raise OutputError(f"{what + ': ' if what else ''}cannot write {path!r}: the folder {folder!r} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputError(f"{what + ': ' if what else ''}cannot write {path!r}: the folder {folder!r} is not writable")


def _target(path):
    """The file that writing ``path`` replaces: ``path``, or the file a symbolic link names."""
    path = os.fspath(path)
    return os.path.realpath(path) if os.path.islink(path) else path


def _temporary(path):
    """A new hidden file beside ``path``: (fd, name).  Mode 0o666 less the umask, as open() gives."""
    folder, name = os.path.split(os.path.abspath(_target(path)))
    for _ in range(100):
        tmp = os.path.join(folder, f".{name}.{os.urandom(4).hex()}.tmp")  # = secrets.token_hex(4), without hashlib
        try:
            return os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0), 0o666), tmp
        except FileExistsError:  # pragma: no cover - 32 random bits
            continue
        except OSError as exc:
            raise OutputError(f"cannot write {path!r}: {exc.strerror or exc}") from None
    raise OutputError(f"cannot make a temporary file beside {path!r}")  # pragma: no cover


def _remove(tmp):
    with contextlib.suppress(OSError):
        os.remove(tmp)


def _replace(tmp, path):
    """Rename ``tmp`` to (the file a link at) ``path``; checked again here: a non-regular file is never replaced."""
    try:
        _check_regular(path, "")
        os.replace(tmp, _target(path))
    except OutputError:
        _remove(tmp)
        raise
    except OSError as exc:
        _remove(tmp)
        raise OutputError(f"cannot write {path!r}: {exc.strerror or exc}") from None


@contextlib.contextmanager
def atomic_write(path, mode="w", *, encoding="utf-8"):
    """Open a temporary file beside ``path``; rename it to ``path`` when the block ends normally.

    On an exception (an interrupt included) the temporary file is removed and
    ``path`` is left as it was.  ``mode`` is ``"w"`` (text, ``encoding``) or
    ``"wb"``.
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"atomic_write mode must be 'w' or 'wb', got {mode!r}")  # a programming error
    with atomic_path(path) as tmp, open(tmp, mode, **({} if "b" in mode else {"encoding": encoding})) as fh:
        yield fh
        fh.flush()
        os.fsync(fh.fileno())


@contextlib.contextmanager
def atomic_path(path, *, keep=False):
    """A temporary file name beside ``path`` for a writer that takes a path (pyuff, pyNastran), renamed
    to ``path`` when the block ends normally; on an exception (an interrupt, SIGTERM) it is removed and
    ``path`` is left as it was.  ``keep``: the temporary starts as a copy of an existing ``path`` (a
    writer that appends).  A non-regular ``path`` is never replaced (:func:`_replace`).
    """
    import shutil

    tmp = None
    try:
        with critical():
            fd, tmp = _temporary(path)
        os.close(fd)
        if keep and os.path.isfile(_target(path)):
            shutil.copyfile(_target(path), tmp)
        yield tmp
        with critical():
            _replace(tmp, path)
            tmp = None
    except BaseException:
        if tmp is not None:
            _remove(tmp)
        raise


def _write_figure(fig, tmp, path, dpi):
    fmt = os.path.splitext(path)[1].lstrip(".").lower() or "png"
    try:
        fig.savefig(tmp, dpi=dpi, format=fmt)
    except OSError as exc:
        raise OutputError(f"cannot write the figure {path!r}: {exc.strerror or exc}") from None
    except ValueError as exc:  # matplotlib: "Format 'xyz' is not supported"
        raise OutputError(f"cannot write the figure {path!r}: {exc}") from None


def save_figure(fig, path, *, dpi=110):
    """``fig.savefig`` to a temporary file beside ``path``, renamed when complete; returns ``path``.

    The format is the extension of ``path`` (checked by :func:`check_output`
    with ``suffixes=FIGURE_SUFFIXES`` beforehand).
    """
    path = os.fspath(path)
    tmp = None
    try:
        with critical():
            fd, tmp = _temporary(path)
            os.close(fd)
        _write_figure(fig, tmp, path, dpi)
        with critical():
            _replace(tmp, path)
            tmp = None
    except BaseException:
        if tmp is not None:
            _remove(tmp)
        raise
    return path


class FileSet:
    """Write several files all or nothing: temporary names first, renamed together in :meth:`commit`.

    Examples
    --------
    >>> import os, tempfile
    >>> d = tempfile.mkdtemp()
    >>> with FileSet() as files:
    ...     with files.open(os.path.join(d, "a.txt")) as fh:
    ...         _ = fh.write("a")
    ...     with files.open(os.path.join(d, "b.txt")) as fh:
    ...         _ = fh.write("b")
    ...     [n for n in os.listdir(d) if not n.startswith(".")]   # only hidden temporaries so far
    []
    >>> sorted(os.listdir(d))
    ['a.txt', 'b.txt']
    """

    def __init__(self):
        self._pending = []  # (tmp, path)
        self.written = []

    def _add(self, path):
        with critical():  # a temporary file is in _pending (for discard) as soon as it exists
            fd, tmp = _temporary(path)
            self._pending.append((tmp, os.fspath(path)))
        return fd, tmp

    @contextlib.contextmanager
    def open(self, path, mode="w", *, encoding="utf-8"):
        """A file of the set, open for writing under its temporary name."""
        fd, tmp = self._add(path)
        with os.fdopen(fd, mode, **({} if "b" in mode else {"encoding": encoding})) as fh:
            yield fh

    def figure(self, fig, path, *, dpi=110):
        """Add a matplotlib figure to the set."""
        fd, tmp = self._add(path)
        os.close(fd)
        _write_figure(fig, tmp, os.fspath(path), dpi)

    def discard(self):
        """Remove every temporary file; nothing of the set is left."""
        for tmp, _ in self._pending:
            _remove(tmp)
        self._pending = []

    def commit(self):
        """Rename every temporary file to its target; returns the paths written.

        A rename that fails raises :class:`OutputError` naming the files already
        in place and those not written.
        """
        with critical():  # a signal does not split the set: it is raised once every file is renamed
            pending, self._pending = self._pending, []
            for k, (tmp, path) in enumerate(pending):
                try:
                    _replace(tmp, path)
                except OutputError as exc:
                    for t, _ in pending[k + 1:]:
                        _remove(t)
                    done = ", ".join(self.written) or "none"
                    missing = ", ".join(p for _, p in pending[k:])
                    raise OutputError(f"{exc}; written: {done}; not written: {missing}") from None
                self.written.append(path)
        return list(self.written)

    def __enter__(self):
        return self

    def __exit__(self, kind, exc, tb):
        if kind is None:
            self.commit()
        else:
            self.discard()
        return False
