"""Writing files so that an interrupted run never leaves a half-written output."""

from genie_inr.io.atomic_file import atomic_output_path, check_output_folder, check_output_path
from genie_inr.io.json_file import write_json

__all__ = ["atomic_output_path", "check_output_folder", "check_output_path", "write_json"]
