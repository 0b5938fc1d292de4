"""The families' names, which the CLI reads without building the families, are those of the families built."""

from genie_inr.families import FAMILIES, FAMILY_NAMES


def test_family_names_are_the_built_families_in_order():
    assert tuple(FAMILIES) == FAMILY_NAMES
    assert all(FAMILIES[name].name == name for name in FAMILY_NAMES)
