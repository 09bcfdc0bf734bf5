"""The Dask side of a run: the scheduler probed and connected, the tasks sent and gathered, the client closed."""

import contextlib
import pickle
import sys
import time
import uuid

from .._optional import require
from ..errors import InputError
from .batches import Interrupted, _one_line, _signum, tick

CONNECT_TIMEOUT = 5
"""Seconds to wait for a Dask scheduler before giving up with an error."""


MAX_HANDSHAKE_BYTES = 1 << 20
"""The largest first message a Dask scheduler may send (its handshake is a few hundred bytes)."""


def _tcp_address(scheduler):
    """(host, port) of a ``tcp://HOST:PORT`` (or ``HOST:PORT``) address, None for another protocol."""
    text = str(scheduler)
    scheme, sep, rest = text.partition("://")
    if not sep:
        scheme, rest = "tcp", text
    if scheme != "tcp":
        return None
    host, _, port = rest.rpartition(":")
    host = host.strip("[]")
    if not host or not port.isdigit() or not 0 < int(port) < 65536:
        return None  # not HOST:PORT: Dask's own parser says what is wrong with it
    return host, int(port)


def _probe(scheduler, timeout):
    """A bounded handshake: is a Dask scheduler at ``scheduler``?  Raises InputError naming the address if not.

    A Dask server writes its handshake first, as soon as it accepts a
    connection (``distributed.comm.core.Listener.on_connection``): an 8-byte
    length, then that many bytes.  This reads it within ``timeout`` seconds
    and at most :data:`MAX_HANDSHAKE_BYTES`, writing nothing, before Dask's
    own client connects: Dask reads whatever length another service's first
    bytes spell (``HTTP/1.1`` is 3.07 EiB) and allocates it, or waits without
    a bound.  Only for ``tcp://`` (a TLS or other transport is Dask's alone).
    """
    import socket
    import struct

    address = _tcp_address(scheduler)
    if address is None:
        return
    deadline = time.monotonic() + timeout
    try:
        sock = socket.create_connection(address, timeout=timeout)
    except OSError as exc:
        raise InputError(f"cannot reach the Dask scheduler at {scheduler!r} within {timeout} s: "
                         f"{exc.strerror or exc}") from None

    def read(n):
        data = b""
        while len(data) < n:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError
            sock.settimeout(left)
            chunk = sock.recv(min(n - len(data), 65536))
            if not chunk:
                raise EOFError
            data += chunk
        return data

    not_dask = f"no Dask scheduler answered at {scheduler!r}"
    with sock:
        try:
            head = read(8)
            (n,) = struct.unpack("<Q", head)
            if not 0 < n <= MAX_HANDSHAKE_BYTES:
                raise InputError(f"{not_dask}: the service there sent {head!r}, not a Dask handshake; give the "
                                 "address of a Dask scheduler (tcp://HOST:8786 by default)")
            read(n)
        except TimeoutError:
            raise InputError(f"{not_dask} within {timeout} s: the service there accepted the connection but sent no "
                             "Dask handshake; give the address of a Dask scheduler (tcp://HOST:8786 by "
                             "default)") from None
        except EOFError:
            raise InputError(f"{not_dask}: the service there closed the connection during the handshake") from None
        except OSError as exc:
            raise InputError(f"{not_dask}: {exc.strerror or exc}") from None


@contextlib.contextmanager
def _quiet_shutdown():
    """Dask's own log lines while a client or cluster closes after an error (the error is what is said)."""
    import logging

    loggers = [logging.getLogger(name) for name in ("distributed", "tornado", "asyncio")]
    levels = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.CRITICAL + 1)
    try:
        yield
    finally:
        for lg, level in zip(loggers, levels, strict=True):
            lg.setLevel(level)


def _client_class(distributed):
    class Client(distributed.Client):
        """A Client whose finalizer, after a failed start, closes it without a traceback on stderr."""

        def __del__(self):
            with contextlib.suppress(Exception), _quiet_shutdown():
                super().__del__()

    return Client


def _connect(distributed, scheduler, timeout):
    """(client, mode) of the Dask scheduler at ``scheduler``: probed first, then connected within ``timeout``."""
    _probe(scheduler, timeout)
    try:
        client = _client_class(distributed)(scheduler, timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError, ValueError, TypeError, MemoryError) as exc:
        raise InputError(f"cannot reach the Dask scheduler at {scheduler!r} within {timeout} s: "
                         f"{_one_line(exc)}") from None
    return client, f"scheduler {scheduler}"


def _pickled(fn, context, payload):
    """The Dask task: ``fn(context, payload)`` pickled into one bytes object, in the task's thread.

    Dask sends a list result element by element (a batch of 2020 search rows: 2020 pickle
    calls, 2022 frames, 34 ms), on the worker's event loop, under the GIL, while the next
    batch runs there, and this process unpacks the 2022 frames.  One pickle here costs 3 ms,
    and the bytes travel as one frame.

    Examples
    --------
    >>> from antires_sym.executor.batches import _sum
    >>> pickle.loads(_pickled(_sum, 10, (1, 2)))
    13
    """
    return pickle.dumps(fn(context, payload), protocol=pickle.HIGHEST_PROTOCOL)


def _run_dask(fn, context, todo, scheduler, finished, report, timeout):
    distributed = require("distributed", "dask")
    client, mode = _connect(distributed, scheduler, timeout)
    nworkers = 0
    pending = {}
    try:
        nworkers = len(client.scheduler_info().get("workers", {}))
        if nworkers == 0:
            raise InputError(f"the Dask scheduler at {scheduler!r} has no workers: nothing would run")
        if todo:
            ctx = client.scatter(context, broadcast=True, hash=False)
            tag = uuid.uuid4().hex[:8]
            pending = {client.submit(_pickled, fn, ctx, b.payload, key=f"antires-{tag}-{b.key}", pure=False): b
                       for b in todo}
            for fut in distributed.as_completed(list(pending), loop=client.loop):
                b = pending.pop(fut)
                result = pickle.loads(fut.result())  # re-raises the task's exception
                fut.release()
                finished(b, result)
                tick(report, mode, nworkers, wall=True)  # the workers spend the CPU time: the elapsed time here
        return report(mode, nworkers)
    except KeyboardInterrupt as exc:
        raise Interrupted(report(mode, nworkers, True), _signum(exc)) from None
    finally:  # in order: the tasks, the client; Dask's shutdown logs silenced after an error
        with _quiet_shutdown() if sys.exc_info()[0] is not None else contextlib.nullcontext():
            if pending:
                with contextlib.suppress(Exception):
                    client.cancel(list(pending), force=True)
            with contextlib.suppress(Exception):
                client.close()
