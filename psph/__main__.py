"""Command line: run a scene, check a config, run validation cases.

    python -m psph CONFIG [--set key.sub=value ...] [--restart latest|PATH] [--out DIR]
                          [--max-steps N] [--end-time T] [--walltime 2h]
    python -m psph check CONFIG [--set ...]      validate, print resolved config and estimates
    python -m psph check --reference             print the annotated reference of every key
    python -m psph validate CASE [--resolution N ...] [--json FILE] [--progress SECONDS]
    python -m psph workprecision [--cases ...] [--resolutions ...] [--quick] [--out docs]
    python -m psph compare CONFIG [--models csf,diffuse] [--set-diffuse ...]   both interface models, one report

Exit codes: see psph/run.py (0 ok, 2 bad input, 3 unstable, 75 checkpointed).
"""
from __future__ import annotations

import argparse
import json
import os
import sys

# One Numba thread per MPI rank unless the user asks otherwise (DESIGN.md §1).
os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from . import __version__  # noqa: E402

SUBCOMMANDS = ("run", "check", "validate", "bench", "workprecision", "compare")


def _run_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m psph", description="Run a psph scene from a YAML config.",
                                epilog="Other commands: 'python -m psph check --help', 'python -m psph validate --help'.")
    p.add_argument("config", help="scene YAML file (see docs/config_reference.yaml)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a config key, e.g. --set time.end=0.5 (repeatable)")
    p.add_argument("--restart", metavar="latest|PATH", help="continue from the newest valid checkpoint or a file")
    p.add_argument("--out", metavar="DIR", help="output folder (default: output.dir of the config)")
    p.add_argument("--max-steps", type=int, metavar="N", help="stop after N steps in total (counting earlier runs)")
    p.add_argument("--end-time", type=float, metavar="T", help="end time in s (overrides time.end)")
    p.add_argument("--walltime", metavar="SECONDS|90m|2h|HH:MM:SS",
                   help="wall-clock budget: checkpoint and exit 75 before it runs out")
    p.add_argument("--overwrite", action="store_true",
                   help="start afresh in an output folder that holds an earlier run (deletes its snapshots and checkpoints)")
    p.add_argument("--verbose-ranks", action="store_true", help="log from every rank, not just rank 0")
    p.add_argument("--version", action="version", version=f"psph {__version__}")
    return p


def _check_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m psph check",
                                description="Validate a config; print the resolved config, particle counts, "
                                            "the first time step with its binding limit, and the cost estimate. "
                                            "Writes nothing.")
    p.add_argument("config", nargs="?", help="scene YAML file")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    p.add_argument("--reference", action="store_true", help="print the annotated reference of every config key")
    p.add_argument("--quiet", action="store_true", help="print only the summary, not the resolved config")
    return p


def _validate_parser() -> argparse.ArgumentParser:
    from .validate.cases import CASES

    p = argparse.ArgumentParser(prog="python -m psph validate",
                                description="Run an analytical validation case at one or more resolutions; "
                                            "print errors, wall time, particle-steps/s and convergence orders.")
    p.add_argument("case", choices=sorted(CASES), help="validation case")
    p.add_argument("--resolution", type=int, action="append", metavar="N",
                   help="particles across the characteristic length (repeatable; default: the case's sweep)")
    p.add_argument("--json", metavar="FILE", help="write the results as a JSON list (rewritten after each "
                                                  "resolution, so a later one that fails keeps the earlier ones)")
    p.add_argument("--progress", type=float, default=60.0, metavar="SECONDS",
                   help="a progress line (simulated time, steps, wall time, time left) on stderr every "
                        "SECONDS of wall time; 0: none (default 60)")
    p.add_argument("--model", choices=("csf", "diffuse"),
                   help="two-phase cases: interface model (same as --opt model=...; default csf)")
    p.add_argument("--checkpoint", metavar="DIR",
                   help="continue from DIR's newest checkpoint of this case if it has one, and write one there "
                        "every --checkpoint-every seconds, on stopping early and at the end (one resolution)")
    p.add_argument("--checkpoint-every", type=float, default=600.0, metavar="SECONDS",
                   help="with --checkpoint: seconds of wall time between checkpoints (default 600)")
    p.add_argument("--max-steps", type=int, metavar="N",
                   help="with --checkpoint: stop after N steps of this invocation, checkpointed (exit 75)")
    p.add_argument("--walltime", metavar="TIME",
                   help="with --checkpoint: stop before this much wall time (3600, 90m, 2h, HH:MM:SS) is spent, "
                        "checkpointed (exit 75); the same command continues")
    p.add_argument("--opt", action="append", default=[], metavar="KEY=VALUE",
                   help="case option, e.g. --opt kernel=cubic_spline --opt h_factor=1.5 --opt end=0.5")
    return p


def _setup_logging(comm, all_ranks=False):
    from . import log

    log.setup(comm.rank, comm.size, all_ranks=all_ranks or None)
    return log.get("psph")


def _fail(comm, logger, msg: str, code: int) -> int:
    if comm.rank == 0:
        print(f"psph: error: {msg}", file=sys.stderr, flush=True)
    return code


def cmd_run(argv) -> int:
    args = _run_parser().parse_args(argv)
    from .config import ConfigError, load
    from .parallel.comm import world
    from .run import EXIT_INPUT, EXIT_UNSTABLE, InputError, Runner, parse_walltime

    comm = world()
    logger = _setup_logging(comm, args.verbose_ranks)
    try:
        cfg = load(args.config, args.overrides)
        walltime = parse_walltime(args.walltime)
        if args.max_steps is not None and args.max_steps < 0:
            raise InputError(f"--max-steps must be >= 0, got {args.max_steps}")
        runner = Runner(cfg, comm, out_dir=args.out, restart=args.restart, max_steps=args.max_steps,
                        end_time=args.end_time, walltime=walltime, source=args.config,
                        overwrite=args.overwrite)
        return runner.run()
    except (ConfigError, InputError) as e:
        return _fail(comm, logger, str(e), EXIT_INPUT)
    except Exception as e:  # classified below
        from .io.snapshot import OutputError
        from .parallel.decomposition import DecompositionError
        from .simulation import SimulationError

        if isinstance(e, (OutputError, DecompositionError)):
            return _fail(comm, logger, str(e), EXIT_INPUT)
        if isinstance(e, SimulationError):
            return _fail(comm, logger, f"{e} (last good snapshot and checkpoint kept)", EXIT_UNSTABLE)
        raise


def cmd_check(argv) -> int:
    args = _check_parser().parse_args(argv)
    from .config import ConfigError, dump, load, reference_text

    if args.reference:
        sys.stdout.write(reference_text())
        return 0
    if not args.config:
        print("psph check: error: a CONFIG file is required (or --reference)", file=sys.stderr)
        return 2
    from .run import estimate

    try:
        cfg = load(args.config, args.overrides)
        est = estimate(cfg)
    except ConfigError as e:
        print(f"psph: error: {e}", file=sys.stderr)
        return 2
    except ValueError as e:
        print(f"psph: error: {args.config}: {e}", file=sys.stderr)
        return 2
    if not args.quiet:
        print("# resolved configuration")
        print(dump(cfg))
    print(f"# {args.config}: OK")
    print(f"model:      {est['model']}")
    print(f"particles:  {est['particles']} ({est['fluid_particles']} fluid, {est['wall_particles']} wall)")
    print(f"domain:     lo {est['domain']['lo']} hi {est['domain']['hi']} periodic {est['domain']['periodic']}"
          + (f"; open faces (outflow) {', '.join(est['open_faces'])}" if est['open_faces'] else ""))
    print(f"time step:  {est['dt']:.4g} s at the start, bound by the {est['dt_limit']} limit")
    rate = 2.0e5  # particle-steps/s per core, a conservative figure from docs/benchmarks.md
    print(f"cost:       about {est['steps']} steps, {est['particle_steps']:.3g} particle-steps "
          f"(~{est['particle_steps'] / rate / 60:.1f} core-minutes at {rate:.0e} particle-steps/s per core)")
    return 0


def cmd_validate(argv) -> int:
    args = _validate_parser().parse_args(argv)
    import yaml

    from .parallel.comm import world
    from .config import ConfigError
    from .validate.cases import CASES, convergence_orders, run_case
    from .validate.checkpointing import ResumeError

    comm = world()
    _setup_logging(comm)
    case = CASES[args.case]
    opts = {}
    for o in args.opt:
        if "=" not in o:
            print(f"psph validate: error: --opt needs KEY=VALUE, got {o!r}", file=sys.stderr)
            return 2
        k, v = o.split("=", 1)
        opts[k] = yaml.safe_load(v)
    if args.model:
        opts["model"] = args.model
    res = args.resolution or list(case.resolutions)
    if any(r <= 0 for r in res):
        print("psph validate: error: --resolution must be positive", file=sys.stderr)
        return 2
    if not args.progress >= 0.0:  # (also NaN)
        print(f"psph validate: error: --progress must be >= 0 seconds, got {args.progress}", file=sys.stderr)
        return 2
    checkpoint = None
    if args.checkpoint is None and (args.max_steps is not None or args.walltime is not None):
        print("psph validate: error: --max-steps and --walltime stop a run with a checkpoint: "
              "give --checkpoint DIR", file=sys.stderr)
        return 2
    if args.checkpoint is not None:
        from .run import InputError, parse_walltime

        err = None
        if len(res) != 1:
            err = f"--checkpoint holds one run: give one --resolution (got {len(res)})"
        elif not args.checkpoint_every > 0.0:
            err = f"--checkpoint-every must be > 0 seconds, got {args.checkpoint_every}"
        elif args.max_steps is not None and args.max_steps < 1:
            err = f"--max-steps must be >= 1, got {args.max_steps}"
        try:
            walltime = parse_walltime(args.walltime)
        except InputError as e:
            err = err or str(e)
        if err is None and comm.rank == 0:
            try:
                os.makedirs(args.checkpoint, exist_ok=True)
                if not os.access(args.checkpoint, os.W_OK):
                    raise PermissionError("not writable")
            except OSError as e:
                err = f"--checkpoint {args.checkpoint}: cannot write there ({e.strerror or e})"
        err = comm.bcast(err)
        if err:
            if comm.rank == 0:
                print(f"psph validate: error: {err}", file=sys.stderr)
            return 2
        checkpoint = {"dir": args.checkpoint, "every": args.checkpoint_every, "max_steps": args.max_steps,
                      "walltime": walltime}
    if args.json:  # before the run, not after an hour of it (rank 0 writes it: its verdict for all)
        err = None
        if comm.rank == 0:
            folder = os.path.dirname(os.path.abspath(args.json))
            if not os.path.isdir(folder) or not os.access(folder, os.W_OK) or (
                    os.path.exists(args.json) and not os.access(args.json, os.W_OK)):
                err = (f"--json {args.json}: cannot write there "
                       f"({'no folder ' + folder if not os.path.isdir(folder) else 'not writable'})")
        err = comm.bcast(err)
        if err:
            if comm.rank == 0:
                print(f"psph validate: error: {err}", file=sys.stderr)
            return 2
    results = []
    for N in res:
        try:
            r = run_case(args.case, N, comm, opts, progress=args.progress or None, checkpoint=checkpoint)
        except ConfigError as e:  # an option value the config refuses (a negative nu, ...)
            print(f"psph validate {args.case}: error: {e}", file=sys.stderr)
            return 2
        except ResumeError as e:  # (raised on every rank alike)
            if comm.rank == 0:
                print(f"psph validate {args.case}: error: {e}", file=sys.stderr)
            return 2
        except Exception as e:  # classified as for a scene run (cmd_run)
            from .io.snapshot import OutputError
            from .parallel.decomposition import DecompositionError
            from .simulation import SimulationError

            if isinstance(e, (OutputError, DecompositionError)):
                if comm.rank == 0:
                    print(f"psph validate {args.case}: error: {e}", file=sys.stderr)
                return 2
            if isinstance(e, SimulationError):
                if comm.rank == 0:
                    print(f"psph validate {args.case}: error: {e}"
                          f"{' (the last checkpoint is kept)' if checkpoint else ''}", file=sys.stderr)
                return 3
            if not (isinstance(e, ValueError) and str(e).startswith(f"validate {args.case}: option")):
                raise
            print(f"psph {e}", file=sys.stderr)  # (before any step: every rank refuses alike)
            return 2
        if r is None:  # stopped early, checkpointed (run_case said where)
            return 75
        results.append(r)
        if comm.rank == 0:
            mt = ", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}" for k, v in r["metrics"].items())
            print(f"{args.case} N={N}: {r['particles']} particles, {r['steps']} steps, "
                  f"{r['wall_time_s']:.2f} s, {r['particle_steps_per_s']:.3g} particle-steps/s; {mt}", flush=True)
            if args.json:  # after each resolution: an hour-long run's result survives a later failure
                with open(args.json, "w") as fh:
                    json.dump(results, fh, indent=2, default=float)
    if len(results) >= 2 and case.error_metric and comm.rank == 0:
        orders = convergence_orders(results, case.error_metric)
        print(f"observed order of {case.error_metric}: " + ", ".join(
            f"{a['resolution']}->{b['resolution']}: {o:.2f}" for a, b, o in zip(results, results[1:], orders)))
    return 0


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        _run_parser().print_help()
        print("\ncommands:\n  run (default)  run a scene\n  check          validate a config\n"
              "  validate       analytical validation cases\n  bench          throughput, time split, memory, 1 vs 2 ranks\n"
              "  workprecision  error against wall time (docs/performance.md)\n"
              "  compare        run a scene with each interface model, report side by side")
        return 0
    if argv[0] == "--version":
        print(f"psph {__version__}")
        return 0
    cmd = argv[0] if argv[0] in SUBCOMMANDS else "run"
    rest = argv[1:] if argv[0] in SUBCOMMANDS else argv
    if cmd == "bench":
        from .bench import main as bench_main

        return bench_main(rest)
    if cmd == "compare":
        from .compare import main as compare_main

        return compare_main(rest)
    if cmd == "workprecision":
        from .workprecision import main as workprecision_main

        return workprecision_main(rest)
    return {"run": cmd_run, "check": cmd_check, "validate": cmd_validate}[cmd](rest)


def _entry() -> None:
    try:
        code = main()
    except SystemExit:
        raise
    except BaseException:
        # An unexpected error on one rank must not leave the others hanging.
        import traceback

        traceback.print_exc()
        sys.stderr.flush()
        from .parallel.comm import abort_if_parallel

        abort_if_parallel(1)
        code = 1
    sys.exit(code)


if __name__ == "__main__":
    _entry()
