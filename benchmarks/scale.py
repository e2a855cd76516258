"""make bench-scale: the cost curve of the Exp 2 protocol past the paper's 32 objects and
81 predicates, on feature-level synthetic datasets (guided_exploration.synthetic.features).

Each distinct point of the config's axes (benchmarks/scale.yaml: objects at 80
predicates, predicates at 32 objects) runs in a fresh subprocess, so its peak is its
own: generate the dataset, write it and its similarity where the stages would (a
temporary folder), and run the budget protocol (params.yaml's protocol.exp2 with the
config's overrides) on every ``evaluate_every``-th test predicate, through the protocol
interface the stages call: contexts, surrogate, policies, evaluate, scores. Each point
records its wall-clock and CPU seconds (process tree) and its sampled peak memory
(benchmarks/measure.py); per axis, the growth exponent of each (the slope of log cost
against log size, scipy.stats.linregress, with its standard error) against the config's
target. The point with the most objects runs again on a dask.distributed LocalCluster
(joblib's dask backend); its decisions and scores must equal the local run's.

Writes reports/bench_scale.json and reports/figures/bench_scale.png. Exits 1 when a point
exceeds the memory ceiling or the Dask run differs.

    python benchmarks/scale.py [--config benchmarks/scale.yaml] [--out reports/bench_scale.json]"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd
import yaml
from measure import Phases, TreeMemory, machine, warm_up
from scipy.stats import linregress
from tqdm.auto import tqdm

from guided_exploration import datasets, protocols
from guided_exploration.common.io import write_json, write_parquet
from guided_exploration.common.parallel import n_jobs
from guided_exploration.embedding.similarity import similarity_table
from guided_exploration.protocols.budget import contexts as budget_contexts
from guided_exploration.protocols.budget import evaluate as budget_evaluate
from guided_exploration.protocols.budget import policies as budget_policies
from guided_exploration.protocols.budget import surrogate as budget_surrogate
from guided_exploration.synthetic import features as synthetic_features

ROOT = Path(__file__).resolve().parents[1]
NAME = "scale"
SIZE = {"objects": "n_objects", "predicates": "n_predicates"}
MEASURES = {"seconds": "wall-clock s", "cpu_seconds": "CPU s", "peak_memory_mib": "peak memory (MiB)"}


def points(config: dict) -> list[dict]:
    """The distinct points of the axes (a point on both axes runs once): n_objects,
    n_predicates and the axes it lies on."""
    out: dict[tuple[int, int], dict] = {}
    for axis, spec in config["axes"].items():
        for size in spec["sizes"]:
            sizes = {"n_objects": spec.get("n_objects"), "n_predicates": spec.get("n_predicates")} | {
                SIZE[axis]: int(size)
            }
            out.setdefault((sizes["n_objects"], sizes["n_predicates"]), sizes | {"axes": []})["axes"].append(axis)
    return list(out.values())


def label(point: dict) -> str:
    return f"{point['n_objects']} objects x {point['n_predicates']} predicates"


def protocol_params(config: dict, params: dict, predicates: list[str] | None) -> dict:
    """params for protocols.load: params.yaml's exp2 protocol and estimator section with
    the config's overrides, on the synthetic dataset."""
    overrides = dict(config["protocol"])
    estimators = overrides.pop("estimators") or params["estimator"]["names"]
    protocol = {
        **params["protocol"]["exp2"],
        **overrides,
        "dataset": NAME,
        "estimators": estimators,
        "predicates": predicates,
        "profiles": {},
    }
    return {
        "seed": config["seed"],
        "profile": "paper",
        "estimator": params["estimator"],
        "dataset": {NAME: {}},
        "protocol": {NAME: protocol},
    }


def run_point(config: dict, params: dict, point: dict, backend: str, tables: Path | None) -> dict:
    """One point in this process: generate, write where the stages read, run the protocol."""
    ds, similarity = synthetic_features.generate(
        point["n_objects"], point["n_predicates"], config["seed"], name=NAME, **config["generator"]
    )
    test = list(ds.predicates.loc[ds.predicates["test"], "predicate"])
    chosen = test[:: config["evaluate_every"]]
    # On Dask, joblib's n_jobs is the cluster's threads (n_jobs 1 would run in this process).
    jobs = config["dask"]["workers"] * config["dask"]["threads_per_worker"] if backend == "dask" else n_jobs()
    memory = TreeMemory(config["sample_seconds"])
    memory.start()
    with tempfile.TemporaryDirectory(prefix="bench-scale-") as tmp:
        os.chdir(tmp)
        datasets.write(ds, protocols.base.PROCESSED / NAME)
        write_parquet(
            similarity_table(similarity), protocols.base.PROCESSED / "embedding" / NAME / "similarity.parquet"
        )
        engine = protocols.load(NAME, protocol_params(config, params, chosen))
        with backend_of(backend, config["dask"], jobs) as started:
            phases = Phases(memory)
            contexts = phases.run("contexts", budget_contexts.run, engine, jobs)
            surrogate = phases.run("surrogate", budget_surrogate.run, engine, contexts)
            policies = phases.run("policies", budget_policies.run, engine, surrogate, jobs)
            decided = phases.run("evaluate", budget_evaluate.evaluate, engine.setup, policies, engine.spec, jobs)
            scores = phases.run("scores", budget_evaluate.scores, decided)
        os.chdir(ROOT)
    memory.stop()
    if tables is not None:
        write_parquet(decided, tables / "decisions.parquet")
        write_parquet(scores, tables / "scores.parquet")
    return point | {
        "backend": backend,
        "workers": jobs,
        "n_test_predicates": len(test),
        "n_evaluated_predicates": len(engine.setup.test),
        "n_known_predicates": len(engine.setup.known),
        "n_policies": len(policies),
        "n_decisions": len(decided),
        "backend_start_seconds": round(started["start_seconds"], 3),
        "dask_tasks": started["tasks"],
        "seconds": round(sum(phases.seconds.values()), 3),
        "cpu_seconds": round(sum(phases.cpu_seconds.values()), 3),
        "peak_memory_mib": round(max(phases.peak_mib.values()), 1),
        "phase_seconds": phases.seconds,
        "phase_cpu_seconds": phases.cpu_seconds,
        "phase_peak_memory_mib": phases.peak_mib,
    }


@contextlib.contextmanager
def backend_of(backend: str, dask: dict, jobs: int):
    """The joblib backend of a run: loky (its workers started outside the timings) or a
    dask LocalCluster; yields {"start_seconds", "tasks"}: the time it took to start, and a
    count of the tasks the Dask workers ran, filled in on exit (None for loky)."""
    start = time.perf_counter()
    started = {"tasks": None}
    with contextlib.ExitStack() as stack:
        if backend == "dask":
            import joblib
            from distributed import Client, LocalCluster, get_task_stream

            cluster = stack.enter_context(
                LocalCluster(
                    n_workers=dask["workers"],
                    threads_per_worker=dask["threads_per_worker"],
                    processes=True,
                    dashboard_address=None,
                )
            )
            client = stack.enter_context(Client(cluster))
            stack.enter_context(joblib.parallel_config(backend="dask"))
            # The stream gathers its records on exit, before this callback reads them.
            stack.callback(lambda: started.update(tasks=len(stream.data)))
            stream = stack.enter_context(get_task_stream(client))
        else:
            warm_up(jobs)
        started["start_seconds"] = time.perf_counter() - start
        yield started


def in_subprocess(config_path: Path, point: dict, backend: str, tables: Path | None) -> dict:
    """Run one point in a fresh interpreter; its measurements."""
    with tempfile.NamedTemporaryFile(suffix=".json") as result:
        command = [
            sys.executable,
            __file__,
            "--config",
            str(config_path),
            "--point",
            json.dumps(point),
            "--backend",
            backend,
            "--result",
            result.name,
        ]
        if tables is not None:
            command += ["--tables", str(tables)]
        if subprocess.run(command, cwd=ROOT).returncode != 0:
            raise SystemExit(f"error: the point {label(point)} ({backend}) failed (its output above)")
        return json.loads(Path(result.name).read_text())


def exponents(rows: list[dict], axis: str) -> dict:
    """Per measure: the slope of log measure against log size and its standard error."""
    size = np.log([r[SIZE[axis]] for r in rows])
    out = {}
    for measure in MEASURES:
        fit = linregress(size, np.log([r[measure] for r in rows]))
        out[measure] = {
            "exponent": round(float(fit.slope), 3),
            "stderr": round(float(fit.stderr), 3),
            "intercept": round(float(fit.intercept), 4),
        }
    return out


def same_tables(local: Path, remote: Path) -> dict:
    """Whether the local and Dask runs' decisions and scores are identical (row order aside)."""
    out = {}
    for name in ("decisions", "scores"):
        a, b = (pd.read_parquet(folder / f"{name}.parquet") for folder in (local, remote))
        keys = [c for c in ("estimator", "budget", "predicate", "repetition", "object") if c in a]
        a, b = (t.sort_values(keys, kind="stable", ignore_index=True) for t in (a, b))
        out[name] = bool(a.shape == b.shape and a.equals(b))
    return out


def figure(report: dict, path: Path) -> None:
    import matplotlib.pyplot as plt

    axes_names = list(report["axes"])
    fig, grid = plt.subplots(2, len(axes_names), figsize=(5.5 * len(axes_names), 8), squeeze=False)
    for column, axis in enumerate(axes_names):
        entry = report["axes"][axis]
        rows = entry["points"]
        size = np.array([r[SIZE[axis]] for r in rows], dtype=float)
        fixed = f"{rows[0]['n_predicates']} predicates" if axis == "objects" else f"{rows[0]['n_objects']} objects"
        for row, measures in enumerate((("seconds", "cpu_seconds"), ("peak_memory_mib",))):
            ax = grid[row, column]
            for measure, marker in zip(measures, "os"):
                fit = entry["exponents"][measure]
                ax.plot(size, [r[measure] for r in rows], marker, label=f"{MEASURES[measure]}")
                ax.plot(
                    size,
                    np.exp(fit["intercept"]) * size ** fit["exponent"],
                    "-",
                    color=ax.lines[-1].get_color(),
                    label=f"fit: exponent {fit['exponent']:.2f} ± {fit['stderr']:.2f}",
                )
            if row == 0:
                target = report["targets"][axis]["max_exponent"]
                anchor = rows[0]["cpu_seconds"]
                ax.plot(
                    size,
                    anchor * (size / size[0]) ** target,
                    ":",
                    color="grey",
                    label=f"target: exponent {target:g} (from the first CPU s)",
                )
            else:
                ax.axhline(
                    report["memory_ceiling_mib"],
                    ls="--",
                    color="red",
                    label=f"ceiling {report['memory_ceiling_mib']} MiB",
                )
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xticks(size, [f"{s:g}" for s in size])
            ax.minorticks_off()
            ax.set_xlabel(f"{axis} ({fixed})")
            ax.set_ylabel("seconds" if row == 0 else "MiB")
            ax.set_title(f"{'time' if row == 0 else 'memory'} vs {axis}")
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=8)
    fig.suptitle("Exp 2 protocol on synthetic datasets: cost by size (log-log)")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def table(report: dict) -> str:
    lines = [f"{'axis':<11}{'objects':>8}{'preds':>7}{'evald':>7}{'seconds':>10}{'CPU s':>10}{'peak MiB':>10}  ceiling"]
    for axis, entry in report["axes"].items():
        for r in entry["points"]:
            lines.append(
                f"{axis:<11}{r['n_objects']:>8}{r['n_predicates']:>7}{r['n_evaluated_predicates']:>7}{r['seconds']:>10.1f}"
                f"{r['cpu_seconds']:>10.1f}{r['peak_memory_mib']:>10.0f}  {'ok' if r['within_ceiling'] else 'EXCEEDED'}"
            )
        target = report["targets"][axis]
        fits = ", ".join(
            f"{MEASURES[m]} {f['exponent']:.2f} ± {f['stderr']:.2f}" for m, f in entry["exponents"].items()
        )
        lines.append(
            f"  {axis} exponents: {fits}; target <= {target['max_exponent']:g}: "
            f"{'met' if target['met'] else 'MISSED'} (wall), {'met' if target['met_cpu'] else 'MISSED'} (CPU)"
        )
    d = report["dask"]
    lines.append(
        f"dask at {d['point']}: {d['dask_seconds']:.1f} s ({d['dask_cpu_seconds']:.1f} CPU s, cluster start "
        f"{d['cluster_start_seconds']:.1f} s) vs local {d['local_seconds']:.1f} s ({d['local_cpu_seconds']:.1f} CPU "
        "s); "
        f"identical: {d['identical']}"
    )
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--config", default=str(ROOT / "benchmarks" / "scale.yaml"))
    parser.add_argument("--params", default=str(ROOT / "params.yaml"))
    parser.add_argument("--out", default=str(ROOT / "reports" / "bench_scale.json"))
    parser.add_argument("--figure", default=str(ROOT / "reports" / "figures" / "bench_scale.png"))
    parser.add_argument("--point", help=argparse.SUPPRESS)  # one point, in a subprocess
    parser.add_argument("--backend", default="loky", help=argparse.SUPPRESS)
    parser.add_argument("--result", help=argparse.SUPPRESS)
    parser.add_argument("--tables", help=argparse.SUPPRESS)
    args = parser.parse_args()
    config_path = Path(args.config).resolve()
    config = yaml.safe_load(config_path.read_text())
    params = yaml.safe_load(Path(args.params).read_text())
    if args.point:
        result = run_point(
            config, params, json.loads(args.point), args.backend, Path(args.tables) if args.tables else None
        )
        Path(args.result).write_text(json.dumps(result))
        return 0

    report: dict = {"machine": machine(), "workers": n_jobs(), "config": config}
    report["machine"]["load_average_1min"] = {"start": round(os.getloadavg()[0], 2)}
    ceiling = config["memory_ceiling_mib"]
    todo = points(config)
    largest = max(todo, key=lambda p: (p["n_objects"], p["n_predicates"]))
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench-scale-tables-") as tmp:
        local, remote = Path(tmp, "loky"), Path(tmp, "dask")
        local.mkdir()
        remote.mkdir()
        bar = tqdm(todo, desc="bench-scale points", unit="point")
        for point in bar:
            bar.set_postfix_str(label(point))
            rows.append(in_subprocess(config_path, point, "loky", local if point == largest else None))
        bar.close()
        print(f"[bench-scale] {label(largest)} on a dask LocalCluster ...", file=sys.stderr, flush=True)
        on_dask = in_subprocess(config_path, largest, "dask", remote)
        identical = same_tables(local, remote)
    for row in rows + [on_dask]:
        row["within_ceiling"] = row["peak_memory_mib"] <= ceiling
    on_local = rows[todo.index(largest)]
    report["points"] = rows
    report["memory_ceiling_mib"] = ceiling
    report["axes"], report["targets"] = {}, {}
    for axis in config["axes"]:
        mine = [r for r in rows if axis in r["axes"]]
        fits = exponents(mine, axis)
        report["axes"][axis] = {"points": mine, "exponents": fits}
        target = float(config["targets"][axis])
        report["targets"][axis] = {
            "max_exponent": target,
            "met": fits["seconds"]["exponent"] <= target,
            "met_cpu": fits["cpu_seconds"]["exponent"] <= target,
        }
    report["dask"] = {
        "point": label(largest),
        "workers": config["dask"]["workers"],
        "threads_per_worker": config["dask"]["threads_per_worker"],
        "local_seconds": on_local["seconds"],
        "local_cpu_seconds": on_local["cpu_seconds"],
        "dask_seconds": on_dask["seconds"],
        "dask_cpu_seconds": on_dask["cpu_seconds"],
        "dask_peak_memory_mib": on_dask["peak_memory_mib"],
        "cluster_start_seconds": on_dask["backend_start_seconds"],
        "dask_tasks": on_dask["dask_tasks"],
        "dask_phase_seconds": on_dask["phase_seconds"],
        "identical_tables": identical,
        "identical": all(identical.values()),
    }
    report["memory"] = {
        "measured": f"peak_memory_mib: the largest sum of RSS over a point's process and its descendants (workers), "
        f"sampled every {config['sample_seconds']} s during the protocol (benchmarks/measure.py)",
        "within_ceiling": all(r["within_ceiling"] for r in rows + [on_dask]),
    }
    report["machine"]["load_average_1min"]["end"] = round(os.getloadavg()[0], 2)
    out = Path(args.out)
    write_json(report, out)
    figure(report, Path(args.figure))
    print(table(report))
    print(f"\nwritten: {out}, {args.figure}")
    failed = 0
    for row in rows + [on_dask]:
        if not row["within_ceiling"]:
            print(
                f"error: {label(row)} ({row['backend']}) peaked at {row['peak_memory_mib']:.0f} MiB, over the "
                "ceiling of "
                f"{ceiling} MiB (memory_ceiling_mib in {config_path.name})",
                file=sys.stderr,
            )
            failed = 1
    if not report["dask"]["identical"]:
        print(
            f"error: the Dask run's tables differ from the local run's at {label(largest)}: {identical}",
            file=sys.stderr,
        )
        failed = 1
    return failed


if __name__ == "__main__":
    sys.exit(main())
