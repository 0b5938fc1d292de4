"""Files in and out: inputs that must be regular files, user arrays checked before they are read, and writes
that an interruption never leaves half-done and that never overwrite an input."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from genie_inr.io.atomic_file import atomic_output_path, check_output_folder, check_output_path
    from genie_inr.io.content_hash import file_sha256
    from genie_inr.io.json_file import NONFINITE_SUFFIX, json_text, restore_nonfinite, strict_json_data, write_json
    from genie_inr.io.output_paths import (
        check_not_protected,
        check_not_system_path,
        check_outputs_apart,
        protect_inputs,
    )
    from genie_inr.io.output_transaction import output_transaction
    from genie_inr.io.regular_files import file_kind, open_regular_file, require_regular_file
    from genie_inr.io.staged_folder import StagedFolder, staged_output_folder
    from genie_inr.io.user_arrays import (
        MAX_ARRAY_ELEMENTS,
        DeclaredArray,
        UserArrays,
        load_user_array,
        open_user_arrays,
    )
else:
    from genie_inr.lazy_exports import lazy_exports

    __getattr__, __dir__ = lazy_exports(__name__, __file__)

__all__ = [
    "MAX_ARRAY_ELEMENTS",
    "NONFINITE_SUFFIX",
    "DeclaredArray",
    "StagedFolder",
    "UserArrays",
    "atomic_output_path",
    "check_not_protected",
    "check_not_system_path",
    "check_output_folder",
    "check_output_path",
    "check_outputs_apart",
    "file_kind",
    "file_sha256",
    "json_text",
    "load_user_array",
    "open_regular_file",
    "open_user_arrays",
    "output_transaction",
    "protect_inputs",
    "require_regular_file",
    "restore_nonfinite",
    "staged_output_folder",
    "strict_json_data",
    "write_json",
]
