"""A JSON Schema of springnet's input, for editors with a YAML language server.

``springnet schema`` prints it; the package ships the same text as ``schema.json`` (a test
keeps the two equal), and the files in ``examples/`` point at it in their first line:
``# yaml-language-server: $schema=../springnet/schema.json``. springnet's own checks are
stricter (duplicate names, the mass on a support, …); the schema is for completion and
for catching mistakes as they are typed.
"""

from __future__ import annotations

import json
from typing import Any

from .loader import INERTIA_KEYS
from .parts import PARTS, SUPPORTS

# A number and a unit, as pint reads it: "2 kN/m", "500 g", "3000 rpm", "0.01 kg·m²".
QUANTITY_PATTERN = r"^\s*[-+]?(\d[\d_]*(\.\d*)?|\.\d+)([eE][-+]?\d+)?\s*[^\s\d].*$"


def _quantity(description: str, example: str) -> dict[str, Any]:
    return {
        "description": f"{description}: a number in SI, or a number and a unit such as {example!r}",
        "oneOf": [
            {"type": "number", "exclusiveMinimum": 0},
            {"type": "string", "pattern": QUANTITY_PATTERN},
        ],
    }


def _signed(description: str, example: str) -> dict[str, Any]:
    return {
        "description": f"{description}: a number in SI, or a number and a unit such as {example!r}",
        "oneOf": [{"type": "number"}, {"type": "string", "pattern": QUANTITY_PATTERN}],
    }


NODE = {"description": "a node's name (a number is taken as its text)", "type": ["string", "number"]}


def _part(description: str, fields: dict[str, Any], required: list[str]) -> dict[str, Any]:
    return {
        "description": description,
        "type": "object",
        "properties": fields,
        "required": required,
        "additionalProperties": False,
    }


def _parts() -> dict[str, Any]:
    """A translational spring's parts (coil, bar, beam) and its angle to the motion."""
    modulus = _quantity("Young's modulus E", "200 GPa")
    length = _quantity("length L", "150 mm")
    section = {
        "description": "the beam's cross-section, for I: one of rectangle, circle, tube",
        "type": "object",
        "properties": {
            "rectangle": _part(
                "I = b·h³/12, h along the motion",
                {"b": _quantity("width", "20 mm"), "h": _quantity("depth, along the motion", "3 mm")},
                ["b", "h"],
            ),
            "circle": _part("I = π·d⁴/64", {"d": _quantity("diameter", "10 mm")}, ["d"]),
            "tube": _part(
                "I = π(d⁴ − d_inner⁴)/64",
                {"d": _quantity("outer diameter", "10 mm"), "d_inner": _quantity("inner diameter", "8 mm")},
                ["d", "d_inner"],
            ),
        },
        "minProperties": 1,
        "maxProperties": 1,
        "additionalProperties": False,
    }
    beam = _part(
        "a beam under a point load at 'at' (the mass's place): cantilever 3EI/a³, simply supported "
        "3EIL/(a²b²), fixed-fixed 3EIL³/(a³b³), fixed-pinned 12EIL³/(a³b²(3L + b)), b = L − a",
        {
            "E": modulus,
            "I": _quantity("second moment of area (or 'section')", "500 mm^4"),
            "section": section,
            "length": length,
            "support": {
                "description": "how the beam is held (fixed-pinned: fixed at the left, pinned at the right)",
                "enum": list(SUPPORTS),
            },
            "at": _quantity(
                "the load's (and the mass's) distance from the left support: default the tip of a cantilever, "
                "else mid-span",
                "50 mm",
            ),
        },
        ["E", "length", "support"],
    )
    beam["oneOf"] = [{"required": ["I"]}, {"required": ["section"]}]
    return {
        "coil": _part(
            "a helical coil spring: k = G·d⁴/(8·D³·n)",
            {
                "G": _quantity("shear modulus", "79.3 GPa"),
                "d": _quantity("wire diameter", "2 mm"),
                "D": _quantity("mean coil diameter", "16 mm"),
                "n": {
                    "description": "the number of active coils (need not be whole)",
                    "type": "number",
                    "exclusiveMinimum": 0,
                },
            },
            ["G", "d", "D", "n"],
        ),
        "bar": _part(
            "a bar in tension and compression: k = E·A/L",
            {"E": modulus, "A": _quantity("cross-section's area", "50 mm^2"), "length": length},
            ["E", "A", "length"],
        ),
        "beam": beam,
        "angle": _signed(
            "the angle between the spring's axis and the motion, less than 90° either way: it acts as k·cos²θ "
            "(a plain number is in rad)",
            "30 deg",
        ),
    }


def _edges(
    value: str,
    what: str,
    example: str,
    *,
    rigid: bool = False,
    shaft: bool = False,
    parts: bool = False,
    massive: bool = False,
) -> dict[str, Any]:
    number = _quantity(what, example)
    if rigid:
        number = {
            "description": f"{what}, or 'rigid' to join the two nodes into one",
            "oneOf": [*number["oneOf"], {"const": "rigid"}],
        }
    long_form: dict[str, Any] = {
        "type": "object",
        "properties": {
            "name": {
                "description": f"its name (default: {value}1, {value}2, … by position)",
                "type": ["string", "number"],
            },
            "between": {
                "description": "its two end nodes",
                "type": "array",
                "items": NODE,
                "minItems": 2,
                "maxItems": 2,
            },
            value: number,
        },
        "required": ["between"],
        "additionalProperties": False,
    }
    if massive:
        long_form["properties"]["mass"] = {
            "description": "the spring's own mass: with one mass Rayleigh's share of it (m_s/3 from the mass to a "
            "support), with several a consistent mass on its ends: a number in SI (kg), or a number and a unit "
            "such as '50 g'",
            "oneOf": [{"type": "number", "minimum": 0}, {"type": "string", "pattern": QUANTITY_PATTERN}],
        }
    if shaft:
        long_form["properties"]["shaft"] = {
            "description": "a round shaft: κ = G·Jp/l, Jp = π(d⁴ − d_inner⁴)/32",
            "type": "object",
            "properties": {
                "G": _quantity("shear modulus", "80 GPa"),
                "d": _quantity("outer diameter", "10 mm"),
                "d_inner": _quantity("inner diameter of a hollow shaft", "6 mm"),
                "length": _quantity("length", "0.5 m"),
            },
            "required": ["G", "d", "length"],
            "additionalProperties": False,
        }
        long_form["oneOf"] = [{"required": [value]}, {"required": ["shaft"]}]
    elif parts:
        long_form["properties"].update(_parts())
        long_form["oneOf"] = [{"required": [key]} for key in (value, *PARTS)]
    else:
        long_form["required"] = ["between", value]
    return {
        "type": "array",
        "items": {
            "oneOf": [
                long_form,
                {
                    "description": f"the short form [end, end, {value}]",
                    "type": "array",
                    "prefixItems": [NODE, NODE, number],
                    "minItems": 3,
                    "maxItems": 3,
                },
            ]
        },
    }


def _at(value: dict[str, Any]) -> dict[str, Any]:
    return {
        "oneOf": [
            value,
            {
                "type": "object",
                "properties": {"value": value, "at": NODE},
                "required": ["value"],
                "additionalProperties": False,
            },
        ]
    }


def _shape(fields: dict[str, Any]) -> dict[str, Any]:
    required = [k for k in fields if k in ("mass", "radius", "length")]
    return {"type": "object", "properties": fields, "required": required, "additionalProperties": False}


MASS = _quantity("mass", "500 g")
WEIGHT = _quantity("weight", "10 lbf")
LENGTH = _quantity("length", "10 mm")
INERTIA_SHAPES = {
    "disc": _shape({"mass": MASS, "radius": LENGTH}),
    "ring": _shape({"mass": MASS, "radius": LENGTH, "inner_radius": LENGTH}),
    "rod": _shape({"mass": MASS, "length": LENGTH, "about": {"enum": ["centre", "center", "end"]}}),
    "sphere": _shape({"mass": MASS, "radius": LENGTH, "hollow": {"type": "boolean"}}),
}
INERTIA = {
    "description": "the rotor's moment of inertia (kg·m²): a number, {value, at}, or a shape with 'at' beside it",
    "oneOf": [
        _quantity("moment of inertia", "0.01 kg*m^2"),
        {
            "type": "object",
            "properties": {"value": _quantity("moment of inertia", "0.01 kg*m^2"), "at": NODE, **INERTIA_SHAPES},
            "minProperties": 1,
            "additionalProperties": False,
        },
    ],
}


def _initial(rotational: bool) -> dict[str, Any]:
    x, v = ("angle", "angular speed") if rotational else ("displacement", "speed")
    return {
        "description": "the initial conditions of the free motion",
        "type": "object",
        "properties": {
            "x0": _signed(f"initial {x}", "10 deg" if rotational else "10 mm"),
            "v0": _signed(f"initial {v}", "30 rpm" if rotational else "0.5 m/s"),
        },
        "minProperties": 1,
        "additionalProperties": False,
    }


def _initials(rotational: bool) -> dict[str, Any]:
    """``initial:`` of one mass ({x0, v0}), or of several: each mass node's own."""
    one = _initial(rotational)
    return {
        "description": "the initial conditions of the free motion: {x0, v0}, or for several masses "
        "each mass node's, e.g. {floor2: {x0: 0.01}}",
        "oneOf": [one, {"type": "object", "additionalProperties": one, "minProperties": 1}],
    }


def _masses(what: str, value: dict[str, Any]) -> dict[str, Any]:
    return {
        "description": f"several {what}: each mass node and its {what[:-2] if what.endswith('ses') else what[:-1]}",
        "type": "object",
        "additionalProperties": value,
        "minProperties": 1,
    }


RATIO = {"description": "a damping ratio ζ (0.02 is 2%)", "type": "number", "minimum": 0}


def _form(key: str, value: dict[str, Any], **more: dict[str, Any]) -> dict[str, Any]:
    """One form of ``damping:``: ``{key: value}`` (and the ``more`` keys it needs)."""
    return {
        "type": "object",
        "properties": {key: value, **more},
        "required": [key, *more],
        "additionalProperties": False,
    }


RATIO_FORMS = [
    _form("ratio", {**RATIO, "description": "a damping ratio ζ; 1 or more is critically or overdamped"}),
    _form(
        "log_decrement",
        {
            "description": "the logarithmic decrement δ = ln(x_n/x_(n+1)) = 2πζ/√(1 − ζ²)",
            "type": "number",
            "exclusiveMinimum": 0,
        },
    ),
    _form(
        "amplitude_ratio",
        {
            "description": "x_(n+N)/x_n, the later amplitude over the earlier: δ = ln(1/ratio)/N",
            "type": "number",
            "exclusiveMinimum": 0,
            "exclusiveMaximum": 1,
        },
        cycles={"description": "N, the cycles between the two amplitudes", "type": "number", "exclusiveMinimum": 0},
    ),
]
DAMPING_MODEL = {
    "description": "several masses: damping besides the dampers, of every mode ({modal: ζ}) or C = αM + βK "
    "({rayleigh: {alpha, beta}}, or {rayleigh: {ratio, between: [f1, f2]}}: ζ at both frequencies)",
    "type": "object",
    "properties": {
        "modal": RATIO,
        "rayleigh": {
            "type": "object",
            "properties": {
                "alpha": {"type": "number", "minimum": 0},
                "beta": {"type": "number", "minimum": 0},
                "ratio": RATIO,
                "between": {
                    "type": "array",
                    "items": _quantity("a frequency", "2 Hz"),
                    "minItems": 2,
                    "maxItems": 2,
                },
            },
            "additionalProperties": False,
        },
    },
    "minProperties": 1,
    "maxProperties": 1,
    "additionalProperties": False,
}
DAMPING = {
    "description": "damping by its ratio: {ratio: ζ}, {log_decrement: δ} or {amplitude_ratio, cycles} (one mass: "
    "c = 2ζ√(keq·m), in place of dampers; several masses: ζ of every mode, as {modal: ζ}), or a model of "
    "several masses' damping",
    "oneOf": [*RATIO_FORMS, DAMPING_MODEL],
}


def _excitation(rotational: bool) -> dict[str, Any]:
    force = "torque" if rotational else "force"
    base = {
        "displacement": _quantity("the supports' angle" if rotational else "the supports' displacement", "1 mm"),
        "velocity": _quantity("the supports' speed", "5 mm/s"),
    }
    if not rotational:
        base["acceleration"] = _quantity("the supports' acceleration", "0.5 g")
    return {
        "description": f"a harmonic drive: a {force} at a mass node, or motion of every support",
        "type": "object",
        "properties": {
            "force": {
                "type": "object",
                "properties": {"amplitude": _quantity(f"the {force}'s amplitude", "250 N"), "at": NODE},
                "required": ["amplitude"],
                "additionalProperties": False,
            },
            "base": {
                "type": "object",
                "properties": base,
                "minProperties": 1,
                "maxProperties": 1,
                "additionalProperties": False,
            },
            "frequency": _quantity("the running frequency", "1500 rpm"),
        },
        "additionalProperties": False,
    }


LEVERS = {
    "description": "rigid bars turning about a support: each node of 'arms' moves d·θ (d its signed distance "
    "from the pivot); springs, dampers and masses there count k·d², c·d², m·d²",
    "type": "array",
    "minItems": 1,
    "items": {
        "type": "object",
        "properties": {
            "name": {"description": "its name (default: lever1, lever2, … by position)", "type": ["string", "number"]},
            "pivot": {"description": "the support it turns about (a node of 'ground')", **NODE},
            "arms": {
                "description": "each node on the bar and its signed distance from the pivot, e.g. {A: 0.3, B: -200 mm}",
                "type": "object",
                "additionalProperties": _signed("a signed distance from the pivot", "300 mm"),
                "minProperties": 1,
            },
            "inertia": {
                "description": "the bar's own moment of inertia about the pivot (default 0): a number in SI "
                "(kg·m²), or a number and a unit such as '0.5 kg*m^2'",
                "oneOf": [{"type": "number", "minimum": 0}, {"type": "string", "pattern": QUANTITY_PATTERN}],
            },
        },
        "required": ["pivot", "arms"],
        "additionalProperties": False,
    },
}
GROUND = {
    "description": "the fixed supports (all one fixed node); default [ground]",
    "oneOf": [NODE, {"type": "array", "items": NODE, "minItems": 1}],
}
NAME = {"description": "the system's name", "type": ["string", "number"]}
GRAVITY = _quantity("gravity", "32.174 ft/s^2")
TOLERANCES = {
    "description": "for 'springnet study': each parameter's spread, a bare percentage (a normal spread "
    "about the value written, '5%') or a distribution ('normal(1000, 5%)', 'lognormal(2 kg, 3%)', "
    "'uniform(1.9, 2.1)', 'triangular(900, 1000, 1200) N/m')",
    "type": "object",
    "additionalProperties": {"type": "string"},
    "minProperties": 1,
}


def _system(kind: str, properties: dict[str, Any], required: list[str]) -> dict[str, Any]:
    kind_schema: dict[str, Any] = {"const": kind}
    if kind == "translational":
        kind_schema["description"] = "translational (the default), torsional, pendulum, compound or energy"
    else:
        required = ["kind", *required]
    return {
        "title": f"a {kind} system",
        "type": "object",
        "properties": {"name": NAME, "kind": kind_schema, **properties, "tolerances": TOLERANCES},
        "required": required,
        "additionalProperties": False,
    }


def _expression(what: str, example: str) -> dict[str, Any]:
    return {
        "description": f"{what}: an expression in the coordinate, its rate (the name + dot) and the parameters, "
        f"with + - * / ** and sin, cos, tan, asin, acos, atan, sinh, cosh, tanh, exp, log, sqrt, e.g. {example!r}",
        "type": ["string", "number"],
        "maxLength": 10_000,
    }


def _energy() -> dict[str, Any]:
    """``kind: energy``: T, V (and D) as expressions in one coordinate."""
    return _system(
        "energy",
        {
            "coordinate": {
                "description": "the generalised coordinate's name (its rate is the name + dot: xdot); a length in m, "
                "or an angle in rad if it is named theta, phi, psi, alpha, … or given {name, unit: rad}",
                "oneOf": [
                    {"type": "string", "minLength": 1},
                    {
                        "type": "object",
                        "properties": {
                            "name": {"type": "string", "minLength": 1},
                            "unit": {"enum": ["m", "metre", "meter", "rad", "radian"]},
                        },
                        "required": ["name"],
                        "additionalProperties": False,
                    },
                ],
            },
            "parameters": {
                "description": "the names the expressions use and their values: a number in SI, or a number and a "
                "unit such as '1 kN/m' (only then are the energies checked to be energies)",
                "type": "object",
                "additionalProperties": {
                    "oneOf": [{"type": "number"}, {"type": "string", "pattern": QUANTITY_PATTERN}]
                },
            },
            "kinetic": _expression("the kinetic energy T", "1/2*m*xdot**2"),
            "potential": _expression("the potential energy V", "1/2*k*x**2"),
            "dissipation": _expression("Rayleigh's dissipation function D (optional)", "1/2*c*xdot**2"),
            "equilibrium": _signed("where the search for the equilibrium starts (default 0)", "30 deg"),
            "initial": {
                "description": "the initial conditions of the (linearised) free motion; x0 defaults to the equilibrium",
                "type": "object",
                "properties": {
                    "x0": _signed("the coordinate at t = 0", "10 mm"),
                    "v0": _signed("its rate at t = 0", "0.5 m/s"),
                },
                "minProperties": 1,
                "additionalProperties": False,
            },
        },
        ["coordinate", "kinetic", "potential"],
    )


def build() -> dict[str, Any]:
    """The schema of one YAML document: a system of any kind, or ``systems: [...]``."""
    translational = _system(
        "translational",
        {
            "mass": {"description": "the mass (kg) at node 'mass', or {value, at}", **_at(MASS)},
            "weight": {
                "description": "instead of mass: its weight W (N), m = W/g with the system's gravity "
                "(else 9.80665 m/s²), or {value, at}",
                **_at(WEIGHT),
            },
            "masses": _masses("masses", MASS),
            "ground": GROUND,
            "springs": _edges("k", "stiffness", "2 kN/m", rigid=True, parts=True, massive=True),
            "static_deflection": _quantity(
                "in place of springs: how far the mass sags under gravity, k = m·g/δ", "25 mm"
            ),
            "dampers": _edges("c", "damping coefficient", "12 N*s/m"),
            "damping": DAMPING,
            "levers": LEVERS,
            "force": _signed("the static force at the mass for --loads", "10 N"),
            "gravity": GRAVITY,
            "initial": _initials(False),
            "excitation": _excitation(False),
        },
        ["mass", "springs"],
    )
    torsional = _system(
        "torsional",
        {
            "inertia": INERTIA,
            "inertias": _masses(
                "inertias", {"oneOf": [_quantity("moment of inertia", "0.01 kg*m^2"), {"type": "object"}]}
            ),
            "ground": GROUND,
            "springs": _edges("k", "torsional stiffness", "50 N*m/rad", rigid=True, shaft=True),
            "dampers": _edges("c", "torsional damping coefficient", "0.5 N*m*s/rad"),
            "damping": DAMPING,
            "force": _signed("the static torque at the rotor for --loads", "2 N*m"),
            "initial": _initials(True),
            "excitation": _excitation(True),
        },
        ["springs"],
    )
    torsional["oneOf"] = [{"required": ["inertia"]}, {"required": ["inertias"]}]
    torsional["not"] = {"required": ["inertia", "damping", "dampers"]}
    pendulum = _system(
        "pendulum",
        {"length": _quantity("length", "1 m"), "gravity": GRAVITY, "initial": _initial(True)},
        ["length"],
    )
    compound = _system(
        "compound",
        {
            "mass": MASS,
            "weight": WEIGHT,
            "pivot_to_cm": _quantity("distance from the pivot to the centre of mass", "25 cm"),
            "inertia_pivot": _quantity("moment of inertia about the pivot", "1 kg*m^2"),
            "inertia_cm": _quantity("moment of inertia about the centre of mass", "0.25 kg*m^2"),
            "radius_of_gyration_pivot": _quantity("radius of gyration about the pivot (J = m·k²)", "0.58 m"),
            "radius_of_gyration_cm": _quantity(
                "radius of gyration about the centre of mass, k_G (J = m·(k_G² + r²))", "0.3 m"
            ),
            "gravity": GRAVITY,
            "initial": _initial(True),
        },
        ["mass", "pivot_to_cm"],
    )
    compound["allOf"] = [
        {"oneOf": [{"required": [k]} for k in INERTIA_KEYS]},
        {"oneOf": [{"required": ["mass"]}, {"required": ["weight"]}]},
    ]
    compound["required"] = [k for k in compound["required"] if k != "mass"]
    energy = _energy()
    translational["oneOf"] = [{"required": ["mass"]}, {"required": ["weight"]}, {"required": ["masses"]}]
    translational["required"] = [k for k in translational["required"] if k not in ("mass", "springs")]
    translational["allOf"] = [
        {"oneOf": [{"required": ["springs"]}, {"required": ["static_deflection"]}]},
        {"not": {"required": ["masses", "static_deflection"]}},
        {"not": {"required": ["mass", "damping", "dampers"]}},
        {"not": {"required": ["weight", "damping", "dampers"]}},
    ]
    systems = [translational, torsional, pendulum, compound, energy]
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": "https://springnet.invalid/schema.json",
        "title": "springnet system",
        "description": "One YAML document of a springnet file: a system, or a list of them under 'systems'.",
        "oneOf": [
            *systems,
            {
                "title": "several systems",
                "type": "object",
                "properties": {"systems": {"type": "array", "items": {"oneOf": systems}}},
                "required": ["systems"],
                "additionalProperties": False,
            },
        ],
    }


def text() -> str:
    """The schema as the JSON text ``springnet schema`` prints and the package ships."""
    return json.dumps(build(), indent=2, ensure_ascii=False) + "\n"
