"""``python -m designer.gui [SPEC] [--frames N] [--screenshot PATH] [--replay-drag]``."""

from __future__ import annotations

import argparse
from collections.abc import Sequence

__all__ = ["main"]


def main(argv: Sequence[str] | None = None) -> int:
    """Parse the command line and run the GUI.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments; default ``sys.argv[1:]``.

    Returns
    -------
    int
        Exit status.
    """
    parser = argparse.ArgumentParser(
        prog="python -m designer.gui", description="Gabor Designer: interactive spectrum editor."
    )
    parser.add_argument("spec", nargs="?", help="spec file to open (default: presets/default)")
    parser.add_argument("--frames", type=int, metavar="N", help="exit after N frames")
    parser.add_argument("--screenshot", metavar="PATH", help="write the final frame as PNG")
    parser.add_argument(
        "--replay-drag",
        action="store_true",
        help="replay a scripted region drag; report frame times and time to full preview",
    )
    parser.add_argument("--metrics", metavar="PATH", help="also write the figures as JSON")
    args = parser.parse_args(argv)
    if args.frames is not None and args.frames < 1:
        parser.error(f"--frames: {args.frames} is out of range; allowed: >= 1")
    from designer.gui.app import run_gui

    return run_gui(args.spec, args.frames, args.screenshot, args.replay_drag, args.metrics)


if __name__ == "__main__":
    raise SystemExit(main())
