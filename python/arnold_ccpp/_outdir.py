"""The command line's output folders: ``--out`` checked and made, marked as arnold-ccpp's while
and after a verb writes it, and left as it was found when a run fails before writing anything."""

from __future__ import annotations

import argparse
import contextlib
import os

from .errors import ParameterError


def _prepare_out(
    args: argparse.Namespace | str | None, force: bool = False, *, create: bool = True
) -> str | None:
    """Checks ``--out`` and (with ``create``, else in :func:`_create_out` once there is something
    to write) makes the folder. A folder that holds only what arnold-ccpp wrote there (its marker
    lists every file) is refreshed; any other non-empty folder needs ``--force``. Given the
    arguments, the folder is marked as arnold-ccpp's when the verb succeeds; given only the
    folder and ``force`` (a verb module's call), it is checked (and with ``create`` made) but not
    marked."""
    from . import _io

    if not isinstance(args, argparse.Namespace):
        args = argparse.Namespace(out=args, force=force, _run_info=None)
        mark = False
    else:
        mark = True
    out = args.out
    if out is None:
        return None
    ours = True
    if os.path.exists(out):
        if not os.path.isdir(out):
            raise ParameterError(f"invalid --out = {out!r}: exists and is not a folder")
        ours = _io.refreshable(out) or not os.listdir(out)
        if not ours and not args.force:
            raise ParameterError(
                f"invalid --out = {out!r}: the folder is not empty and holds files arnold-ccpp "
                "did not write there (use --force to write into it anyway)"
            )
    args._mark_out = out if ours and mark else None
    if create:
        _create_out(args)
    return out


def _create_out(args: argparse.Namespace) -> None:
    """Makes the checked ``--out`` folder; if it is arnold-ccpp's, marks it as being written.
    What was there before is remembered (the folders it makes, the files and the marker), so a
    run that fails before writing anything leaves the folder as it found it
    (:func:`_discard_unwritten_out`)."""
    from . import _io

    made, p = [], os.path.abspath(args.out)
    while not os.path.exists(p) and p != os.path.dirname(p):
        made.append(p)
        p = os.path.dirname(p)
    os.makedirs(args.out, exist_ok=True)
    marker = os.path.join(args.out, _io.MARKER)
    try:
        with open(marker, "rb") as fh:
            old_marker: bytes | None = fh.read()
    except FileNotFoundError:
        old_marker = None
    args._out_before = (made, _folder_state(args.out), old_marker)  # made: innermost first
    _mark_out(args, complete=False)


def _folder_state(folder: str) -> dict[str, tuple[int, int]]:
    """Each entry of ``folder`` but the marker: its modification time and size."""
    from . import _io

    state = {}
    with os.scandir(folder) as it:
        for e in it:
            if e.name != _io.MARKER:
                st = e.stat(follow_symlinks=False)
                state[e.name] = (st.st_mtime_ns, st.st_size)
    return state


def _discard_unwritten_out(args: argparse.Namespace | None) -> None:
    """After a failed run that wrote nothing into ``--out`` (a refusal after the folder was
    made): the folder as the run found it — the folders it made removed, the marker as it was."""
    from . import _io

    before = getattr(args, "_out_before", None)
    if args is None or before is None:
        return
    made, state, old_marker = before
    with contextlib.suppress(OSError):
        if _folder_state(args.out) != state:
            return  # the run wrote something: the marker says the folder is incomplete
        marker = os.path.join(args.out, _io.MARKER)
        if old_marker is None:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(marker)
        else:
            with _io.atomic_write(marker, binary=True) as fh:
                fh.write(old_marker)
        for folder in made:
            os.rmdir(folder)  # stops (OSError) at the first that is not empty


def _mark_out(args: argparse.Namespace, *, complete: bool) -> None:
    """Updates the marker of an output folder that holds only arnold-ccpp's files."""
    from . import _io

    folder = getattr(args, "_mark_out", None)
    if folder is not None:
        _io.write_marker(folder, args._run_info["command_line"], complete=complete)
