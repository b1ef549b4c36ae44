"""``python -m psph compare``: one scene, both interface models, one report.

    python -m psph compare CONFIG [--models csf,diffuse] [--set KEY=VALUE ...]
                           [--set-csf KEY=VALUE ...] [--set-diffuse KEY=VALUE ...]
                           [--out DIR] [--end-time T] [--max-steps N] [--overwrite]

The scene runs once per model, with ``interface.model=<model>`` and that
model's own ``--set-<model>`` overrides (a diffuse run may need an interface
width or a mobility that the CSF run does not take), into ``DIR/<model>/``:
an ordinary run folder (snapshots, XDMF, checkpoints, the scene's diagnostics
CSVs and pictures).  Then rank 0 writes

* ``DIR/report.md``: the runs (particles, steps, wall time, particle-steps/s,
  how each ended) and one table of the scene's diagnostics for every model
  against the references those diagnostics carry: the drop (Taylor's
  deformation and angle, the small-drop velocity, volume change) and the
  bubbles (first detached volume and time, mean volume, bubbling frequency,
  against the Davidson-Schueler and Tate volumes and Q / V);
* ``DIR/report.json``: the same numbers;
* ``DIR/compare_drop.png`` / ``DIR/compare_bubbles.png``: the time series of
  every model on the same axes, with the references.

Every model's config is checked, and every output folder, before the first
run starts, so a wrong key or an occupied folder costs nothing.  A model that
goes unstable is reported as such, with the diagnostics it wrote until then;
the other models still run.  Exit code 0 when every model ran to the end, 3
when one went unstable (the report is written either way), 2 for bad input.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

MODELS = ("csf", "diffuse")


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m psph compare",
                                description="Run a scene with each interface model and write a side-by-side "
                                            "report (table + PNG) against the scene's references.")
    p.add_argument("config", help="scene YAML file")
    p.add_argument("--models", default=",".join(MODELS), help="comma-separated interface models (default csf,diffuse)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override for every model (repeatable)")
    for m in MODELS:
        p.add_argument(f"--set-{m}", dest=f"set_{m}", action="append", default=[], metavar="KEY=VALUE",
                       help=f"override for the {m} run only (repeatable)")
    p.add_argument("--out", metavar="DIR", help="report folder (default: <output.dir of the config>_compare)")
    p.add_argument("--end-time", type=float, metavar="T", help="end time in s for every model")
    p.add_argument("--max-steps", type=int, metavar="N", help="stop every model after N steps")
    p.add_argument("--overwrite", action="store_true", help="start afresh in model folders that hold earlier runs")
    return p


@dataclass
class ModelRun:
    model: str
    out: Path
    status: str = "not run"  # completed | unstable | checkpointed | not run
    message: str = ""
    wall_s: float = 0.0
    steps: int = 0
    particles: int = 0
    t_end: float = 0.0
    diagnostics: dict = field(default_factory=dict)


# --------------------------------------------------------------------------- running
def main(argv) -> int:
    from .config import ConfigError, load
    from .io.snapshot import OutputError
    from .log import get, setup
    from .parallel.comm import world
    from .parallel.decomposition import DecompositionError
    from .run import EXIT_CHECKPOINTED, EXIT_INPUT, EXIT_OK, EXIT_UNSTABLE, InputError, Runner
    from .simulation import SimulationError

    args = parser().parse_args(argv)
    comm = world()
    setup(comm.rank, comm.size)
    logger = get("psph.compare")

    def fail(msg: str) -> int:
        if comm.rank == 0:
            print(f"psph compare: error: {msg}", file=sys.stderr, flush=True)
        return EXIT_INPUT

    models = [m.strip() for m in args.models.split(",") if m.strip()]
    bad = [m for m in models if m not in MODELS]
    if bad or not models:
        return fail(f"--models: unknown model(s) {', '.join(bad) or '(none)'}; choose from {', '.join(MODELS)}")
    if len(set(models)) != len(models):
        return fail("--models: a model is listed twice")
    runs, runners = [], []
    try:
        base = load(args.config, args.overrides)
        top = Path(args.out) if args.out else Path(str(Path(base["output"]["dir"])) + "_compare")
        for m in models:
            # a form the other model lacks (bubble.yaml's diffuse `potential`) falls back to the
            # stress form, which both have; a form per model (interface.form: {csf: ..., diffuse: ...})
            # is the file's own choice and stays; --set-<model> can still choose
            sets = args.overrides + [f"interface.model={m}"]
            form = [] if _form_fits(args.config, sets) else ["interface.form=stress"]
            cfg = load(args.config, sets + form + getattr(args, f"set_{m}"))
            run = ModelRun(m, top / m)
            runners.append(Runner(cfg, comm, out_dir=str(run.out), max_steps=args.max_steps,
                                  end_time=args.end_time, source=args.config, overwrite=args.overwrite))
            runs.append(run)
    except (ConfigError, InputError, OutputError) as e:
        return fail(str(e))

    code = EXIT_OK
    for run, runner in zip(runs, runners):
        logger.info(f"compare: running {args.config} with interface.model = {run.model} into {run.out}")
        t0 = time.perf_counter()
        try:
            rc = runner.run()
            run.status = "completed" if rc == EXIT_OK else ("checkpointed" if rc == EXIT_CHECKPOINTED else f"exit {rc}")
        except SimulationError as e:
            run.status, run.message = "unstable", str(e)
            code = EXIT_UNSTABLE
            for mon in (getattr(runner, "bubbles", None), getattr(runner, "drop", None)):  # measured until then
                if mon is not None:
                    mon.finish()
        except (InputError, OutputError, DecompositionError) as e:
            run.status, run.message = "bad input", str(e)
            code = EXIT_INPUT
        run.wall_s = time.perf_counter() - t0
        sim = getattr(runner, "sim", None)
        if sim is not None:
            run.steps, run.particles, run.t_end = int(sim.step), int(sim.n_global()), float(sim.t)
    if comm.rank == 0:
        for run in runs:
            run.diagnostics = collect(run.out)
        paths = write_report(top, args.config, runs)
        logger.info("compare: report " + ", ".join(str(p) for p in paths))
    comm.barrier()
    return code


# --------------------------------------------------------------------------- reading
def _form_fits(config, sets) -> bool:
    """Whether the file's interface.form (or its entry for the model in `sets`) is one the model has."""
    from .config import ConfigError, load

    try:
        load(config, sets)
    except ConfigError as e:
        if "interface.form" in str(e):
            return False
        raise
    return True


def _json(path: Path) -> dict:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return {}


def collect(out: Path) -> dict:
    """The diagnostics a run folder holds: {"drop": {...}, "bubbles": {...}}, each
    with the run's summary and its time series (arrays by column)."""
    from .diagnostics.bubbles import _read

    d = {}
    if (out / "drops.csv").exists():
        d["drop"] = {"summary": _json(out / "drop_summary.json"), "series": _read(out / "drops.csv")}
    if (out / "bubbles.csv").exists():
        det = out / "detachments.csv"
        d["bubbles"] = {"summary": _json(out / "bubble_summary.json"), "series": _read(out / "bubbles.csv"),
                        "detachments": _read(det) if det.exists() else {}}
    return d


def _last(series: dict, col: str) -> float:
    a = series.get(col)
    return float(a[-1]) if a is not None and len(a) else float("nan")


def rows(runs: list[ModelRun]) -> list[dict]:
    """One row per quantity: name, unit, reference (float or None), kind of error
    ("rel" or "abs"), and the value of every model (NaN where it has none)."""
    out = []

    def add(name, unit, ref, err, values):
        out.append({"quantity": name, "unit": unit, "reference": ref, "error": err, "values": values})

    drop = {r.model: r.diagnostics.get("drop") for r in runs}
    if any(drop.values()):
        refs = next((d["summary"].get("references", {}) for d in drop.values() if d and d["summary"]), {})
        late = lambda key: {m: float(d["summary"].get(key, math.nan)) if d else math.nan for m, d in drop.items()}
        add("drop deformation D (late mean)", "", refs.get("D"), "rel", late("D_late_mean"))
        # the window's extremes: a mean of a shape still wandering is not a steady value
        add("drop deformation D (late minimum)", "", refs.get("D"), "rel", late("D_late_min"))
        add("drop deformation D (late maximum)", "", refs.get("D"), "rel", late("D_late_max"))
        add("drop angle (late mean)", "deg", refs.get("angle"), "abs", late("angle_late_mean"))
        add("drop velocity (late mean)", "m/s", refs.get("velocity"), "rel", late("velocity_late_mean"))
        vol = {}
        for m, d in drop.items():
            s = d["series"] if d else {}
            v = s.get("volume")
            vol[m] = float(v[-1] / v[0] - 1.0) if v is not None and len(v) and v[0] > 0 else math.nan
        add("drop volume change (end / start - 1)", "", 0.0, "abs", vol)
        add("drop components at the end", "", None, "", {m: _last(d["series"], "n_components") if d else math.nan
                                                          for m, d in drop.items()})
    bub = {r.model: r.diagnostics.get("bubbles") for r in runs}
    if any(bub.values()):
        summ = {m: (b["summary"] if b else {}) for m, b in bub.items()}
        refs = next((s.get("references", {}) for s in summ.values() if s.get("references")), {})
        Q = next((s.get("flow_rate") for s in summ.values() if s.get("flow_rate")), None)
        dim3 = any("Tate volume" in s.get("references", {}) or "Davidson-Schueler volume" in s.get("references", {})
                   for s in summ.values())
        unit = "m^3" if dim3 else "m^2"
        get = lambda key: {m: float(s.get(key, math.nan)) if s.get(key) is not None else math.nan
                           for m, s in summ.items()}
        add("detachments", "", None, "", {m: float(s.get("detachments", math.nan)) for m, s in summ.items()})
        add("first detachment time", "s", None, "", get("first_t"))
        vals = get("first_volume")
        if refs:
            for k, ref in refs.items():
                add(f"first detached volume (vs {k})", unit, ref, "rel", vals)
        else:
            add("first detached volume", unit, None, "", vals)
        add("mean detached volume", unit, None, "", get("mean_volume"))
        fref = None
        if Q and refs:
            k0 = next(iter(refs))
            fref = Q / refs[k0]
        add("bubbling frequency" + (f" (vs Q / {next(iter(refs))})" if fref else ""), "Hz", fref, "rel",
            get("frequency"))
        add("attached volume at the end", unit, None, "", get("attached_volume_last"))
    return out


# --------------------------------------------------------------------------- writing
def _fmt(v) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    if isinstance(v, float) and v == int(v) and abs(v) < 1e6:
        return f"{int(v)}"
    return f"{v:.4g}"


def _cell(value: float, ref, err: str) -> str:
    s = _fmt(value)
    if ref is None or not math.isfinite(value) or s == "–":
        return s
    if err == "rel" and ref:
        return f"{s} ({100 * (value - ref) / ref:+.1f} %)"
    if err == "abs" and ref:
        return f"{s} ({value - ref:+.3g})"
    return s


def write_report(top: Path, config: str, runs: list[ModelRun]) -> list[Path]:
    top.mkdir(parents=True, exist_ok=True)
    table = rows(runs)
    models = [r.model for r in runs]
    md = [f"# {Path(config).name}: interface models side by side", "",
          f"`python -m psph compare {config}`; one folder per model under `{top}`. In brackets: the error "
          f"against the reference (relative in %, or the difference).", "",
          "| model | status | particles | steps | t end [s] | wall [s] | particle-steps/s |",
          "|---|---|---|---|---|---|---|"]
    for r in runs:
        rate = r.particles * r.steps / r.wall_s if r.wall_s > 0 else 0.0
        md.append(f"| {r.model} | {r.status}{': ' + r.message if r.message else ''} | {r.particles} | {r.steps} | "
                  f"{r.t_end:.4g} | {r.wall_s:.1f} | {rate:.3g} |")
    md += [""]
    if table:
        md += ["| quantity | reference | " + " | ".join(models) + " |", "|---|---|" + "---|" * len(models)]
        for row in table:
            unit = f" [{row['unit']}]" if row["unit"] else ""
            md.append(f"| {row['quantity']}{unit} | {_fmt(row['reference'])} | "
                      + " | ".join(_cell(row["values"].get(m, math.nan), row["reference"], row["error"])
                                   for m in models) + " |")
    else:
        md.append("The scene has no drop or bubble diagnostics (diagnostics.drop / diagnostics.bubbles): "
                  "nothing to compare beyond the runs above.")
    paths = []
    pngs = plot(top, runs)
    if pngs:
        md += [""] + [f"![{p.stem}]({p.name})" for p in pngs]
    (top / "report.md").write_text("\n".join(md) + "\n")
    paths.append(top / "report.md")
    js = {"config": config,
          "runs": [{k: getattr(r, k) for k in ("model", "status", "message", "wall_s", "steps", "particles", "t_end")}
                   | {"out": str(r.out)} for r in runs],
          "table": table}
    (top / "report.json").write_text(json.dumps(js, indent=1, default=float) + "\n")
    paths.append(top / "report.json")
    return paths + pngs


def plot(top: Path, runs: list[ModelRun]) -> list[Path]:
    from . import log
    from .diagnostics.bubbles import _pyplot

    plt = _pyplot(log.get("psph.compare"))
    if plt is None:
        return []
    out = []
    drops = [(r.model, r.diagnostics["drop"]) for r in runs if r.diagnostics.get("drop")]
    if drops:
        fig, ax = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
        refs = next((d["summary"].get("references", {}) for _, d in drops if d["summary"]), {})
        for m, d in drops:
            s = d["series"]
            if "t" not in s:
                continue
            vcol = "v" + (d["summary"] or {}).get("flow_axis", "x")
            for a_, col in zip(ax, ("D", "angle", vcol)):
                a_.plot(s["t"], s[col], lw=1.0, label=m)
        for a_, key, lab in zip(ax, ("D", "angle", "velocity"), ("D = (L - B)/(L + B)", "angle [deg]",
                                                                 "drop velocity [m/s]")):
            if key in refs:
                a_.axhline(refs[key], ls=":", color="k", lw=0.8, label="reference")
            a_.set_ylabel(lab)
        ax[0].legend(fontsize=8)
        ax[2].set_xlabel("t [s]")
        fig.tight_layout()
        p = top / "compare_drop.png"
        fig.savefig(p, dpi=120)
        plt.close(fig)
        out.append(p)
    bubs = [(r.model, r.diagnostics["bubbles"]) for r in runs if r.diagnostics.get("bubbles")]
    if bubs:
        fig, ax = plt.subplots(2, 1, figsize=(7, 6.5), sharex=True)
        refs = next((b["summary"].get("references", {}) for _, b in bubs if b["summary"].get("references")), {})
        for m, b in bubs:
            s = b["series"]
            if "t" not in s:
                continue
            line, = ax[0].plot(s["t"], s["attached_volume"], lw=1.0, label=f"{m}: attached bubble")
            det = b["detachments"]
            if det and "t" in det and len(det["t"]):
                ax[0].plot(det["t"], det["volume"], "o", color=line.get_color(), label=f"{m}: detached")
            ax[1].plot(s["t"], s["gas_volume"], lw=1.0, color=line.get_color(), label=m)
        for k, v in refs.items():
            ax[0].axhline(v, ls=":", lw=0.8, color="k")
            ax[0].text(ax[0].get_xlim()[0], v, f" {k}", va="bottom", fontsize=7)
        ax[0].set_ylabel("volume")
        ax[1].set_ylabel("gas volume in the domain")
        ax[1].set_xlabel("t [s]")
        ax[0].legend(fontsize=8)
        fig.tight_layout()
        p = top / "compare_bubbles.png"
        fig.savefig(p, dpi=120)
        plt.close(fig)
        out.append(p)
    return out
