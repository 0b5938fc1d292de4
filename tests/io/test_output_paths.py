"""Output paths are checked before any work: a file where a folder should be, or a missing parent, is refused."""

from __future__ import annotations

import pytest

from genie_inr.errors import GenieInputError
from genie_inr.io import check_output_folder, check_output_path


def test_check_output_folder_refuses_a_file_and_a_missing_parent_and_creates_nothing(tmp_path):
    (tmp_path / "afile").write_text("x")
    with pytest.raises(GenieInputError, match="exists and is not a folder"):
        check_output_folder(tmp_path / "afile")
    with pytest.raises(GenieInputError, match="parent does not exist"):
        check_output_folder(tmp_path / "missing" / "out")
    assert check_output_folder(tmp_path / "new") == tmp_path / "new"
    assert not (tmp_path / "new").exists()
    assert check_output_folder(tmp_path) == tmp_path  # an existing folder is fine


def test_check_output_path_refuses_a_folder_and_a_missing_folder(tmp_path):
    with pytest.raises(GenieInputError, match="is a folder"):
        check_output_path(tmp_path)
    with pytest.raises(GenieInputError, match="output folder does not exist"):
        check_output_path(tmp_path / "missing" / "x.json")
    assert check_output_path(tmp_path / "x.json") == tmp_path / "x.json"
