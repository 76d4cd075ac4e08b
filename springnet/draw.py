"""Pictures: the network as a diagram, its reduction stage by stage, the motion, a sweep.

matplotlib draws (installed from PyPI alone, no system Graphviz), with networkx's
Kamada–Kawai layout placing the nodes; both are imported only here. The file's suffix
(.svg, .png, .pdf) picks the format.
"""

from __future__ import annotations

import math
from typing import IO, Any

from .graph import ground_map, to_networkx
from .model import Result, Step, System
from .units import si_label, stiffness_of

#: Past this many springs a diagram is a hairball: springnet refuses to draw it.
MAX_DRAWN = 400
#: At most this many panels in a --steps picture (the first stages and the last).
MAX_STAGES = 12


def _pyplot() -> Any:
    from .extras import need

    matplotlib = need("plot")
    matplotlib.use("Agg")  # files only: no screen needed
    import matplotlib.pyplot as plt

    return plt


#: A name in a picture is clipped to this many characters: a long one would cover the rest.
LABEL = 30


def _clip(text: str, limit: int = LABEL) -> str:
    """``text`` as a picture shows it: at most ``limit`` characters, ``…`` where cut;
    matplotlib's mathtext ($) is escaped, so a name is drawn as written."""
    text = text if len(text) <= limit else text[: limit - 1] + "…"
    return text.replace("$", r"\$")


def _save(fig: Any, out: IO[bytes], fmt: str) -> None:
    """``fig`` written to ``out`` as ``fmt`` (svg, png or pdf), then let go."""
    try:
        fig.savefig(out, format=fmt)
    finally:
        _pyplot().close(fig)


def _zigzag(p: Any, q: Any, offset: float, turns: int = 6) -> tuple[list[float], list[float]]:
    """The points of a spring drawn from p to q, bowed sideways by ``offset``."""
    (x0, y0), (x1, y1) = p, q
    dx, dy = x1 - x0, y1 - y0
    length = math.hypot(dx, dy) or 1.0
    nx_, ny_ = -dy / length, dx / length  # the unit normal
    xs, ys = [x0], [y0]
    n = 2 * turns
    for i in range(1, n + 1):
        t = i / (n + 1)
        width = 0.04 * (1 if i % 2 else -1)
        bow = offset * math.sin(math.pi * t)
        xs.append(x0 + dx * t + nx_ * (width + bow))
        ys.append(y0 + dy * t + ny_ * (width + bow))
    xs.append(x1)
    ys.append(y1)
    return xs, ys


def _graph(system: System) -> Any:
    """The network as given, supports apart, with its dampers (``kind="damper"``)."""
    graph = to_networkx(system, merge_supports=False)
    for damper in system.dampers:
        graph.add_edge(damper.a, damper.b, key=damper.name, k=damper.k, kind="damper")
    return graph


def _draw_graph(ax: Any, graph: Any, system: System, title: str, unit: str) -> None:
    import networkx as nx

    if graph.number_of_nodes() > 2:
        try:
            pos = nx.kamada_kawai_layout(nx.Graph(graph))
        except Exception:  # noqa: BLE001 - a disconnected drawing falls back to the spring layout
            pos = nx.spring_layout(nx.Graph(graph), seed=1)
    else:
        nodes = list(graph)
        pos = {n: (0.0, float(-i)) for i, n in enumerate(nodes)}
    supports = set(system.ground) | {"ground"}
    seen: dict[frozenset[Any], int] = {}
    for a, b, key, data in graph.edges(keys=True, data=True):
        pair = frozenset((a, b))
        index = seen.get(pair, 0)
        seen[pair] = index + 1
        offset = 0.22 * ((index + 1) // 2) * (1 if index % 2 else -1)
        if a == b:
            continue
        if data.get("kind") == "damper":
            (x0, y0), (x1, y1) = pos[a], pos[b]
            ax.plot([x0, x1], [y0, y1], "--", color="tab:orange", lw=1.5)
            label = f"{_clip(key)}\nc={data['k']:.4g}"
        elif math.isinf(data.get("k", 1.0)):
            (x0, y0), (x1, y1) = pos[a], pos[b]
            ax.plot([x0, x1], [y0, y1], "-", color="black", lw=4)
            label = f"{_clip(key)}\nrigid"
        else:
            xs, ys = _zigzag(pos[a], pos[b], offset)
            ax.plot(xs, ys, "-", color="tab:blue", lw=1.2)
            label = f"{_clip(key)}\n{data['k']:.4g} {unit}"
        # At the spring as drawn, bowed aside like it and each at its own place along it, so
        # that parallel springs' labels do not cover one another.
        (x0, y0), (x1, y1) = pos[a], pos[b]
        length = math.hypot(x1 - x0, y1 - y0) or 1.0
        t = (0.5, 0.3, 0.7, 0.2, 0.8)[index % 5]
        bow = offset * math.sin(math.pi * t)
        mx = x0 + (x1 - x0) * t - (y1 - y0) / length * bow
        my = y0 + (y1 - y0) * t + (x1 - x0) / length * bow
        ax.annotate(
            label,
            (mx, my),
            fontsize=7,
            ha="center",
            va="center",
            bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.8},
        )
    for node, (x, y) in pos.items():
        if node == system.mass_node:
            ax.plot(x, y, "s", ms=22, color="tab:red")
            ax.annotate(
                str(node) if node == "mass" else f"{node}\n(mass)",
                (x, y),
                fontsize=7,
                ha="center",
                va="center",
                color="white",
            )
        elif node in supports:
            ax.plot(x, y, "^", ms=14, color="dimgray")
            ax.plot([x - 0.08, x + 0.08], [y - 0.07, y - 0.07], color="black", lw=2)
            for i in range(5):
                ax.plot([x - 0.08 + 0.04 * i, x - 0.11 + 0.04 * i], [y - 0.07, y - 0.11], color="black", lw=1)
            ax.annotate(_clip(str(node)), (x, y - 0.16), fontsize=7, ha="center")
        else:
            ax.plot(x, y, "o", ms=6, color="black")
            ax.annotate(_clip(str(node)), (x, y + 0.06), fontsize=7, ha="center")
    ax.set_title(_clip(title, 90), fontsize=9)
    ax.set_aspect("equal", adjustable="datalim")
    ax.axis("off")


def _stages(system: System, steps: tuple[Step, ...]) -> list[tuple[str, Any]]:
    """The network after each step of its reduction, as (title, graph) pairs."""
    import networkx as nx

    graph = nx.MultiGraph()
    at = ground_map(system, "ground")
    graph.add_node(system.mass_node)
    graph.add_node("ground")
    for s in system.springs:
        graph.add_edge(at(s.a), at(s.b), key=s.name, k=s.k, kind="spring")
    where = {s.name: (at(s.a), at(s.b)) for s in system.springs}
    stages = [("as given", graph.copy())]
    for i, step in enumerate(steps, 1):
        ends = [where[n] for n in step.springs if n in where]
        for name, (a, b) in zip(step.springs, ends, strict=False):
            if graph.has_edge(a, b, key=name):
                graph.remove_edge(a, b, key=name)
        if step.rule == "rigid" and ends:
            a, b = ends[0]
            keep, drop = (a, b) if a in ("ground", system.mass_node) else (b, a)
            if drop in graph and keep in graph and drop != keep:
                graph = nx.contracted_nodes(graph, keep, drop, self_loops=False)
                where = {n: tuple(keep if x == drop else x for x in e) for n, e in where.items()}  # type: ignore[misc]
        elif step.result is not None:
            if step.rule == "series":
                shared = set(ends[0]) & set(ends[1]) if len(ends) == 2 else set()
                outer = [n for e in ends for n in e if n not in shared] or [system.mass_node, "ground"]
                a, b = (outer + outer)[:2]
                for middle in shared:
                    if middle in graph and graph.degree(middle) == 0:
                        graph.remove_node(middle)
            elif step.rule == "nodal":
                a, b = system.mass_node, "ground"
                graph.remove_nodes_from([n for n in list(graph) if n not in (a, b)])
            else:
                a, b = ends[0] if ends else (system.mass_node, "ground")
            graph.add_edge(a, b, key=step.result, k=step.k, kind="spring")
            where[step.result] = (a, b)
        for n in [n for n in list(graph) if graph.degree(n) == 0 and n not in ("ground", system.mass_node)]:
            graph.remove_node(n)
        label = f"{i}. {step.rule} {', '.join(step.springs)}" + (f" → {step.result}" if step.result else "")
        stages.append((label, graph.copy()))
    if len(stages) > MAX_STAGES:
        stages = stages[: MAX_STAGES - 1] + stages[-1:]
    return stages


def draw(results: list[Result], out: IO[bytes], fmt: str = "svg", *, steps: bool = False) -> None:
    """A diagram of each network (one panel a system), or of one's reduction by stages."""
    plt = _pyplot()
    networks = [r for r in results if isinstance(r.system, System)]
    if not networks:
        raise ValueError("nothing to draw: no spring network among the systems")
    for r in networks:
        if len(r.system.springs) > MAX_DRAWN:
            raise ValueError(f"{r.name}: {len(r.system.springs)} springs are too many to draw (at most {MAX_DRAWN})")
    unit = si_label("stiffness")
    if steps:
        r = networks[0]
        unit = si_label(stiffness_of(r.kind))
        stages = _stages(r.system, r.reduction.steps if r.reduction else ())
        columns = min(3, len(stages))
        rows = math.ceil(len(stages) / columns)
        fig, axes = plt.subplots(rows, columns, figsize=(4.2 * columns, 3.6 * rows), squeeze=False)
        for ax, (title, graph) in zip(axes.flat, stages, strict=False):
            view = System(name=r.name, mass=r.system.mass, springs=(), mass_node=r.system.mass_node, ground=("ground",))
            _draw_graph(ax, graph, view, title, unit)
        for ax in list(axes.flat)[len(stages) :]:
            ax.axis("off")
        fig.suptitle(_clip(f"{r.name}: reduction to keq = {r.reduction.keq:.6g} {unit}" if r.reduction else r.name, 90))
    else:
        columns = min(2, len(networks))
        rows = math.ceil(len(networks) / columns)
        fig, axes = plt.subplots(rows, columns, figsize=(6 * columns, 5 * rows), squeeze=False)
        for ax, r in zip(axes.flat, networks, strict=False):
            unit = si_label(stiffness_of(r.kind))
            keq = r.reduction.keq if r.reduction is not None else math.nan
            title = f"{r.name}: keq = {keq:.6g} {unit}, f = {r.oscillation.frequency:.4g} Hz"
            _draw_graph(ax, _graph(r.system), r.system, title, unit)
        for ax in list(axes.flat)[len(networks) :]:
            ax.axis("off")
    fig.tight_layout()
    _save(fig, out, fmt)


def plot_motion(trajectories: list[Any], results: list[Result], out: IO[bytes], fmt: str = "png") -> None:
    """x(t) of each system, with the decaying envelope ±A·e^(−βt) of the underdamped ones;
    the legend says how each motion was found (closed form, or integrated)."""
    import numpy as np

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 4.5))
    units = set()
    for trajectory, r in zip(trajectories, results, strict=True):
        unit = si_label("length" if r.kind == "translational" else "angle")
        units.add(unit)
        how = getattr(trajectory, "motion", "")
        label = f"{_clip(trajectory.name)} ({unit})" + (f": {how}" if how else "")
        (line,) = ax.plot(trajectory.t, trajectory.x, label=label)
        m = r.motion
        if m is not None and m.regime == "underdamped" and m.amplitude is not None:
            envelope = m.amplitude * np.exp(-m.decay_rate * trajectory.t)
            ax.plot(trajectory.t, envelope, "--", color=line.get_color(), lw=0.8)
            ax.plot(trajectory.t, -envelope, "--", color=line.get_color(), lw=0.8)
    ax.set_xlabel("t (s)")
    ax.set_ylabel(" / ".join(f"{'x' if u == 'm' else 'θ'} ({u})" for u in sorted(units)))
    ax.set_title("free motion" + (f": {_clip(results[0].name)}" if len(results) == 1 else ""))
    ax.axhline(0, color="gray", lw=0.5)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    _save(fig, out, fmt)


def plot_sweep(name: str, parameter: str, rows: list[dict[str, Any]], out: IO[bytes], fmt: str = "png") -> None:
    """f against the parameter (and ζ on a second axis when the system is damped)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.2))
    xs = [row[parameter] for row in rows if row["frequency"] is not None]
    ax.plot(xs, [row["frequency"] for row in rows if row["frequency"] is not None], "-o", ms=3, label="f (Hz)")
    ax.set_xlabel(f"{parameter} (SI)")
    ax.set_ylabel("f (Hz)")
    if any(row["damping_ratio"] is not None for row in rows):
        twin = ax.twinx()
        twin.plot(
            xs,
            [row["damping_ratio"] for row in rows if row["frequency"] is not None],
            "-s",
            ms=3,
            color="tab:orange",
            label="ζ",
        )
        twin.set_ylabel("ζ", color="tab:orange")
    ax.set_title(_clip(f"{name}: f against {parameter}", 90))
    ax.grid(alpha=0.3)
    fig.tight_layout()
    _save(fig, out, fmt)
