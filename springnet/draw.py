"""Pictures: the network as a diagram, its reduction stage by stage, the motion, a sweep.

matplotlib draws (installed from PyPI alone, no system Graphviz), with networkx's
Kamada–Kawai layout placing the nodes; both are imported only here. The file's suffix
(.svg, .png, .pdf) picks the format.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping
from typing import IO, Any

from .graph import fixed_name, ground_map, to_networkx
from .model import ModalResult, MultiMass, Result, Step, System
from .units import si_label, stiffness_of

#: Past this many springs a diagram is a hairball: springnet refuses to draw it.
MAX_DRAWN = 400
#: Past this many nodes the layout is the spring layout, not Kamada–Kawai, whose cost grows
#: steeply with a long chain: 4 s for 100 nodes in a chain, 58 s for 300 (0.07 s and 0.2 s).
KAMADA_KAWAI_MAX = 60
#: At most this many panels in a --steps picture (the first stages and the last).
MAX_STAGES = 12
#: Mode shapes drawn when no count is asked for, and the most drawn when one is.
MODES_SHOWN = 6
MAX_MODES_SHOWN = 24
#: Past this many mass nodes a mode shape is a plain line: no markers, no node names.
MODE_MARKERS_MAX = 60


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


def _network(system: System | MultiMass) -> System:
    """``system`` as the network primitives of :mod:`.graph` take it: a system of several
    masses as one System, its first mass node standing for the mass (the drawing puts a
    block at every mass node all the same)."""
    if isinstance(system, System):
        return system
    return System(
        name=system.name,
        mass=system.mass,
        springs=system.springs,
        mass_node=system.masses[0][0],
        ground=system.ground,
        kind=system.kind,
        dampers=system.dampers,
    )


def _blocks(system: System | MultiMass) -> dict[str, str]:
    """Each mass node of ``system`` and the label of its block: the node's name, and for
    several masses its mass (its inertia when torsional)."""
    if isinstance(system, System):
        node = system.mass_node
        return {node: "mass" if node == "mass" else f"{_clip(node)}\n(mass)"}
    unit = si_label("moment of inertia" if system.kind == "torsional" else "mass")
    return {node: f"{_clip(node)}\n{mass:.4g} {unit}" for node, mass in system.masses}


def _graph(system: System | MultiMass) -> Any:
    """The network as given, supports apart, with its dampers (``kind="damper"``)."""
    graph = to_networkx(_network(system), merge_supports=False)
    graph.add_nodes_from(_blocks(system))
    for damper in system.dampers:
        graph.add_edge(damper.a, damper.b, key=damper.name, k=damper.k, kind="damper")
    for lever in system.levers:  # a bar from its pivot to each node on it
        for node, d in lever.arms:
            graph.add_edge(lever.pivot, node, key=f"{lever.name}: {node}", k=d, kind="lever", lever=lever.name)
    return graph


def _draw_graph(
    ax: Any, graph: Any, blocks: Mapping[Any, str], supports: Collection[Any], title: str, unit: str
) -> None:
    """``graph`` drawn on ``ax``: each node of ``blocks`` as a block with its label, each of
    ``supports`` as ground, the rest as dots; springs as zigzags with their k."""
    import networkx as nx

    if graph.number_of_nodes() > KAMADA_KAWAI_MAX:
        pos = nx.spring_layout(nx.Graph(graph), seed=1)
    elif graph.number_of_nodes() > 2:
        try:
            pos = nx.kamada_kawai_layout(nx.Graph(graph))
        except Exception:  # noqa: BLE001 - a disconnected drawing falls back to the spring layout
            pos = nx.spring_layout(nx.Graph(graph), seed=1)
    else:
        nodes = list(graph)
        pos = {n: (0.0, float(-i)) for i, n in enumerate(nodes)}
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
            label = f"{_clip(str(key))}\nc={data['k']:.4g}"
        elif data.get("kind") == "lever":
            (x0, y0), (x1, y1) = pos[a], pos[b]
            ax.plot([x0, x1], [y0, y1], "-", color="darkgoldenrod", lw=3, alpha=0.7)
            label = f"{_clip(str(data['lever']))}\nd={data['k']:.4g} m"
        elif math.isinf(data.get("k", 1.0)):
            (x0, y0), (x1, y1) = pos[a], pos[b]
            ax.plot([x0, x1], [y0, y1], "-", color="black", lw=4)
            label = f"{_clip(str(key))}\nrigid"
        else:
            xs, ys = _zigzag(pos[a], pos[b], offset)
            ax.plot(xs, ys, "-", color="tab:blue", lw=1.2)
            label = f"{_clip(str(key))}\n{data['k']:.4g} {unit}"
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
        if node in blocks:
            ax.plot(x, y, "s", ms=22, color="tab:red")
            ax.annotate(  # the block grows to hold its label
                blocks[node],
                (x, y),
                fontsize=7,
                ha="center",
                va="center",
                color="white",
                zorder=5,
                bbox={"boxstyle": "square,pad=0.4", "fc": "tab:red", "ec": "darkred"},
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


def _contract(graph: Any, keep: Any, drop: Any) -> None:
    """Node ``drop`` joined into ``keep`` (a rigid link between them), in place: each of
    ``drop``'s springs moves to ``keep`` with its own key and data; one between the two
    would be a loop on the joined node, which never stretches, and goes."""
    for _, other, key, data in list(graph.edges(drop, keys=True, data=True)):
        if other not in (drop, keep):
            graph.add_edge(keep, other, key=key, **data)
    graph.remove_node(drop)


def _condensed(graph: Any, condensation: Any, fixed: str) -> Any:
    """The network the condensed K stands for, on ``graph``'s nodes that are left: a spring
    −K_ij between mass nodes i and j, and each mass node's stiffness to the support (K's
    row sum) to ``fixed``; each spring is named ``K``. ``None`` when there are more of
    them than a picture holds."""
    import networkx as nx
    import numpy as np

    nodes = condensation.nodes
    entries = condensation.stiffness.tocoo(copy=True)
    entries.sum_duplicates()
    pairs = [
        (i, j, -v)
        for i, j, v in zip(entries.row.tolist(), entries.col.tolist(), entries.data.tolist(), strict=True)
        if i < j and v < 0.0  # off the diagonal a spring network's K is −k ≤ 0: a rounding's +ε is no spring
    ]
    ground = condensation.ground
    if ground is None:
        ground = np.asarray(condensation.stiffness.sum(axis=1)).ravel().tolist()
    if len(pairs) + sum(1 for g in ground if g > 0.0) > MAX_DRAWN:
        return None
    out = nx.MultiGraph()
    out.add_nodes_from(graph)
    for i, j, k in pairs:
        out.add_edge(nodes[i], nodes[j], key="K", k=k, kind="spring")
    for node, g in zip(nodes, ground, strict=True):
        if g > 0.0:
            out.add_edge(node, fixed, key="K", k=g, kind="spring")
    return out


def _stages(system: System | MultiMass, steps: tuple[Step, ...], condensation: Any = None) -> list[tuple[str, Any]]:
    """The network after each step of its reduction (or, for several masses, of its
    condensation ``condensation``), as (title, graph) pairs; the supports are one node,
    :func:`~springnet.graph.fixed_name`."""
    import networkx as nx

    network = _network(system)
    fixed = fixed_name(network)
    at = ground_map(network, fixed)
    masses = list(_blocks(system))
    terminals = {fixed, *masses}
    graph = nx.MultiGraph()
    graph.add_nodes_from(masses)
    graph.add_node(fixed)
    for s in system.springs:
        graph.add_edge(at(s.a), at(s.b), key=s.name, k=s.k, kind="spring")
    where = {s.name: (at(s.a), at(s.b)) for s in system.springs}
    stages = [("as given", graph.copy())]
    for i, step in enumerate(steps, 1):
        found = [(name, where[name]) for name in step.springs if name in where]
        ends = [e for _, e in found]
        for name, (a, b) in found:
            if graph.has_edge(a, b, key=name):
                graph.remove_edge(a, b, key=name)
        note = ""
        if step.rule == "rigid" and ends:
            a, b = ends[0]
            keep, drop = (b, a) if b in terminals and a not in terminals else (a, b)
            if drop in graph and keep in graph and drop != keep:
                _contract(graph, keep, drop)
                where = {n: (keep if x == drop else x, keep if y == drop else y) for n, (x, y) in where.items()}
        elif step.rule == "nodal" and condensation is not None:
            # The core's massless nodes are gone: what is left is K between the masses.
            graph.remove_nodes_from([n for n in list(graph) if n not in terminals])
            condensed = _condensed(graph, condensation, fixed)
            if condensed is None:
                graph = nx.MultiGraph()
                graph.add_nodes_from(terminals)
                note = " (too many couplings to draw)"
            else:
                graph = condensed
        elif step.result is not None:
            if step.rule == "series":
                shared = set(ends[0]) & set(ends[1]) if len(ends) == 2 else set()
                outer = [n for e in ends for n in e if n not in shared] or [masses[0], fixed]
                a, b = (outer + outer)[:2]
                for middle in shared:
                    if middle in graph and graph.degree(middle) == 0:
                        graph.remove_node(middle)
            elif step.rule == "nodal":
                a, b = masses[0], fixed
                graph.remove_nodes_from([n for n in list(graph) if n not in (a, b)])
            else:
                a, b = ends[0] if ends else (masses[0], fixed)
            graph.add_edge(a, b, key=step.result, k=step.k, kind="spring")
            where[step.result] = (a, b)
        for n in [n for n in list(graph) if graph.degree(n) == 0 and n not in terminals]:
            graph.remove_node(n)
        label = f"{i}. {step.rule} {', '.join(step.springs)}" + (f" → {step.result}" if step.result else "")
        stages.append((label + note, graph.copy()))
    if len(stages) > MAX_STAGES:
        stages = stages[: MAX_STAGES - 1] + stages[-1:]
    return stages


def _title(r: Result | ModalResult, unit: str) -> str:
    """A network panel's title: its keq and f, or for several masses the fundamental's f."""
    if isinstance(r, ModalResult):
        first = r.fundamental
        found = f"f₁ = {first.frequency:.4g} Hz" if first is not None else "rigid-body modes only"
        what = "inertias" if r.kind == "torsional" else "masses"
        return f"{r.name}: {len(r.system.masses)} {what}, {found}"
    keq = r.reduction.keq if r.reduction is not None else math.nan
    return f"{r.name}: keq = {keq:.6g} {unit}, f = {r.oscillation.frequency:.4g} Hz"


def draw(results: list[Result | ModalResult], out: IO[bytes], fmt: str = "svg", *, steps: bool = False) -> None:
    """A diagram of each network (one panel a system), or of one's reduction by stages.

    A system of several masses has a block at each mass node; its stages (``steps``) are
    those of its condensation, the last (``nodal``, if the rules left a core) the network
    that K between the masses stands for.
    """
    plt = _pyplot()
    networks = [r for r in results if isinstance(r.system, (System, MultiMass))]
    if not networks:
        raise ValueError("nothing to draw: no spring network among the systems")
    for r in networks:
        if len(r.system.springs) > MAX_DRAWN:
            raise ValueError(f"{r.name}: {len(r.system.springs)} springs are too many to draw (at most {MAX_DRAWN})")
    if steps:
        r = networks[0]
        unit = si_label(stiffness_of(r.kind))
        if isinstance(r, ModalResult):
            stages = _stages(r.system, r.condensation.steps, r.condensation)
            heading = (
                f"{r.name}: condensation to K between {len(r.condensation.nodes)} masses ({r.condensation.method})"
            )
        else:
            stages = _stages(r.system, tuple(r.reduction.steps) if r.reduction else ())
            heading = f"{r.name}: reduction to keq = {r.reduction.keq:.6g} {unit}" if r.reduction else r.name
        blocks = _blocks(r.system)
        supports = {fixed_name(_network(r.system))}
        columns = min(3, len(stages))
        rows = math.ceil(len(stages) / columns)
        fig, axes = plt.subplots(rows, columns, figsize=(4.2 * columns, 3.6 * rows), squeeze=False)
        for ax, (title, graph) in zip(axes.flat, stages, strict=False):
            _draw_graph(ax, graph, blocks, supports, title, unit)
        for ax in list(axes.flat)[len(stages) :]:
            ax.axis("off")
        fig.suptitle(_clip(heading, 90))
    else:
        columns = min(2, len(networks))
        rows = math.ceil(len(networks) / columns)
        # A panel grows with its nodes (up to 3 times), so that a big network's labels have room.
        nodes = max(len({n for s in r.system.springs for n in (s.a, s.b)}) for r in networks)
        scale = min(3.0, max(1.0, math.sqrt(nodes / 25)))
        fig, axes = plt.subplots(rows, columns, figsize=(6 * scale * columns, 5 * scale * rows), squeeze=False)
        for ax, r in zip(axes.flat, networks, strict=False):
            unit = si_label(stiffness_of(r.kind))
            supports = set(r.system.ground)
            _draw_graph(ax, _graph(r.system), _blocks(r.system), supports, _title(r, unit), unit)
        for ax in list(axes.flat)[len(networks) :]:
            ax.axis("off")
    fig.tight_layout()
    _save(fig, out, fmt)


def draw_modes(result: ModalResult, out: IO[bytes], fmt: str = "png", *, count: int | None = None) -> None:
    """The mode shapes of a system of several masses, one panel a mode: the shape's value at
    each mass node (in the order of ``result.modes.nodes``) about a zero line, titled with
    the mode's frequency. The first ``count`` modes (the first 6 when ``None``; at most 24);
    past 60 nodes a shape is a plain line, with no node names."""
    plt = _pyplot()
    if count is not None and count < 1:
        raise ValueError(f"count: at least one mode is drawn, got {count}")
    modes = result.modes.modes
    if not modes:
        raise ValueError(f"{result.name}: no modes to draw")
    shown = modes[: min(count if count is not None else MODES_SHOWN, MAX_MODES_SHOWN)]
    nodes = result.modes.nodes
    many = len(nodes) > MODE_MARKERS_MAX
    columns = 1 if many or len(nodes) > 12 else min(2, len(shown))
    rows = math.ceil(len(shown) / columns)
    # One column shares its x axis (the node names once, at the bottom); two label each panel.
    fig, axes = plt.subplots(
        rows, columns, figsize=(6.5 * columns, 1.2 + 2.2 * rows), squeeze=False, sharex=columns == 1
    )
    xs = list(range(1, len(nodes) + 1))
    names = [_clip(n) for n in nodes]
    for place, (ax, mode) in enumerate(zip(axes.flat, shown, strict=False)):
        ax.axhline(0, color="gray", lw=0.8)
        if many:
            ax.plot(xs, mode.shape, "-", color="tab:blue", lw=1.2)
        else:
            ax.vlines(xs, 0, mode.shape, color="tab:blue", lw=1)
            ax.plot(xs, mode.shape, "-o", color="tab:blue", ms=4, lw=1.2)
            ax.set_xticks(xs, names, rotation=90 if len(nodes) > 4 else 0)
        if mode.rigid:
            title = f"mode {mode.index}: f = 0 Hz (rigid-body)"
        else:
            title = f"mode {mode.index}: f = {mode.omega / (2 * math.pi):.4g} Hz"
            if mode.damping_ratio is not None:
                title += f", ζ = {mode.damping_ratio:.3g}"
        if mode.repeated:
            title += " (repeated)"
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=7)
        if place % columns == 0:
            ax.set_ylabel("shape", fontsize=8)
        if place + columns >= len(shown):  # the lowest panel of its column
            ax.set_xlabel(f"node (1 … {len(nodes)}, in order)" if many else "node", fontsize=8)
    for ax in list(axes.flat)[len(shown) :]:
        ax.axis("off")
    heading = f"{result.name}: mode shapes" + ("" if result.kind == "translational" else f" ({result.kind})")
    if len(shown) < len(modes):
        heading += f", {len(shown)} of {len(modes)}"
    fig.suptitle(_clip(heading, 90), fontsize=10)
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


#: A Bode picture draws at most this many nodes' curves (a system's first ones).
BODE_CURVES = 8


def plot_bode(responses: list[Any], out: IO[bytes], fmt: str = "png") -> None:
    """A Bode plot of frequency responses (:class:`springnet.pipeline.FrequencyResponse`):
    the magnitude on a log scale above, the phase below, each resonance peak marked."""
    import numpy as np

    plt = _pyplot()
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    quantities = set()
    for response in responses:
        quantities.add(response.quantity)
        for j, node in enumerate(response.nodes[:BODE_CURVES]):
            h = response.values[:, j]
            label = _clip(f"{response.name}: {node}" if len(responses) > 1 else str(node))
            (line,) = top.loglog(response.frequency, np.abs(h), lw=1.2, label=label)
            bottom.semilogx(response.frequency, np.degrees(np.unwrap(np.angle(h))), lw=1.0, color=line.get_color())
            for peak in response.peaks.get(node, ()):
                top.plot([peak.frequency], [peak.magnitude], "v", color=line.get_color(), ms=5)
        for f in response.skipped:
            top.axvline(f, color="red", lw=0.6, ls=":")
    top.set_ylabel(f"|{' / '.join(sorted(quantities))}| (SI)")
    top.set_title("frequency response" + (f": {_clip(responses[0].name)}" if len(responses) == 1 else ""))
    top.grid(alpha=0.3, which="both")
    top.legend(fontsize=8)
    bottom.set_ylabel("phase (°)")
    bottom.set_xlabel("f (Hz)")
    bottom.grid(alpha=0.3, which="both")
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


#: Bars of a study's histogram.
HISTOGRAM_BINS = 80


def plot_study(summary: Any, out: IO[bytes], fmt: str = "png", *, units: Any = None) -> None:
    """A study's histograms: each figure a limit is set on (else f), the limits marked
    with the share outside each, and the percentiles dotted."""
    from .study import dimension_of

    plt = _pyplot()
    limited = list(dict.fromkeys(limit.quantity for limit, _ in summary.limits))
    shown = limited or [q for q in ("frequency",) if q in summary.values] or list(summary.values)[:1]
    fig, axes = plt.subplots(len(shown), 1, figsize=(7, 3.2 * len(shown)), squeeze=False)
    for ax, quantity in zip(axes[:, 0], shown, strict=True):
        dimension = dimension_of(quantity, summary.kind)
        factor = units.factor(dimension) if units is not None and dimension else 1.0
        unit = (units.unit(dimension) if units is not None else si_label(dimension)) if dimension else ""
        values = summary.values[quantity] * factor
        ax.hist(values, bins=HISTOGRAM_BINS, color="tab:blue", alpha=0.75)
        figure = next(f for f in summary.figures if f.quantity == quantity)
        for percent, value in figure.percentiles:
            ax.axvline(value * factor, color="0.35", ls=":", lw=1)
            ax.annotate(
                f"{percent:g}%",
                (value * factor, 1.0),
                xycoords=("data", "axes fraction"),
                fontsize=7,
                ha="center",
                va="bottom",
                color="0.35",
            )
        for limit, share in summary.limits:
            if limit.quantity != quantity:
                continue
            ax.axvline(
                limit.value * factor,
                color="tab:red",
                ls="--",
                lw=1.5,
                label=_clip(f"{limit.text}: {100 * share:.3g}% outside", 60),
            )
        if any(limit.quantity == quantity for limit, _ in summary.limits):
            ax.legend(fontsize=8, loc="upper right")
        ax.set_xlabel(f"{quantity} ({unit})" if unit else quantity)
        ax.set_ylabel("samples")
        ax.ticklabel_format(axis="x", useOffset=False)
        ax.grid(alpha=0.3)
        del values
    varied = ", ".join(v.name for v in summary.varied)
    fig.suptitle(_clip(f"{summary.name}: {summary.samples:,} samples of {varied}", 90), fontsize=10)
    fig.tight_layout()
    _save(fig, out, fmt)
