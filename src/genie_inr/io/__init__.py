"""Writing files so that an interrupted run never leaves a half-written output, and never overwrites an input."""

from genie_inr.io.atomic_file import atomic_output_path, check_output_folder, check_output_path
from genie_inr.io.content_hash import file_sha256
from genie_inr.io.json_file import write_json
from genie_inr.io.output_paths import check_not_protected, check_not_system_path, check_outputs_apart, protect_inputs

__all__ = [
    "atomic_output_path",
    "check_not_protected",
    "check_not_system_path",
    "check_output_folder",
    "check_output_path",
    "check_outputs_apart",
    "file_sha256",
    "protect_inputs",
    "write_json",
]
