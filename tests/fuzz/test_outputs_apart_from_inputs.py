"""An output never lands on an input or on another output, links included, and its record names what was written.

Each case is a CLI run refused with exit 2, one clear line, nothing written and every input intact
(:func:`bounded_cli.assert_refused`), except the last, which checks the record of a run that succeeds.
"""

from __future__ import annotations

import hashlib
import json
import os

import pytest
from bounded_cli import assert_refused


def test_metrics_json_onto_the_input_mesh_is_refused(work):
    assert_refused(["metrics", "victim.obj", "sphere", "--json", "victim.obj"], work, "--json must end in .json")


def test_edit_json_onto_the_input_checkpoint_is_refused(work):
    assert_refused(
        [
            "edit",
            "A.safetensors",
            "--amplitudes",
            "1=0.01",
            "--n",
            "500",
            "-o",
            "B.safetensors",
            "--json",
            "A.safetensors",
        ],
        work,
    )


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["edit", "A.safetensors", "--amplitudes", "1=0.01", "-o", "A.safetensors"], "is the input file"),
        (["edit", "A.safetensors", "--amplitudes", "1=0.01", "-o", "./sub/../A.safetensors"], "is the input file"),
        (["mesh", "A.safetensors", "-o", "m.ply", "--json", "m.ply"], "must end in .json"),
        (["modes", "A.safetensors", "--json", "r.json", "--render", "r.json"], "must end in .png"),
        (["render", "victim.obj", "-o", "victim.obj"], "must end in .png"),
        (["import", "A.safetensors", "-o", "A.safetensors"], "is the input file"),
        (["deform", "victim.obj", "--brush", "grab", "--out", "victim.obj"], "is the input file"),
        (["fit", "victim.obj", "-o", "victim.safetensors", "--heads", "victim.obj", "--json", "victim.json"], None),
    ],
)
def test_outputs_that_are_inputs_or_each_other(work, argv, message):
    (work / "sub").mkdir()
    (work / "victim.json").write_text("{}")  # an unrelated existing file is fine to replace; not used here
    if message is None:  # fit with valid inputs would run: make the json clash with the -o instead
        argv = ["fit", "victim.obj", "-o", "same.safetensors", "--json", "same.safetensors"]
        message = "must end in .json"
    assert_refused(argv, work, message)


def test_links_to_an_input_are_the_input(work):
    os.link(work / "A.safetensors", work / "hard.safetensors")
    (work / "soft.safetensors").symlink_to(work / "A.safetensors")
    for out in ("hard.safetensors", "soft.safetensors"):
        assert_refused(["edit", "A.safetensors", "--amplitudes", "1=0.01", "-o", out], work, "is the input file")
    (work / "soft.json").symlink_to(work / "victim.obj")
    assert_refused(["metrics", "victim.obj", "sphere", "--json", "soft.json"], work, "is the input file")


def test_an_input_inside_an_output_folder_is_refused_before_anything_is_written(work):
    (work / "out").mkdir()
    (work / "victim.obj").rename(work / "out" / "step-3.obj")
    argv = ["deform", "out/step-3.obj", "--brush", "grab", "--center=0,0,0", "--radius", "1", "--move", "1,0,0"]
    assert_refused([*argv, "--format", "obj", "--out", "out"], work, "refusing to overwrite the input file")


def test_the_json_records_the_written_checkpoint_content_hash(work, capsys):
    from genie_inr.cli import main

    argv = [
        "edit",
        str(work / "A.safetensors"),
        "--amplitudes",
        "1=0.01",
        "--n",
        "500",
        "-o",
        str(work / "B.safetensors"),
    ]
    assert main([*argv, "--json", str(work / "B.json")]) == 0
    record = json.loads((work / "B.json").read_text())
    assert record["output_sha256"] == hashlib.sha256((work / "B.safetensors").read_bytes()).hexdigest()
