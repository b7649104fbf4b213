"""Progress of a run: a bar on a terminal, plain lines in a log.

On a terminal the bar shows silos (or scan points) done and the time left;
when stderr is not a terminal (a batch job's log, a pipe) a plain line is
printed after the first chunk and then at most every LOG_EVERY seconds.
"""

import contextlib
import sys
import time

LOG_EVERY = 10.0


@contextlib.contextmanager
def reporter(kind, enabled):
    """Yields `progress(done, total, note="")` for a run, or None when off.
    `enabled` may itself be such a callable (then it is used as it is)."""
    if callable(enabled):
        yield enabled
    elif not enabled:
        yield None
    elif sys.stderr.isatty():
        with _bar(kind) as progress:
            yield progress
    else:
        yield _log_lines(kind)


@contextlib.contextmanager
def _bar(kind):
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    columns = (TextColumn(f"[bold]{kind}"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
               TextColumn("{task.fields[note]}"))
    with Progress(*columns, transient=True, console=Console(stderr=True)) as bar:
        task = bar.add_task(kind, total=None, note="")

        def progress(done, total, note=""):
            bar.update(task, completed=done, total=total, note=note)

        yield progress


def _log_lines(kind):
    start = time.perf_counter()
    last = [None]

    def progress(done, total, note=""):
        now = time.perf_counter()
        if last[0] is not None and now - last[0] < LOG_EVERY:
            return
        last[0] = now
        share = f" ({100 * done / total:.1f} %)" if total else ""
        extra = f"; {note}" if note else ""
        print(f"sam {kind}: {done}/{total}{share} after {now - start:.1f} s{extra}", file=sys.stderr, flush=True)

    return progress
