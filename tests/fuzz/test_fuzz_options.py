"""Option values for every subcommand: any value outside an option's range is refused at parse time, exit 2.

The options are read from the parser itself, so an option added later is fuzzed too; the table test
(``tests/cli/test_option_ranges.py``) makes sure each has a range.
"""

from __future__ import annotations

import argparse

import hypothesis.strategies as st
import pytest
from bounded_cli import assert_refused
from conftest import scratch_folder
from hypothesis import HealthCheck, assume, given, settings

from genie_inr.cli.main import build_parser
from genie_inr.cli.validation import numeric_actions

FUZZ = settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])

#: A runnable command line per subcommand (positionals and required options), before the fuzzed option.
BASE = {
    "fit": ["fit", "sphere", "-o", "out.safetensors"],
    "mesh": ["mesh", "model.safetensors", "-o", "out.ply"],
    "metrics": ["metrics", "sphere", "sphere"],
    "render": ["render", "sphere", "-o", "out.png"],
    "modes": ["modes", "model.safetensors"],
    "edit": ["edit", "model.safetensors", "--amplitudes", "0=0.01", "-o", "out.safetensors"],
    "import": ["import", "model.json", "-o", "out.safetensors"],
    "deform": ["deform", "sphere", "--brush", "grab", "--out", "out"],
    "study stability": ["study", "stability", "bunny"],
    "study modes": ["study", "modes", "bunny"],
    "study in-span": ["study", "in-span"],
    "study enrichment": ["study", "enrichment"],
    "study external": ["study", "external"],
    "study architectures": ["study", "architectures"],
    "study compare": ["study", "compare", "bunny"],
    "study constrained": ["study", "constrained"],
    "study lifted": ["study", "lifted", "bunny"],
    "lift": ["lift", "model.safetensors", "--cells", "4", "-o", "out.safetensors"],
    "demo": ["demo"],
    "view": ["view", "model.safetensors"],
    "space": ["space", "model.safetensors", "-o", "out.safetensors"],
    "explore": ["explore", "model.safetensors"],
}

OPTIONS = [(command, action) for command, action in numeric_actions(build_parser())]
hostile_numbers = st.one_of(
    st.sampled_from(["nan", "inf", "-inf", "", " ", "1e400", "-1e400", "0x10", "1,5", "abc", "--", "1e12", "-0"]),
    st.integers(-(10**30), 10**30).map(str),
    st.floats().map(repr),
    st.text(max_size=8),
)


def _rejects(action: argparse.Action, text: str) -> bool:
    try:
        action.type(text)  # type: ignore[misc]
    except (argparse.ArgumentTypeError, ValueError, TypeError):
        return True
    return False


def test_every_subcommand_has_a_base_command_line():
    assert {command for command, _ in OPTIONS} <= set(BASE)


@pytest.mark.parametrize(("command", "action"), OPTIONS, ids=[f"{c} {a.dest}" for c, a in OPTIONS])
@FUZZ
@given(text=hostile_numbers)
def test_an_out_of_range_value_is_refused(command, action, text):
    assume(_rejects(action, text))
    option = action.option_strings[-1]
    with scratch_folder() as folder:
        assert_refused([*BASE[command], f"{option}={text}"], folder, message=option)


@FUZZ
@given(
    case=st.one_of(
        st.tuples(
            st.just(["edit", "model.safetensors", "-o", "out.safetensors", "--amplitudes"]), st.text(max_size=12)
        ),
        st.tuples(st.just(["edit", "model.safetensors", "-o", "out.safetensors", "--blend"]), st.text(max_size=12)),
        st.tuples(st.just(["modes", "model.safetensors", "--render", "r.png", "--modes"]), st.text(max_size=8)),
        st.tuples(st.just(["modes", "model.safetensors", "--sampling"]), st.text(max_size=12)),
        st.tuples(st.just(["study", "modes", "model.safetensors", "--out", "st", "--modes"]), st.text(max_size=8)),
    )
)
def test_malformed_list_options(valid_checkpoint, case):
    """Comma lists parsed after argparse: malformed ones are exit-2 one-liners (``--modes ""`` was exit 1)."""
    prefix, text = case
    from genie_inr.cli.validation import parse_index_list
    from genie_inr.edit import parse_blend, parse_mode_coefficients
    from genie_inr.errors import GenieInputError
    from genie_inr.sampling import parse_distribution

    parser = {
        "--amplitudes": parse_mode_coefficients,
        "--modes": lambda t: parse_index_list(t, "--modes", 16),
        "--blend": lambda t: [parse_blend(t)[k] for k in parse_blend(t) if not 0 <= k < 2] or 1 / 0,
        "--sampling": parse_distribution,
    }[prefix[-1]]
    try:
        parser(text)
        return  # a well-formed value: not this test's business
    except (GenieInputError, ZeroDivisionError):
        pass
    with scratch_folder() as folder:
        (folder / "model.safetensors").write_bytes(valid_checkpoint.read_bytes())
        assert_refused([*prefix, text, "--n", "200"] if prefix[0] != "study" else [*prefix, text, "--n", "200"], folder)
