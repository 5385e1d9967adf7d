"""The ``kirchtaylor`` console script: the command line, with Ctrl-C handled from the first
instant to the last.

A Ctrl-C at any moment ends the command with exit status 130 and one line on stderr:

* while the package is imported (~1.3 s: heyoka, numpy, mpmath), before the command line's
  own handler exists: this module imports nothing of the package until it is inside the
  handler;
* during the work: the command line turns the KeyboardInterrupt into its one line;
* where Python cannot raise it: a KeyboardInterrupt that lands in a ``__del__`` method, a
  weakref callback or a Cython ``__dealloc__`` (h5py's) is "ignored" by Python: it printed
  a traceback and the command carried on and exited 0. The interrupt is delivered again
  instead (`_unraisable`), at the next point where Python can raise it;
* after the work, while the interpreter shuts down (joining threads, atexit functions):
  an interrupt there printed "Exception ignored in: <module 'threading'>" and exited 0, or,
  after Python had restored the default handler, killed the process without a word. The
  shutdown is therefore done here, under a handler that exits 130 at once, and the process
  ends with ``os._exit`` once the Python-level clean-up is done (`_finish`).
"""

from __future__ import annotations

import os
import signal
import sys
from typing import Any

#: Set by the first SIGINT; the command line reads it (a library may turn the interrupt
#: into an error of its own, or swallow it).
INTERRUPTED = False
#: Set when an interrupt landed where Python could not raise it, cleared when it has been
#: raised again: one still set at the end means the command was interrupted.
_UNDELIVERED = False
_LINE = "kirchtaylor: interrupted"
#: A file to which the moments the handler is armed and disarmed are appended (CLOCK_MONOTONIC,
#: ns), for a harness that sends Ctrl-C at random moments (validation/interrupts.py).
STAMPS = "KIRCHTAYLOR_INTERRUPT_STAMPS"


def _on_sigint(signum: int, frame: Any) -> None:
    global INTERRUPTED, _UNDELIVERED
    INTERRUPTED, _UNDELIVERED = True, False
    raise KeyboardInterrupt


def _exit_interrupted(*_: Any) -> None:
    """Write the one line and end the process now (nothing is left to clean up)."""
    try:
        sys.stdout.flush()
    except Exception:  # noqa: BLE001 - a closed pipe must not stop the exit
        pass
    os.write(2, (_LINE + "\n").encode())
    os._exit(130)


def _unraisable(hook: Any, again: Any) -> Any:
    def handle(unraisable: Any) -> None:
        if isinstance(unraisable.exc_value, KeyboardInterrupt) or (
                unraisable.exc_type is not None
                and issubclass(unraisable.exc_type, KeyboardInterrupt)):
            # Python could not raise it where it landed: have it raised again, once this
            # hook has returned (a signal raised from here would land in the hook itself)
            global INTERRUPTED, _UNDELIVERED
            INTERRUPTED = _UNDELIVERED = True
            again.set()
            return
        hook(unraisable)

    return handle


def _redeliver(again: Any) -> None:
    """A daemon thread's loop: SIGINT the main thread again whenever `_unraisable` asks."""
    import threading
    import time

    main = threading.main_thread().ident
    while True:
        again.wait()
        again.clear()
        time.sleep(0.005)  # let the hook and the finaliser that called it return
        if main is not None:
            signal.pthread_kill(main, signal.SIGINT)


def install() -> None:
    """The interrupt handling of the console script (idempotent)."""
    if getattr(sys.unraisablehook, "_kirchtaylor", False):
        return
    # the handler first: an interrupt during the imports below is already ours
    if signal.getsignal(signal.SIGINT) is not signal.SIG_IGN:  # a background job keeps it
        signal.signal(signal.SIGINT, _on_sigint)
        _stamp("armed")
    import threading

    again = threading.Event()
    threading.Thread(target=_redeliver, args=(again,), name="kirchtaylor-interrupts",
                     daemon=True).start()
    hook = _unraisable(sys.unraisablehook, again)
    hook._kirchtaylor = True
    sys.unraisablehook = hook


def main() -> int:
    """Run ``kirchtaylor.cli.main``; an interrupt at any moment is one line and exit 130."""
    try:
        install()
        from kirchtaylor.cli import main as cli_main
    except BaseException as exc:
        # a library's import may wrap the interrupt in an error of its own (heyoka does)
        if interrupted(exc):
            _exit_interrupted()
        raise
    try:
        rc = cli_main()
    except KeyboardInterrupt:
        _exit_interrupted()
    except SystemExit as exc:  # argparse's --help / usage errors
        rc = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
        if exc.code is not None and not isinstance(exc.code, int):
            print(exc.code, file=sys.stderr)
    # NOTE: a command may take Ctrl-C as its normal end (`explore` stops serving and exits
    # 0); an interrupt that Python could not raise was delivered again (`_unraisable`), so
    # the status the command returned stands.
    _finish(int(rc))
    return int(rc)  # pragma: no cover - _finish does not return


def _finish(rc: int) -> None:
    """Shut down under a handler that turns a Ctrl-C into the one line and exit 130."""
    import atexit
    import threading

    if signal.getsignal(signal.SIGINT) is not signal.SIG_IGN:
        signal.signal(signal.SIGINT, _exit_interrupted)
    # what Py_FinalizeEx does first: join the non-daemon threads, then the atexit functions
    shutdown = getattr(threading, "_shutdown", None)
    if shutdown is not None:
        shutdown()
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except Exception:  # noqa: BLE001 - e.g. a closed pipe: nothing more can be said
            pass
    # from here no Python code runs: an interrupt now waits, and is seen; so is one that
    # landed in a finaliser at the very end, whose delivery again (5 ms later) would come
    # too late (it exited 0 without a word). One that comes after the mask is set comes
    # after the command has ended: the status stands (the harness tells it by the stamp).
    _stamp("disarmed")
    signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    if _UNDELIVERED or signal.SIGINT in signal.sigpending():
        _exit_interrupted()
    os._exit(rc)


def _stamp(word: str) -> None:
    """Append ``word`` and the time to the file named by $KIRCHTAYLOR_INTERRUPT_STAMPS.

    A signal sent before "armed" may meet CPython's own start-up, one sent after
    "disarmed" meets a command that has ended; between them, every Ctrl-C is exit 130
    and one line. The harness compares its own send time with these (one clock).
    """
    path = os.environ.get(STAMPS)
    if not path:
        return
    import time

    try:
        fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            os.write(fd, f"{word} {time.clock_gettime_ns(time.CLOCK_MONOTONIC)}\n".encode())
        finally:
            os.close(fd)
    except OSError:  # a diagnostic: it must never stop the command
        pass


def interrupted(exc: BaseException | None) -> bool:
    """Whether ``exc`` is, or was caused by, a KeyboardInterrupt, or came while the console
    script had seen a Ctrl-C (a library may swallow the interrupt and fail otherwise)."""
    if INTERRUPTED:
        return True
    seen = 0
    while exc is not None and seen < 20:
        if isinstance(exc, KeyboardInterrupt):
            return True
        exc, seen = exc.__cause__ or exc.__context__, seen + 1
    return False


if __name__ == "__main__":
    # `python -m _kirchtaylor_launcher`: the command line reads INTERRUPTED from the module
    # by its name, which must be this one, not a second copy
    sys.modules.setdefault("_kirchtaylor_launcher", sys.modules[__name__])
    raise SystemExit(main())
