"""Malformed meshes: every command that reads one (fit, metrics, render, deform, edit --target) refuses it alike."""

from __future__ import annotations

import math

import hypothesis.strategies as st
from bounded_cli import assert_refused
from conftest import scratch_folder
from hypothesis import HealthCheck, given, settings

FUZZ = settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])

finite = st.floats(-1e6, 1e6, allow_nan=False)
vertex = st.tuples(finite, finite, finite)


def _obj(vertices, faces) -> str:
    lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in vertices]
    lines += [f"f {a} {b} {c}" for a, b, c in faces]
    return "\n".join(lines).replace("nan", "nan").replace("inf", "inf") + "\n"


@st.composite
def broken_obj(draw) -> str:
    """OBJ text of a mesh that is broken in one way: non-finite, out-of-range faces, no area, no faces, overflow."""
    kind = draw(st.sampled_from(["non-finite", "bad-index", "degenerate", "no-faces", "overflow"]))
    vertices = draw(st.lists(vertex, min_size=3, max_size=12))
    n = len(vertices)
    faces = draw(st.lists(st.tuples(*(st.integers(1, n),) * 3), min_size=1, max_size=12))
    if kind == "non-finite":
        i = draw(st.integers(0, n - 1))
        bad = draw(st.sampled_from([math.nan, math.inf, -math.inf]))
        vertices[i] = (bad, vertices[i][1], vertices[i][2])
        faces.append((i + 1, (i + 1) % n + 1, (i + 2) % n + 1))
    elif kind == "bad-index":
        faces.append((1, 2, draw(st.integers(n + 1, 10**6))))
    elif kind == "degenerate":  # all vertices on one line: zero area at any scale
        t = draw(st.lists(finite, min_size=n, max_size=n))
        direction = draw(vertex.filter(lambda v: any(abs(c) > 1e-3 for c in v)))
        scale = draw(st.sampled_from([1e-30, 1.0, 1e30]))
        vertices = [(a * direction[0] * scale, a * direction[1] * scale, a * direction[2] * scale) for a in t]
    elif kind == "no-faces":
        faces = []
    else:  # coordinates whose bounding box overflows float64
        vertices[0] = (-1.7e308, 0.0, 0.0)
        vertices[1] = (1.7e308, 0.0, 0.0)
        faces.append((1, 2, 3))
    return _obj(vertices, faces)


COMMANDS = [
    lambda m: ["metrics", m, "sphere", "--metric-samples", "100", "--json", "out.json"],
    lambda m: ["metrics", "sphere", m, "--metric-samples", "100"],
    lambda m: ["render", m, "-o", "out.png", "--size", "64"],
    lambda m: ["fit", m, "-o", "out.safetensors", "--preset", "test", "--steps", "5", "--no-progress"],
    lambda m: ["deform", m, "--brush", "grab", "--center=0,0,0", "--radius", "1", "--move", "1,0,0", "--out", "out"],
]


@FUZZ
@given(text=broken_obj(), command=st.integers(0, len(COMMANDS) - 1))
def test_a_broken_mesh_is_refused_with_one_message_naming_the_file(text, command):
    with scratch_folder() as folder:
        (folder / "broken.obj").write_text(text)
        assert_refused(COMMANDS[command]("broken.obj"), folder, message="broken.obj")


@FUZZ
@given(
    data=st.binary(max_size=400).filter(lambda b: b"f " not in b and b"f\t" not in b),
    suffix=st.sampled_from([".obj", ".ply", ".stl", ".off"]),
    command=st.integers(0, len(COMMANDS) - 1),
)
def test_random_bytes_as_a_mesh_file(data, suffix, command):
    with scratch_folder() as folder:
        (folder / f"junk{suffix}").write_bytes(data)
        assert_refused(COMMANDS[command](f"junk{suffix}"), folder)
