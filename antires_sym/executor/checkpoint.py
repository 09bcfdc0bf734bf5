"""The resume bookkeeping of a run: finished batches on disk, checksummed, under a manifest fingerprinting the run."""

import contextlib
import hashlib
import json
import os

from ..errors import InputError, OutputError


def fingerprint(parameters):
    """A short, stable digest of a JSON-ready description of a run.

    Examples
    --------
    >>> fingerprint({"b": 1, "a": [2, 3]}) == fingerprint({"a": [2, 3], "b": 1})
    True
    """
    text = json.dumps(parameters, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def _write_atomic(path, text):
    """Write ``text`` to ``path`` through a temporary file in the same folder, renamed when complete."""
    from .._output import atomic_write

    with atomic_write(path) as fh:
        fh.write(text)


def _sha256(text):
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _canonical(obj):
    return json.dumps(obj, sort_keys=True, separators=(",", ":"))


FORMAT = 2
"""The checkpoint layout: 2 = every file carries a SHA-256 checksum (format 1, before it, had none)."""

MAX_CHECKPOINT_BYTES = 1 << 30
"""The largest checkpoint file read back (1 GiB): a larger one is damaged, not read."""


class DamagedError(Exception):
    """A checkpoint file that cannot be trusted; ``str()`` says why (internal: turned into a note or an error)."""


class Checkpoint:
    """Finished batches of one run, kept in a directory so that a later run can skip them.

    Layout (format 2):

    ``DIR/manifest.json``
        ``kind``, ``fingerprint`` (of ``parameters``), ``batches`` (their
        number), ``parameters``, ``status`` (``"incomplete"`` until every batch
        is finished and the result files are written, then ``"complete"``),
        ``results`` (name -> ``sha256`` and ``bytes`` of each result file, once
        complete), ``format`` and ``sha256``: the checksum of the canonical JSON
        of every other member.
    ``DIR/batches/<key>.jsonl``
        a header line ``{"batch": key, "fingerprint": ..., "rows": n,
        "sha256": ...}`` (the checksum of the lines after it), then the
        batch's ``n`` records, one JSON object per line.
    ``DIR/<result files>``
        written by :meth:`finish` only when the run is complete: a result file
        under its final name is always a whole one (an interrupted run has
        none; its rows are in ``batches/``).

    Every file is written atomically (:func:`antires_sym._output.atomic_write`):
    complete on disk or absent, also after a killed run.  On resume a batch
    file that is empty, truncated, binary, changed (its checksum or row count
    does not match), of another batch or another run, or whose rows cannot be
    read, is never merged: ``note`` names it and the batch is computed again
    (and rewritten).  One that cannot be replaced (a directory, a FIFO) is an
    :class:`~antires_sym.errors.InputError` naming it, as is a damaged manifest.

    Parameters
    ----------
    directory : str
    kind : str
        What wrote it ("search", "sweep").
    parameters : dict
        JSON-ready description of the run (its :func:`fingerprint` must match on resume).
    total : int
        The number of batches of the run.
    resume : bool
        False: a new run; ``directory`` must not hold a run already.
        True: ``directory`` must hold this same run; its batches are kept.
    results : sequence of str
        The names of the result files :meth:`finish` writes (removed when a run
        resumes its unfinished batches, so that none outlives its rows).
    note : callable, optional
        ``note(message)``: a damaged batch file found on resume.

    Examples
    --------
    >>> import tempfile
    >>> d = tempfile.mkdtemp()
    >>> cp = Checkpoint(d, "demo", {"x": 1}, total=2)
    >>> cp.save("b0", [{"v": 1}])
    >>> Checkpoint(d, "demo", {"x": 1}, total=2, resume=True).done()
    {'b0'}
    >>> Checkpoint(d, "demo", {"x": 2}, total=2, resume=True)
    Traceback (most recent call last):
    ...
    antires_sym.errors.InputError: ... was written by a different demo (its parameters differ: x); ...
    """

    MANIFEST = "manifest.json"
    FOLDER = "batches"

    def __init__(self, directory, kind, parameters, total, *, resume=False, results=(), note=None):
        self.directory, self.kind, self.total = os.fspath(directory), kind, total
        self.parameters, self.results, self.note = parameters, tuple(results), note
        self.fingerprint = fingerprint(parameters)
        self.folder = os.path.join(self.directory, self.FOLDER)
        old = self.check(self.directory, kind, resume=resume, results=self.results)
        if resume:
            if old["fingerprint"] != self.fingerprint:
                diff = sorted(k for k in set(parameters) | set(old["parameters"])
                              if parameters.get(k) != old["parameters"].get(k))
                raise InputError(f"--resume {self.directory!r} was written by a different {kind} (its parameters "
                                 f"differ: {', '.join(diff) or 'kind'}); give the same options, or a new --out")
            self.status = old["status"]
            return
        os.makedirs(self.folder, exist_ok=True)
        self.status = None
        self._manifest("incomplete")

    # -- checks before any work -----------------------------------------------------------

    @classmethod
    def check(cls, directory, kind, *, resume, results=()):
        """The directory of a run, checked before any work; returns the manifest read on resume (else None).

        A new run (``resume=False``): ``directory`` is made if needed; it must
        not hold a manifest or a non-empty ``batches`` folder, and ``batches``
        must not be a file.  A resumed one: the manifest must be whole (its
        checksum) and of a ``kind`` run, ``batches`` a writable folder.  In
        both, an existing result file must be a regular file.

        Raises
        ------
        InputError, OutputError
            Naming the file and what to do.
        """
        from .._output import _check_regular, check_directory

        directory = os.fspath(directory)
        what = "--resume" if resume else "--out"
        check_directory(directory, what=what, create=not resume)
        manifest = os.path.join(directory, cls.MANIFEST)
        folder = os.path.join(directory, cls.FOLDER)
        old = None
        if resume:
            if not os.path.lexists(manifest):
                raise InputError(f"--resume {directory!r}: no {kind} to resume there (no {cls.MANIFEST})")
            old = cls.read_manifest(directory, kind)
        elif os.path.lexists(manifest):
            raise InputError(f"{directory!r} already holds a run ({cls.MANIFEST}); continue it with "
                             f"--resume {directory}, or give another --out")
        if os.path.lexists(folder):
            if not os.path.isdir(folder):  # a link to a folder is one
                raise OutputError(f"{what} {directory!r}: {folder!r} exists and is not a directory; the finished "
                                  f"batches are kept in that folder: remove it, or give another {what}")
            if not resume and os.listdir(folder):
                raise OutputError(f"--out {directory!r}: {folder!r} holds files of an earlier run but there is no "
                                  f"{cls.MANIFEST}: they cannot be matched to a run; remove the folder, or give "
                                  "another --out")
            if not os.access(folder, os.W_OK | os.X_OK):
                raise OutputError(f"{what} {directory!r}: the folder {folder!r} is not writable")
        for name in results:
            _check_regular(os.path.join(directory, name), what)
        return old

    @classmethod
    def read_manifest(cls, directory, kind):
        """The manifest of the run in ``directory``, verified; a damaged one is an InputError saying what to do."""
        path = os.path.join(os.fspath(directory), cls.MANIFEST)
        try:
            text = _read_text(path)
            try:
                old = json.loads(text)
            except ValueError as exc:
                raise DamagedError(f"it is not JSON: {exc}") from None
            if not isinstance(old, dict):
                raise DamagedError(f"it is a JSON {type(old).__name__}, not an object")
            if old.get("format") != FORMAT:
                raise DamagedError("it has no checksum: written by an earlier version of antires_sym, whose "
                              "checkpoints cannot be verified" if "format" not in old else
                              f"its format is {old.get('format')!r}, not {FORMAT}")
            body = {k: v for k, v in old.items() if k != "sha256"}
            if old.get("sha256") != _sha256(_canonical(body)):
                raise DamagedError("its checksum does not match its content (changed or damaged)")
            for name, types in (("kind", str), ("fingerprint", str), ("batches", int), ("parameters", dict),
                                ("status", str), ("results", dict)):
                if not isinstance(old.get(name), types) or isinstance(old.get(name), bool):
                    raise DamagedError(f"its member {name!r} is missing or of the wrong type")
            if old["status"] not in ("incomplete", "complete"):
                raise DamagedError(f"its status {old['status']!r} is neither 'incomplete' nor 'complete'")
        except DamagedError as exc:
            raise InputError(f"--resume {os.fspath(directory)!r}: {cls.MANIFEST} is damaged ({exc}); the batches "
                             "there cannot be matched to a run without it: start the run again with a new --out "
                             f"(or remove {os.fspath(directory)!r})") from None
        if old["kind"] != kind:
            raise InputError(f"--resume {os.fspath(directory)!r} was written by a different {kind} (it holds a "
                             f"{old['kind']}); give the same options, or a new --out")
        return old

    # -- the manifest and the result files ------------------------------------------------

    def _manifest(self, status, results=None):
        body = {"kind": self.kind, "fingerprint": self.fingerprint, "batches": self.total,
                "parameters": self.parameters, "status": status, "results": results or {}, "format": FORMAT}
        body["sha256"] = _sha256(_canonical(body))
        _write_atomic(os.path.join(self.directory, self.MANIFEST), json.dumps(body, indent=1, sort_keys=True) + "\n")
        self.status = status

    def begin(self):
        """Batches are to be computed: the run is incomplete, and no result file is left under its name."""
        if self.status != "incomplete":
            self._manifest("incomplete")
        for name in self.results:
            with contextlib.suppress(FileNotFoundError):
                os.remove(os.path.join(self.directory, name))

    def finish(self, files):
        """Every batch is finished: write ``files`` (name -> text) together, then mark the run complete.

        Returns the paths written.  The manifest records each file's
        ``sha256`` and size; until it says ``"complete"`` the run is not.
        """
        from .._output import FileSet
        from .._signals import critical

        fs = FileSet()
        try:
            for name, text in files.items():
                with fs.open(os.path.join(self.directory, name)) as fh:
                    fh.write(text)
            with critical():  # the files and the manifest that says they are complete: a signal waits for both
                fs.commit()
                self._manifest("complete", {name: {"sha256": _sha256(text), "bytes": len(text.encode("utf-8"))}
                                            for name, text in files.items()})
        except BaseException:
            fs.discard()
            raise
        return fs.written

    # -- batches --------------------------------------------------------------------------

    def _path(self, key):
        return os.path.join(self.folder, f"{key}.jsonl")

    def _name(self, key):
        return f"{self.FOLDER}/{key}.jsonl"

    def save(self, key, records):
        """Write one batch's records (JSON-ready dicts) atomically, under a header with their checksum."""
        os.makedirs(self.folder, exist_ok=True)
        body = "".join(json.dumps(r) + "\n" for r in records)
        header = {"batch": key, "fingerprint": self.fingerprint, "rows": len(records), "sha256": _sha256(body)}
        _write_atomic(self._path(key), json.dumps(header) + "\n" + body)

    def _verified(self, key):
        """The records of batch ``key`` as written by :meth:`save`, or :class:`DamagedError` saying why not."""
        text = _read_text(self._path(key))
        if not text:
            raise DamagedError("it is empty")
        head, sep, body = text.partition("\n")
        try:
            header = json.loads(head)
        except ValueError:
            header = None
        if not isinstance(header, dict) or not {"batch", "rows", "sha256"} <= set(header):
            raise DamagedError("its first line is not a checkpoint header (written by an earlier version, or damaged)")
        if header["batch"] != key:
            raise DamagedError(f"it holds batch {header['batch']!r}")
        if header.get("fingerprint") != self.fingerprint:
            raise DamagedError("it belongs to another run")
        lines = body.splitlines(keepends=True)
        if not sep or _sha256(body) != header["sha256"]:
            raise DamagedError(f"its checksum does not match its rows ({len(lines)} of the {header['rows']} its header "
                          "declares): changed, truncated or damaged")
        if len(lines) != header["rows"]:
            raise DamagedError(f"it holds {len(lines)} rows, its header declares {header['rows']}")
        try:
            records = [json.loads(line) for line in lines]
        except ValueError as exc:
            raise DamagedError(f"a row is not JSON: {exc}") from None
        if not all(isinstance(r, dict) for r in records):
            raise DamagedError("a row is not a JSON object")
        return records

    def _refuse(self, key, exc):
        raise InputError(f"--resume {self.directory!r}: {self._name(key)} {exc}: it cannot be replaced by the "
                         "batch computed again; remove it") from None

    def resumed(self, keys, parse=None):
        """The finished batches among ``keys``: key -> records (each through ``parse``), verified.

        A batch file that is damaged (see the class docstring) or whose rows
        ``parse`` refuses (any ``Exception``) is left out, so that the batch is
        computed again, and ``note`` says so, naming the file.  A batch path
        that is not a regular file is an :class:`~antires_sym.errors.InputError`.
        """
        import stat

        out = {}
        for key in keys:
            path = self._path(key)
            try:
                mode = os.lstat(path).st_mode
            except FileNotFoundError:
                continue
            if not stat.S_ISREG(mode):
                from .._output import _kind

                self._refuse(key, f"is {'a symbolic link' if stat.S_ISLNK(mode) else _kind(mode)}, not a "
                                  "regular file")
            try:
                records = self._verified(key)
                if parse is not None:
                    try:
                        records = [parse(r) for r in records]
                    except Exception as exc:  # noqa: BLE001 - any refusal of a row: the batch is not trusted
                        raise DamagedError(f"a row cannot be read ({type(exc).__name__}: {exc})") from None
            except DamagedError as exc:
                if self.note is not None:
                    self.note(f"--resume {self.directory}: {self._name(key)} is damaged ({exc}): computing that "
                              "batch again")
                continue
            except OSError as exc:
                self._refuse(key, f"cannot be read ({exc.strerror or exc})")
            out[key] = records
        return out

    def done(self):
        """Keys of the batches found finished (and whole: see :meth:`resumed`)."""
        if not os.path.isdir(self.folder):
            return set()
        keys = sorted(name[:-6] for name in os.listdir(self.folder)
                      if name.endswith(".jsonl") and not name.startswith("."))
        return set(self.resumed(keys))

    def load(self, key):
        """The records of a finished batch, verified; a damaged one is an InputError naming it."""
        try:
            return self._verified(key)
        except DamagedError as exc:
            raise InputError(f"--resume {self.directory!r}: {self._name(key)} is damaged ({exc})") from None

    def write(self, name, text):
        """Write a result file ``DIR/name`` atomically; returns its path."""
        path = os.path.join(self.directory, name)
        _write_atomic(path, text)
        return path


def _read_text(path):
    """The UTF-8 text of a checkpoint file: a regular file of at most MAX_CHECKPOINT_BYTES, else DamagedError."""
    import stat

    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOFOLLOW", 0))
    except OSError as exc:
        if os.path.islink(path):
            raise DamagedError("it is a symbolic link, not a regular file") from None
        raise DamagedError(f"it cannot be read: {exc.strerror or exc}") from None
    with os.fdopen(fd, "rb") as fh:
        info = os.fstat(fh.fileno())
        if not stat.S_ISREG(info.st_mode):
            from .._output import _kind

            raise DamagedError(f"it is {_kind(info.st_mode)}, not a regular file")
        if info.st_size > MAX_CHECKPOINT_BYTES:
            raise DamagedError(f"it has {info.st_size} bytes, more than the {MAX_CHECKPOINT_BYTES} a checkpoint "
                               "file may")
        data = fh.read(MAX_CHECKPOINT_BYTES + 1)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise DamagedError(f"it is not UTF-8 text (binary?): {exc.reason} at byte {exc.start}") from None
