"""The pysph-f command line: run, restart, plot, check, keys."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .deck import Deck, DeckError, check_file, deck_help
from .run import RestartError, RunError, RunInterrupted, run


def _cmd_run(args) -> int:
    try:
        if getattr(args, "restart", None):
            res = run(args.deck, threads=args.threads, progress=not args.quiet, restart=args.restart)
        else:
            res = run(args.deck, threads=args.threads, output=args.output, progress=not args.quiet)
    except DeckError as exc:
        print(f"pysph-f: error: {exc}", file=sys.stderr)
        return 2
    except RestartError as exc:
        print(f"pysph-f: error: {exc}", file=sys.stderr)
        return 5
    except RunError as exc:
        print(f"pysph-f: error: {exc}", file=sys.stderr)
        return 3
    except RunInterrupted as exc:
        print(f"pysph-f: {exc}", file=sys.stderr)
        return 20 if exc.step >= 0 else 4
    print(f"pysph-f: wrote {res.path} ({res.nframes} frames, {res.n} particles, "
          f"{float(res.attrs.get('wall_seconds', 0)):.2f} s wall)")
    if args.plot:
        from .plot import default_plot
        png = default_plot(res, Path(res.path).with_suffix(".png"))
        print(f"pysph-f: wrote {png}")
    return 0


def _cmd_plot(args) -> int:
    from .plot import default_plot, plot_energy, plot_profiles
    from .results import Results
    try:
        res = Results(args.run)
    except (FileNotFoundError, OSError) as exc:
        print(f"pysph-f: error: {exc}", file=sys.stderr)
        return 2
    out = Path(args.out) if args.out else Path(args.run).with_suffix(".png")
    if args.frame == -1 and args.fields is None:
        default_plot(res, out)
    else:
        fields = tuple(args.fields.split(",")) if args.fields else ("rho", "v", "p", "e")
        plot_profiles(res, args.frame, fields=fields, axis=args.axis, path=out)
    print(f"pysph-f: wrote {out}")
    if args.energy:
        e_out = out.with_name(out.stem + "_energy.png")
        plot_energy(res, e_out)
        print(f"pysph-f: wrote {e_out}")
    return 0


def _cmd_check(args) -> int:
    try:
        report = check_file(args.deck)     # the file itself, exactly as sphf reads it
    except DeckError as exc:
        print(f"pysph-f: error: {exc}", file=sys.stderr)
        return 2
    limit = f" of {_size(report.memory_limit)}" if report.memory_limit > 0 else ""
    print(f"pysph-f: {args.deck} is valid ({report.particles} particles, estimated peak memory "
          f"{_size(report.memory_bytes)}{limit})")
    return 0


def _size(nbytes: float) -> str:
    """Bytes as KiB, MiB or GiB."""
    for unit, scale in (("GiB", 2**30), ("MiB", 2**20)):
        if nbytes >= scale:
            return f"{nbytes / scale:.1f} {unit}"
    return f"{nbytes / 2**10:.1f} KiB"


def _cmd_keys(_args) -> int:
    print(deck_help())
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="pysph-f", description="pysph_f: SPH for explosives in soil")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", help="run a deck in-process with a progress bar")
    p.add_argument("deck")
    p.add_argument("--threads", type=int, default=0, help="OpenMP threads (default: deck, else all cores)")
    p.add_argument("--output", help="HDF5 output file (default: the deck's &output path)")
    p.add_argument("--plot", action="store_true", help="write a PNG of the last frame beside the output")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_run)
    p = sub.add_parser("restart", help="continue a run from the newest checkpoint in its output")
    p.add_argument("restart", metavar="RUN.h5", help="the run's HDF5 output (written on into)")
    p.add_argument("--deck", help="a deck agreeing with the run's but for threads, t_end, ... (default: the run's)")
    p.add_argument("--threads", type=int, default=0, help="OpenMP threads (default: deck, else all cores)")
    p.add_argument("--plot", action="store_true", help="write a PNG of the last frame beside the output")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_run, output=None)
    p = sub.add_parser("plot", help="plot a run's output")
    p.add_argument("run", help="the HDF5 output file")
    p.add_argument("--frame", type=int, default=-1)
    p.add_argument("--fields", help="comma-separated fields, e.g. rho,v,p")
    p.add_argument("--axis", type=int, default=0, help="coordinate to plot against (0-based)")
    p.add_argument("--out", help="PNG file (default: beside the output)")
    p.add_argument("--energy", action="store_true", help="also plot the energy balance")
    p.set_defaults(func=_cmd_plot)
    p = sub.add_parser("check", help="validate a deck")
    p.add_argument("deck")
    p.set_defaults(func=_cmd_check)
    p = sub.add_parser("keys", help="document every deck group and key")
    p.set_defaults(func=_cmd_keys)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
