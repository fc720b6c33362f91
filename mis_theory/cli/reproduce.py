"""``mis-theory reproduce``: the published experiments and the ablation that explains the gaps.

Example::

    mis-theory reproduce --out runs/reproduce --jobs 2

runs (issue 11)

* **LQG ablation** (seed Sec. 5.2, Fig. 5.1; K = 100, sigma = 0.15, T = 5000, 30 runs):
  the ``public-code`` preset, then every factor of
  :data:`mis_theory.experiments.lqg.PUBLIC_CODE_FACTORS` switched alone to its ``theory``
  value, then all of them (``theory``), plus one extra row, ``public-code`` with the public
  code's truncation threshold (``threshold_delta="constant"``); OPTIMIST, UCB1 and GP-UCB in
  every row.  Runs whose agent is not affected by a factor are computed once and shared by
  the rows (UCB1 depends only on ``ucb1_schedule`` and ``start_state``, GP-UCB on
  ``gpucb_model`` and ``start_state``, OPTIMIST on the other factors): the results are the
  same bit for bit, since a run depends only on the agent's options, the seed and the run
  index (common random numbers).
* **Mountain Car** (seed Sec. 5.3, Fig. 5.6; 5 runs): OPTIMIST2 under ``public-code``, each of
  its three factors switched alone, and ``theory``; PGPE (learning rate 3) and PB-POIS once.

It writes ``DIR/ablation.md`` (the tables to paste, with the commands), ``DIR/summary.json``
(every number), ``DIR/figures/*.png`` and per-run checkpoints under ``DIR/runs`` (re-running
resumes).  ``--rates`` instead measures the regret growth exponents (log-log slope of the
mean regret against T, bootstrap CI over runs) next to the theorems' exponents and writes
``DIR/rates.md`` and ``DIR/rates.json``.

Regret: ``exact`` is :math:`\\sum_t (\\mu^* - \\mu(x_t))` from the exact arm means (given the
run's start state under ``start_state="per-run"``); ``paper`` is the paper's measure, the
realised payoffs against the best arm's mean.  Both are in the paper's payoff units.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from mis_theory.cli.common import CLIError, emit_json, integer, jsonable

__all__ = [
    "PAPER_LQG",
    "ablation_rows",
    "agent_key_options",
    "register",
    "run",
    "run_lqg_ablation",
    "run_mc_ablation",
    "run_rates",
]

#: Seed Fig. 5.1 (30 runs, T = 5000): final regret, mean +- 95% half-width.
PAPER_LQG: dict[str, tuple[float, float]] = {
    "optimist": (414.0, 94.0),
    "ucb1": (657.0, 135.0),
    "gpucb": (138.0, 73.0),
}
LQG_AGENTS = ("optimist", "ucb1", "gpucb")
#: factors each LQG agent depends on (the others do not touch it)
RELEVANT: dict[str, tuple[str, ...]] = {
    "optimist": ("bonus_constant", "f_norm", "start_state", "threshold_delta"),
    "ucb1": ("ucb1_schedule", "start_state"),
    "gpucb": ("gpucb_model", "start_state"),
}
MC_AGENTS = ("optimist2", "pgpe", "pbpois")


def register(subparsers: Any) -> argparse.ArgumentParser:
    """Add the ``reproduce`` sub-command.

    Examples
    --------
    >>> import argparse
    >>> sub = argparse.ArgumentParser(prog="mis-theory").add_subparsers()
    >>> register(sub).prog
    'mis-theory reproduce'
    """
    p = subparsers.add_parser(
        "reproduce",
        help="the seed's LQG and Mountain Car experiments, public-code vs theory ablation",
        description=(
            "Runs the LQG ablation (public-code preset, each factor switched to theory, "
            "theory; OPTIMIST, UCB1, GP-UCB) and the Mountain Car table, and writes "
            "ablation.md, summary.json and figures. --rates measures regret exponents instead."
        ),
    )
    p.add_argument("--out", default=None, help="output directory (required)")
    p.add_argument("--runs", type=integer(minimum=2, maximum=10_000), default=30,
                   help="LQG runs per configuration (default 30, as the paper)")  # fmt: skip
    p.add_argument("--horizon", type=integer(minimum=2, maximum=10**7), default=5000,
                   help="LQG pulls per run (default 5000)")  # fmt: skip
    p.add_argument("--mc-runs", type=integer(minimum=0, maximum=10_000), default=5,
                   help="Mountain Car runs (default 5, as the paper; 0 skips it)")  # fmt: skip
    p.add_argument("--mc-horizon", type=integer(minimum=2, maximum=10**7), default=5000,
                   help="Mountain Car episodes per run (default 5000)")  # fmt: skip
    p.add_argument("--seed", type=integer(minimum=0, maximum=2**63 - 1), default=0)
    p.add_argument("--jobs", type=integer(minimum=-1, maximum=1024), default=2,
                   help="worker processes (default 2; -1 = all cores)")  # fmt: skip
    p.add_argument("--rates", action="store_true",
                   help="measure the regret growth exponents instead of the ablation")  # fmt: skip
    p.add_argument("--rate-horizon", type=integer(minimum=100, maximum=10**7), default=20000,
                   help="T of the OPTIMIST rate runs (default 20000; UCB1/GP-UCB: 50000)")  # fmt: skip
    p.add_argument("--rate-runs", type=integer(minimum=2, maximum=10_000), default=10,
                   help="runs per agent for --rates (default 10)")  # fmt: skip
    p.add_argument("--rate-kappa", type=float, default=3.0,
                   help="OPTIMIST2 kappa for --rates (default 3)")  # fmt: skip
    p.add_argument("--rate-horizon-optimist2", type=integer(minimum=100, maximum=10**7),
                   default=8000, help="T of the OPTIMIST2 rate runs (default 8000)")  # fmt: skip
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.add_argument("--json", action="store_true", help="print one JSON summary on stdout")
    p.set_defaults(func=run)
    return p


# ==========================================================================================
# configurations
# ==========================================================================================
def ablation_rows() -> list[tuple[str, dict[str, str]]]:
    """``(label, factor values)`` of the LQG ablation, in table order.

    Examples
    --------
    >>> rows = ablation_rows()
    >>> [label for label, _ in rows][:2]
    ['public-code', 'public-code, bonus_constant -> theorem']
    >>> len(rows)
    8
    """
    from mis_theory.experiments.lqg import FACTORS, PUBLIC_CODE_FACTORS, preset_options

    rows = [("public-code", preset_options("public-code"))]
    for factor in PUBLIC_CODE_FACTORS:
        theory_value = FACTORS[factor][0]
        rows.append(
            (
                f"public-code, {factor} -> {theory_value}",
                preset_options("public-code", **{factor: theory_value}),
            )
        )
    rows.append(("theory (all switched)", preset_options("theory")))
    rows.append(
        (
            "public-code + public threshold (extra)",
            preset_options("public-code", threshold_delta="constant"),
        )
    )
    return rows


def agent_key_options(agent: str, options: dict[str, str]) -> tuple[tuple[str, str], ...]:
    """The factor values ``agent`` depends on (the key under which its runs are shared).

    Examples
    --------
    >>> agent_key_options("ucb1", {"ucb1_schedule": "seed", "start_state": "per-run",
    ...                            "f_norm": "known"})
    (('ucb1_schedule', 'seed'), ('start_state', 'per-run'))
    """
    return tuple((k, options[k]) for k in RELEVANT[agent])


def _lqg_config(horizon: int, options: dict[str, str]) -> Any:
    from mis_theory.experiments.lqg import lqg_config

    return lqg_config(
        horizon=horizon,
        bonus_constant=options["bonus_constant"],
        f_norm=options["f_norm"],
        start_state=options["start_state"],
        ucb1_schedule=options["ucb1_schedule"],
        gpucb_model=options["gpucb_model"],
        threshold_delta=options["threshold_delta"],
    )


def _tag(agent: str, key: tuple[tuple[str, str], ...]) -> str:
    text = agent + ";" + ";".join(f"{k}={v}" for k, v in key)
    return f"{agent}-{hashlib.sha1(text.encode()).hexdigest()[:10]}"


def _ci(values: np.ndarray) -> dict[str, Any]:
    from mis_theory.experiments import summarize

    return dict(summarize(np.asarray(values, dtype=np.float64)))


def _fmt_ci(block: dict[str, Any], digits: int = 1) -> str:
    ci = block.get("ci95")
    if not ci:
        return f"{block['mean']:.{digits}f}"
    return f"{block['mean']:.{digits}f} [{ci[0]:.{digits}f}, {ci[1]:.{digits}f}]"


def _log(quiet: bool, text: str) -> None:
    if not quiet:
        print(text, file=sys.stderr, flush=True)


# ==========================================================================================
# LQG
# ==========================================================================================
def run_lqg_ablation(
    out: Path, *, runs: int, horizon: int, seed: int, jobs: int, quiet: bool = True
) -> dict[str, Any]:
    """Run (or resume) every distinct agent configuration of :func:`ablation_rows`.

    Returns ``{"rows": [...], "cache": {...}}``: per row of the table and agent, the final
    exact regret, the paper measure and the regret against the constant 1 (mean, std and
    95% CI over runs), and the UCB1 - OPTIMIST margins paired by run; ``cache`` holds the
    per-run values of every distinct agent configuration (shared by the rows that do not
    change it).

    Examples
    --------
    A two-run, 30-pull version of the table (the real one: ``mis-theory reproduce``):

    >>> import tempfile
    >>> from pathlib import Path
    >>> lqg = run_lqg_ablation(Path(tempfile.mkdtemp()), runs=2, horizon=30, seed=0, jobs=1)
    >>> [row["label"] for row in lqg["rows"]][:2]
    ['public-code', 'public-code, bonus_constant -> theorem']
    >>> first = lqg["rows"][0]
    >>> sorted(first["agents"]), first["agents"]["optimist"]["exact"]["n"]
    (['gpucb', 'optimist', 'ucb1'], 2)
    >>> len(lqg["cache"]) < 3 * len(lqg["rows"])  # rows share the runs of unchanged agents
    True
    """
    from mis_theory.experiments import run_experiment
    from mis_theory.experiments.lqg import paper_regret

    rows = ablation_rows()
    cache: dict[str, dict[str, Any]] = {}
    for label, options in rows:
        for agent in LQG_AGENTS:
            if label.endswith("(extra)") and agent != "optimist":
                continue
            key = agent_key_options(agent, options)
            tag = _tag(agent, key)
            if tag in cache:
                continue
            started = time.perf_counter()
            config = _lqg_config(horizon, options)
            result = run_experiment(
                config,
                [agent],
                runs=runs,
                seed=seed,
                out_dir=out / "runs" / tag,
                jobs=jobs,
                progress=False,
                validate=False,
            )
            exact = result.regret(agent)
            paper = paper_regret(result, agent)
            cache[tag] = {
                "agent": agent,
                "options": dict(key),
                "exact_final": exact[:, -1],
                "paper_final": paper[:, -1],
                # regret against the constant 1 (the payoff bound) with realised payoffs
                "one_final": np.array(
                    [float(np.sum(1.0 - np.asarray(r.payoffs))) for r in result.records[agent]]
                ),
                "exact_mean_curve": exact.mean(axis=0),
                "paper_mean_curve": paper.mean(axis=0),
                "s0": [
                    float(r.extras["s0"][0]) if "s0" in r.extras else None
                    for r in result.records[agent]
                ],
                "wall_s": time.perf_counter() - started,
            }
            _log(quiet, f"  {label}: {agent} done in {cache[tag]['wall_s']:.1f} s")
    table = []
    for label, options in rows:
        entry: dict[str, Any] = {"label": label, "factors": options, "agents": {}}
        for agent in LQG_AGENTS:
            if label.endswith("(extra)") and agent != "optimist":
                continue
            c = cache[_tag(agent, agent_key_options(agent, options))]
            entry["agents"][agent] = {
                "tag": _tag(agent, agent_key_options(agent, options)),
                "exact": _ci(c["exact_final"]),
                "paper": _ci(c["paper_final"]),
                "against_one": _ci(c["one_final"]),
            }
        if "ucb1" in entry["agents"]:
            o = cache[entry["agents"]["optimist"]["tag"]]
            u = cache[entry["agents"]["ucb1"]["tag"]]
            # runs r of both agents share the environment stream r: paired differences
            entry["margin_exact"] = _ci(u["exact_final"] - o["exact_final"])
            entry["margin_paper"] = _ci(u["paper_final"] - o["paper_final"])
            entry["margin_against_one"] = _ci(u["one_final"] - o["one_final"])
            entry["relative_margin_exact"] = float(
                1.0 - np.mean(o["exact_final"]) / np.mean(u["exact_final"])
            )
        table.append(entry)
    return {"rows": table, "cache": cache}


def _moves(lqg: dict[str, Any]) -> list[dict[str, Any]]:
    """Per factor: how switching it alone moves each agent and the margin (paired by run)."""
    cache = lqg["cache"]
    base = lqg["rows"][0]
    out = []
    for row in lqg["rows"][1:]:
        entry: dict[str, Any] = {"label": row["label"], "agents": {}}
        for agent, block in row["agents"].items():
            if block["tag"] == base["agents"][agent]["tag"]:
                continue  # the agent does not depend on the switched factor: the same runs
            a = cache[block["tag"]]["exact_final"]
            b = cache[base["agents"][agent]["tag"]]["exact_final"]
            entry["agents"][agent] = _ci(a - b)
        if "margin_exact" in row:
            o = cache[row["agents"]["optimist"]["tag"]]["exact_final"]
            u = cache[row["agents"]["ucb1"]["tag"]]["exact_final"]
            o0 = cache[base["agents"]["optimist"]["tag"]]["exact_final"]
            u0 = cache[base["agents"]["ucb1"]["tag"]]["exact_final"]
            entry["margin"] = _ci((u - o) - (u0 - o0))
        out.append(entry)
    return out


def _paper_verdict(block: dict[str, Any], paper: tuple[float, float]) -> str:
    ci = block.get("ci95") or [block["mean"], block["mean"]]
    lo, hi = paper[0] - paper[1], paper[0] + paper[1]
    inside = ci[0] <= paper[0] <= ci[1]
    overlap = ci[0] <= hi and lo <= ci[1]
    if inside:
        return "yes (paper mean inside our CI)"
    return "intervals overlap, paper mean outside our CI" if overlap else "no (disjoint)"


# ==========================================================================================
# Mountain Car
# ==========================================================================================
def run_mc_ablation(
    out: Path, *, runs: int, horizon: int, seed: int, jobs: int, quiet: bool = True
) -> dict[str, Any]:
    """OPTIMIST2 under public-code, each factor switched alone, theory; PGPE and PB-POIS once.

    Returns ``{"rows": [...], "baselines": {...}, "runs": ..., "horizon": ...}``: per row the
    factor values and OPTIMIST2's average return (all episodes and the last 10%) next to the
    seed's reported value (Table 5.3); ``baselines`` the same for PGPE and PB-POIS.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> mc = run_mc_ablation(Path(tempfile.mkdtemp()), runs=1, horizon=2, seed=0, jobs=1)
    >>> mc["rows"][0]["label"], mc["rows"][-1]["label"], sorted(mc["baselines"])
    ('public-code', 'theory (all switched)', ['pbpois', 'pgpe'])
    >>> sorted(mc["rows"][0]["optimist2"])[:2]
    ['average_return', 'average_return_last_10pct']
    """
    from mis_theory.cli.mountain_car import (
        MC_FACTORS,
        MC_PRESETS,
        SEED_REPORTED_MC,
        control_config,
        control_summary,
    )
    from mis_theory.experiments import run_experiment
    from mis_theory.tasks.mountain_car import SEED_MEAN_BOX, SEED_STD

    lo = [b[0] for b in SEED_MEAN_BOX]
    hi = [b[1] for b in SEED_MEAN_BOX]
    rows = [("public-code", dict(MC_PRESETS["public-code"]))]
    for factor, (theory_value, _) in MC_FACTORS.items():
        rows.append(
            (f"public-code, {factor} -> {theory_value}",
             {**MC_PRESETS["public-code"], factor: theory_value})
        )  # fmt: skip
    rows.append(("theory (all switched)", dict(MC_PRESETS["theory"])))

    def config(options: dict[str, str]) -> Any:
        return control_config(
            "mountain-car", task="mountain_car", task_kwargs={"action_cost": 0.1}, lo=lo, hi=hi,
            std=list(SEED_STD), horizon=horizon, kappa=3.0, delta=0.2, eps=1.0, pgpe_lr=3.0,
            batch_size=10, pbpois_delta=0.4, hoo_nu1=1.0, optimist_options=options,
        )  # fmt: skip

    table = []
    for label, options in rows:
        started = time.perf_counter()
        tag = (
            "mc-optimist2-"
            + hashlib.sha1(json.dumps(options, sort_keys=True).encode()).hexdigest()[:10]
        )
        res = run_experiment(config(options), ["optimist2"], runs=runs, seed=seed,
                             out_dir=out / "runs" / tag, jobs=jobs, progress=False,
                             validate=False)  # fmt: skip
        summ = control_summary(res, SEED_REPORTED_MC)["optimist2"]
        table.append({"label": label, "factors": options, "optimist2": summ,
                      "wall_s": time.perf_counter() - started})  # fmt: skip
        _log(quiet, f"  Mountain Car {label}: {time.perf_counter() - started:.1f} s")
    started = time.perf_counter()
    res = run_experiment(config(dict(MC_PRESETS["theory"])), ["pgpe", "pbpois"], runs=runs,
                         seed=seed, out_dir=out / "runs" / "mc-baselines", jobs=jobs,
                         progress=False, validate=False)  # fmt: skip
    baselines = control_summary(res, SEED_REPORTED_MC)
    _log(quiet, f"  Mountain Car PGPE, PB-POIS: {time.perf_counter() - started:.1f} s")
    return {"rows": table, "baselines": baselines, "runs": runs, "horizon": horizon}


# ==========================================================================================
# tables, figures
# ==========================================================================================
def ablation_markdown(summary: dict[str, Any]) -> str:
    """The markdown tables of ``ablation.md`` (regenerable from ``summary.json``)."""
    lqg = summary["lqg"]
    runs, horizon = summary["runs"], summary["horizon"]
    cmd = (
        f"mis-theory reproduce --out DIR --runs {runs} --horizon {horizon} --seed {summary['seed']}"
    )
    lines = [
        f"### LQG ablation (seed Sec. 5.2, Fig. 5.1): K = 100, sigma = 0.15, T = {horizon}, "
        f"{runs} runs, delta = 0.2",
        "",
        f"`{cmd}` (wall time {summary['wall_time_s']:.0f} s with --jobs {summary['jobs']})",
        "",
        "Final regret, exact (sum of mu* - mu(x_t), exact arm means; mean [95% CI]). "
        "Margin = UCB1 - OPTIMIST, paired by run.",
        "",
        "| configuration | OPTIMIST | UCB1 | GP-UCB | margin UCB1 - OPTIMIST | relative margin |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for row in lqg["rows"]:
        ag = row["agents"]
        cells = [_fmt_ci(ag[a]["exact"]) if a in ag else "(as public-code)" for a in LQG_AGENTS]
        margin = _fmt_ci(row["margin_exact"]) if "margin_exact" in row else "-"
        rel = (
            f"{100 * row['relative_margin_exact']:.0f}%" if "relative_margin_exact" in row else "-"
        )
        lines.append(f"| {row['label']} | {' | '.join(cells)} | {margin} | {rel} |")
    lines.append("| paper (Fig. 5.1, 30 runs) | 414 +- 94 | 657 +- 135 | 138 +- 73 | 243 | 37% |")
    lines += [
        "",
        "The paper's measure (realised payoffs against the best arm's mean), same runs:",
        "",
        "| configuration | OPTIMIST | UCB1 | GP-UCB | margin UCB1 - OPTIMIST |",
        "| --- | --- | --- | --- | --- |",
    ]
    for row in lqg["rows"]:
        ag = row["agents"]
        cells = [_fmt_ci(ag[a]["paper"]) if a in ag else "(as public-code)" for a in LQG_AGENTS]
        margin = _fmt_ci(row["margin_paper"]) if "margin_paper" in row else "-"
        lines.append(f"| {row['label']} | {' | '.join(cells)} | {margin} |")
    lines += [
        "",
        "How much each switch moves the final exact regret (switched minus public-code, "
        "paired by run, mean [95% CI]):",
        "",
        "| switch | OPTIMIST | UCB1 | GP-UCB | margin UCB1 - OPTIMIST |",
        "| --- | --- | --- | --- | --- |",
    ]
    for mv in summary["moves"]:
        ag = mv["agents"]
        cells = [_fmt_ci(ag[a]) if a in ag else "0 (same runs)" for a in LQG_AGENTS]
        margin = _fmt_ci(mv["margin"]) if "margin" in mv else "-"
        lines.append(f"| {mv['label']} | {' | '.join(cells)} | {margin} |")
    if all("against_one" in b for b in lqg["rows"][0]["agents"].values()):
        lines += [
            "",
            "Regret against the constant 1 (the payoff bound), realised payoffs: "
            "sum_t (1 - f_t), same runs:",
            "",
            "| configuration | OPTIMIST | UCB1 | GP-UCB | margin UCB1 - OPTIMIST |",
            "| --- | --- | --- | --- | --- |",
        ]
        for row in lqg["rows"]:
            ag = row["agents"]
            cells = [
                _fmt_ci(ag[a]["against_one"]) if a in ag else "(as public-code)" for a in LQG_AGENTS
            ]
            margin = _fmt_ci(row["margin_against_one"]) if "margin_against_one" in row else "-"
            lines.append(f"| {row['label']} | {' | '.join(cells)} | {margin} |")
    rows_by_label = {r["label"]: r for r in lqg["rows"]}
    measures = [("exact", "exact regret"), ("paper", "paper measure")]
    if "against_one" in lqg["rows"][0]["agents"]["optimist"]:
        measures.append(("against_one", "against 1"))
    for label in ("public-code", "public-code, ucb1_schedule -> auer"):
        pc = rows_by_label[label]["agents"]
        lines += ["", f"Paper's numbers (Fig. 5.1) against `{label}`:", ""]
        for a in LQG_AGENTS:
            parts = [
                f"{name} {_fmt_ci(pc[a][key])}: {_paper_verdict(pc[a][key], PAPER_LQG[a])}"
                for key, name in measures
            ]
            lines.append(
                f"- {a} (paper {PAPER_LQG[a][0]:.0f} +- {PAPER_LQG[a][1]:.0f}): " + "; ".join(parts)
            )
    mc = summary.get("mc")
    if mc:
        lines += [
            "",
            f"### Continuous Mountain Car (seed Sec. 5.3, Fig. 5.6): {mc['runs']} runs, "
            f"T = {mc['horizon']}, kappa = 3, delta = 0.2",
            "",
            f"`mis-theory reproduce --out DIR --mc-runs {mc['runs']} --mc-horizon {mc['horizon']}`",
            "",
            "Average return over all episodes (mean [95% CI]) and over the last 10%:",
            "",
            "| configuration | OPTIMIST2 | last 10% | paper |",
            "| --- | --- | --- | --- |",
        ]
        for row in mc["rows"]:
            s = row["optimist2"]
            lines.append(
                f"| {row['label']} | {_fmt_ci(s['average_return'])} | "
                f"{s['average_return_last_10pct']['mean']:.1f} | 68.6 +- 1.4 |"
            )
        for agent, name, ref in (("pgpe", "PGPE (lr 3)", "88.0 +- 2.7"),
                                 ("pbpois", "PB-POIS", "81.0 +- 7.2")):  # fmt: skip
            s = mc["baselines"][agent]
            lines.append(
                f"| {name} (not affected by the presets) | {_fmt_ci(s['average_return'])} | "
                f"{s['average_return_last_10pct']['mean']:.1f} | {ref} |"
            )
    return "\n".join(lines) + "\n"


def _figures(summary: dict[str, Any], lqg: dict[str, Any], out: Path) -> dict[str, str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig_dir = out / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    paths: dict[str, str] = {}
    rows = [r for r in lqg["rows"] if not r["label"].endswith("(extra)")]
    fig, ax = plt.subplots(figsize=(8, 4.2))
    width = 0.27
    x = np.arange(len(rows))
    for i, agent in enumerate(LQG_AGENTS):
        means = [r["agents"][agent]["exact"]["mean"] for r in rows]
        errs = [
            r["agents"][agent]["exact"]["mean"] - (r["agents"][agent]["exact"]["ci95"] or [0])[0]
            for r in rows
        ]
        ax.bar(x + (i - 1) * width, means, width, yerr=errs, label=agent, capsize=2)
        ax.axhline(PAPER_LQG[agent][0], color=f"C{i}", ls=":", lw=1)
    ax.set_xticks(x)
    ax.set_xticklabels([r["label"].replace("public-code, ", "") for r in rows], rotation=25,
                       ha="right", fontsize=7)  # fmt: skip
    ax.set_ylabel(f"final regret at T = {summary['horizon']} (payoff units)")
    ax.set_title("LQG ablation (dotted: the paper's Fig. 5.1 means)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    paths["ablation"] = str(fig_dir / "ablation.png")
    fig.savefig(paths["ablation"], dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for ax, row in zip(axes, (lqg["rows"][0], rows[-1]), strict=True):
        for i, agent in enumerate(LQG_AGENTS):
            c = lqg["cache"][row["agents"][agent]["tag"]]
            t = np.arange(1, c["exact_mean_curve"].size + 1)
            ax.plot(t, c["exact_mean_curve"], color=f"C{i}", label=f"{agent}: exact regret")
            ax.plot(t, c["paper_mean_curve"], "--", color=f"C{i}",
                    label=f"{agent}: paper measure (realised payoffs)")  # fmt: skip
        ax.set_title(row["label"])
        ax.set_xlabel("t")
    axes[0].set_ylabel("mean cumulative regret")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    paths["curves"] = str(fig_dir / "regret_curves.png")
    fig.savefig(paths["curves"], dpi=110)
    plt.close(fig)
    return paths


# ==========================================================================================
# regret rates
# ==========================================================================================
def _bootstrap_slope(
    curves: np.ndarray, lo_frac: float, rng: np.random.Generator, n_boot: int = 2000
) -> dict[str, Any]:
    """Least-squares slope of log mean R(t) on log t over ``t in [lo_frac T, T]`` (40
    geometric points), with a percentile bootstrap 95% CI over runs."""
    T = curves.shape[1]
    ts = np.unique(np.geomspace(max(2, int(lo_frac * T)), T, 40).astype(int)) - 1
    lt = np.log(ts + 1.0)

    def slope(c: np.ndarray) -> float:
        m = c.mean(axis=0)[ts]
        m = np.maximum(m, 1e-12)
        return float(np.polyfit(lt, np.log(m), 1)[0])

    point = slope(curves)
    n = curves.shape[0]
    boots = np.array([slope(curves[rng.integers(0, n, n)]) for _ in range(n_boot)])
    per_run = []
    for c in curves:
        v = np.maximum(c[ts], 1e-12)
        per_run.append(float(np.polyfit(lt, np.log(v), 1)[0]))
    return {
        "slope": point,
        "ci95": [float(np.quantile(boots, 0.025)), float(np.quantile(boots, 0.975))],
        "t_range": [int(ts[0] + 1), int(ts[-1] + 1)],
        "per_run_slopes": per_run,
        "runs": int(n),
    }


def _bound_slope(fn: Any, t_lo: float, t_hi: float) -> float:
    a, b = float(fn(t_lo)), float(fn(t_hi))
    return (math.log(b) - math.log(a)) / (math.log(t_hi) - math.log(t_lo))


def theorem_entry(agent: str, entry: dict[str, Any], eps: float = 1.0) -> dict[str, Any]:
    """Add the theorem's exponent and the verdict to a rate ``entry`` (``slope``, ``ci95``,
    ``t_range``; ``kappa`` for OPTIMIST2, whose box constants are those of the LQG 5.2.2 box).

    The exponent of T in a bound is computed from :mod:`mis_theory.bounds` as the bound's
    log-log slope at T = 1e280..1e300, where its log factors no longer matter (to 1e-3).
    """
    from mis_theory.bounds import regret_bound_discrete, regret_bound_discretized

    entry = dict(entry)
    if agent == "optimist":

        def bound1(t: float) -> float:
            # v_eps overflows float64 here; the exponent does not depend on it: v = 1
            return float(regret_bound_discrete(t, 100, 0.2, eps, 1.0, 1.0))

        entry["theorem"] = "4.4.1"
        entry["theorem_exponent"] = _bound_slope(bound1, 1e280, 1e300)
        entry["theorem_exponent_formula"] = "1 / (1 + eps)"
        entry["bound_local_slope_over_measured_range"] = _bound_slope(
            bound1, entry["t_range"][0], entry["t_range"][1]
        )
    elif agent == "optimist2":
        kappa = float(entry["kappa"])

        def bound(t: float) -> float:
            # d = 2 (mean and log-std); the constants (v_eps, L, D) do not change the exponent
            return float(regret_bound_discretized(t, 2, kappa, 0.2, eps, 1.0, 1.0, 1.0, 1.0))

        entry["theorem"] = "4.4.3"
        entry["theorem_exponent"] = _bound_slope(bound, 1e280, 1e300)
        entry["theorem_exponent_formula"] = "max(1 - 1/kappa, 1/(1 + eps))"
    elif agent == "ucb1":
        entry["theorem"] = "Auer et al. 2002: O(log T)"
        # the log-log slope of c log t over the same window: about 1 / log t
        ts = np.geomspace(entry["t_range"][0], entry["t_range"][1], 40)
        entry["theorem_exponent"] = float(np.polyfit(np.log(ts), np.log(np.log(ts)), 1)[0])
    else:
        entry["theorem"] = "none applies (the payoff is not a GP sample, seed Sec. 5.2)"
        entry["theorem_exponent"] = None
    lo, hi = entry["ci95"]
    exp_ = entry["theorem_exponent"]
    if exp_ is None:
        entry["verdict"] = "no theorem exponent"
    elif hi <= exp_ or lo <= exp_ <= hi:
        entry["verdict"] = "consistent (slope at or below the exponent)"
    else:
        entry["verdict"] = (
            "slope above the exponent: the asymptotic rate is not reached at this T "
            "(the bound itself is not violated)"
        )
    return entry


def run_rates(
    out: Path, args: argparse.Namespace, agents: tuple[str, ...] | None = None
) -> dict[str, Any]:
    """Regret exponents of OPTIMIST, UCB1, GP-UCB (K = 100) and OPTIMIST2 (d = 2).

    ``args`` carries the ``reproduce`` options (``rate_horizon``, ``rate_runs``,
    ``rate_horizon_optimist2``, ``rate_kappa``, ``seed``, ``jobs``, ``quiet``); UCB1 and
    GP-UCB run at least 50,000 pulls. ``agents`` restricts the measurement (default: all
    four). Each entry has the measured slope with its bootstrap 95% CI, the theorem's
    exponent (:func:`theorem_entry`) and the verdict.

    Examples
    --------
    >>> import argparse, tempfile
    >>> from pathlib import Path
    >>> args = argparse.Namespace(rate_horizon=300, rate_runs=3, rate_horizon_optimist2=300,
    ...                           rate_kappa=3.0, seed=0, jobs=1, quiet=True)
    >>> rates = run_rates(Path(tempfile.mkdtemp()), args, agents=("optimist",))
    >>> entry = rates["agents"]["optimist"]
    >>> entry["T"], entry["theorem"], round(entry["theorem_exponent"], 3)
    (300, '4.4.1', 0.5)
    >>> entry["ci95"][0] <= entry["slope"] <= entry["ci95"][1]
    True
    """
    from mis_theory.experiments import run_experiment
    from mis_theory.experiments.lqg import lqg_config

    rng = np.random.default_rng(args.seed + 7)
    eps = 1.0
    res: dict[str, Any] = {"eps": eps, "agents": {}}
    plan = [
        ("optimist", args.rate_horizon, {}),
        ("ucb1", max(args.rate_horizon, 50_000), {}),
        ("gpucb", max(args.rate_horizon, 50_000), {}),
        ("optimist2", args.rate_horizon_optimist2,
         {"learn_std": True, "kappa": float(args.rate_kappa)}),
    ]  # fmt: skip
    if agents is not None:
        unknown = sorted(set(agents) - {name for name, _, _ in plan})
        if unknown:
            raise ValueError(
                f"agents must be among optimist, ucb1, gpucb, optimist2; got {unknown}"
            )
        plan = [entry for entry in plan if entry[0] in agents]
    for agent, horizon, extra in plan:
        started = time.perf_counter()
        config = lqg_config(
            horizon=horizon,
            learn_std=bool(extra.get("learn_std", False)),
            kappa=float(extra.get("kappa", 2.0)),
        )
        result = run_experiment(config, [agent], runs=args.rate_runs, seed=args.seed,
                                out_dir=out / "runs" / f"rate-{agent}-{horizon}", jobs=args.jobs,
                                progress=False, validate=False)  # fmt: skip
        curves = result.regret(agent)
        entry = {"T": horizon, **_bootstrap_slope(curves, 0.1, rng),
                 "final_regret": _ci(curves[:, -1]),
                 "wall_s": time.perf_counter() - started}  # fmt: skip
        if agent == "optimist2":
            entry["kappa"] = float(extra["kappa"])
        entry = theorem_entry(agent, entry, eps)
        lo, hi = entry["ci95"]
        res["agents"][agent] = entry
        _log(args.quiet, f"  rate {agent} (T = {horizon}): slope {entry['slope']:.3f} "
                         f"[{lo:.3f}, {hi:.3f}] in {entry['wall_s']:.0f} s")  # fmt: skip
    return res


def rates_markdown(rates: dict[str, Any], args: argparse.Namespace) -> str:
    lines = [
        "### Regret growth rate (LQG, theory preset)",
        "",
        f"`mis-theory reproduce --rates --out DIR --rate-runs {args.rate_runs} --rate-horizon "
        f"{args.rate_horizon} --rate-horizon-optimist2 {args.rate_horizon_optimist2} "
        f"--rate-kappa {args.rate_kappa}`",
        "",
        "Slope of log(mean regret) on log t over t in [T/10, T] (40 geometric points), 95% "
        "percentile-bootstrap CI over runs; the theorem's exponent is that of T in its bound "
        "(an upper bound: a slope below it is consistent).",
        "",
        "| agent | T | runs | slope [95% CI] | theorem | exponent | verdict |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for agent, e in rates["agents"].items():
        lo, hi = e["ci95"]
        lines.append(
            f"| {agent} | {e['T']} | {e['runs']} | {e['slope']:.3f} [{lo:.3f}, {hi:.3f}] | "
            f"{e['theorem']} | "
            f"{'-' if e['theorem_exponent'] is None else format(e['theorem_exponent'], '.3f')} | "
            f"{e['verdict']} |"
        )
    return "\n".join(lines) + "\n"


# ==========================================================================================
# entry point
# ==========================================================================================
def run(args: argparse.Namespace) -> int:
    """Run the ablation (or ``--rates``); exit status 0.

    Examples
    --------
    >>> import tempfile
    >>> from mis_theory.cli import main
    >>> main(["reproduce", "--runs", "0", "--out", tempfile.mkdtemp()])
    2
    """
    if args.out is None:
        raise CLIError("an output directory is required (for example --out runs/reproduce)",
                       "--out")  # fmt: skip
    if args.jobs == 0:
        raise CLIError("must be a positive integer or -1, got 0", "--jobs")
    if not (math.isfinite(args.rate_kappa) and args.rate_kappa >= 2.0):
        raise CLIError(f"must be >= 2 (Thm 4.4.3), got {args.rate_kappa}", "--rate-kappa")
    from mis_theory.cli.common import check_output_dir
    from mis_theory.experiments.checkpoint import atomic_write_text

    check_output_dir(args.out, "--out")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    if args.rates:
        rates = run_rates(out, args)
        rates["wall_time_s"] = time.perf_counter() - started
        atomic_write_text(out / "rates.json", json.dumps(jsonable(rates), indent=2))
        atomic_write_text(out / "rates.md", rates_markdown(rates, args))
        if args.json:
            emit_json(rates)
        else:
            print(rates_markdown(rates, args))
        return 0
    _log(args.quiet, f"LQG ablation: {args.runs} runs x {args.horizon} pulls")
    lqg = run_lqg_ablation(out, runs=args.runs, horizon=args.horizon, seed=args.seed,
                           jobs=args.jobs, quiet=args.quiet)  # fmt: skip
    lqg_wall = time.perf_counter() - started
    mc = None
    if args.mc_runs > 0:
        _log(args.quiet, f"Mountain Car: {args.mc_runs} runs x {args.mc_horizon} episodes")
        mc = run_mc_ablation(out, runs=args.mc_runs, horizon=args.mc_horizon, seed=args.seed,
                             jobs=args.jobs, quiet=args.quiet)  # fmt: skip
    summary: dict[str, Any] = {
        "runs": args.runs,
        "horizon": args.horizon,
        "seed": args.seed,
        "jobs": args.jobs,
        "lqg": {"rows": lqg["rows"]},
        "moves": _moves(lqg),
        "paper_lqg": PAPER_LQG,
        "mc": mc,
        "lqg_wall_time_s": lqg_wall,
        "wall_time_s": time.perf_counter() - started,
        "runs_computed": {
            tag: {
                "agent": c["agent"],
                "options": c["options"],
                "wall_s": c["wall_s"],
                "s0": c["s0"],
            }
            for tag, c in lqg["cache"].items()
        },  # fmt: skip
    }
    figures = {} if args.no_figures else _figures(summary, lqg, out)
    summary["figures"] = figures
    summary["wall_time_s"] = time.perf_counter() - started
    atomic_write_text(out / "summary.json", json.dumps(jsonable(summary), indent=2))
    md = ablation_markdown(summary)
    atomic_write_text(out / "ablation.md", md)
    if args.json:
        emit_json({"out": str(out), "wall_time_s": summary["wall_time_s"], "figures": figures,
                   "ablation_md": str(out / "ablation.md")})  # fmt: skip
    else:
        print(md)
    return 0
