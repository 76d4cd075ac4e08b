"""Hypothesis strategies for random series-parallel spring networks."""

from __future__ import annotations

from hypothesis import strategies as st

stiffness = st.floats(min_value=0.5, max_value=5e3, allow_nan=False, allow_infinity=False)

# A composition tree: ("k", value) | ("s", left, right) | ("p", left, right).
trees = st.recursive(
    stiffness.map(lambda k: ("k", k)),
    lambda children: st.tuples(st.sampled_from(["s", "p"]), children, children),
    max_leaves=24,
)


def tree_keq(tree: tuple) -> float:
    """The closed form of a composition tree (the textbook rules, applied by hand)."""
    if tree[0] == "k":
        return tree[1]
    a, b = tree_keq(tree[1]), tree_keq(tree[2])
    return 1.0 / (1.0 / a + 1.0 / b) if tree[0] == "s" else a + b


def embed(tree: tuple, a: str, b: str, springs: list[tuple[str, str, float]], fresh: list[int]) -> None:
    """Lay the tree out as springs between nodes ``a`` and ``b``."""
    if tree[0] == "k":
        springs.append((a, b, tree[1]))
    elif tree[0] == "p":
        embed(tree[1], a, b, springs, fresh)
        embed(tree[2], a, b, springs, fresh)
    else:
        fresh[0] += 1
        middle = f"n{fresh[0]}"
        embed(tree[1], a, middle, springs, fresh)
        embed(tree[2], middle, b, springs, fresh)


@st.composite
def networks(draw: st.DrawFn) -> tuple[list[tuple[str, str, float]], list[str], float]:
    """(springs, supports, closed-form keq): a series-parallel network at node 'mass'.

    Supports are split over several names, the spring order is shuffled and ends are
    swapped at random, and dead-end branches and detached parts (which carry no load)
    are added, so that the reduction meets every rule in many orders.
    """
    tree = draw(trees)
    supports = ["ground"] + [f"g{i}" for i in range(draw(st.integers(0, 2)))]
    springs: list[tuple[str, str, float]] = []
    fresh = [0]
    embed(tree, "mass", "ground", springs, fresh)
    # Each spring ending on the ground may end on any of the supports instead.
    springs = [(a, draw(st.sampled_from(supports)) if b == "ground" else b, k) for a, b, k in springs]
    nodes = ["mass"] + [f"n{i}" for i in range(1, fresh[0] + 1)]
    for _ in range(draw(st.integers(0, 3))):  # dead-end branches, chains of 1-2 springs
        fresh[0] += 1
        root = draw(st.sampled_from([*nodes, *supports]))
        springs.append((root, f"n{fresh[0]}", draw(stiffness)))
        if draw(st.booleans()):
            springs.append((f"n{fresh[0]}", f"d{fresh[0]}", draw(stiffness)))
    if draw(st.booleans()):  # a detached part
        springs.append(("x1", "x2", draw(stiffness)))
        springs.append(("x2", "x1", draw(stiffness)))
    springs = [(b, a, k) if draw(st.booleans()) else (a, b, k) for a, b, k in springs]
    springs = draw(st.permutations(springs))
    return springs, supports, tree_keq(tree)
