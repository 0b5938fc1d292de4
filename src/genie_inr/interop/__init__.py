"""Interop with the GENIE authors' released models."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from genie_inr.interop.authors_model import AUTHORS_SUFFIXES, load_authors_model
else:
    from genie_inr.lazy_exports import lazy_exports

    __getattr__, __dir__ = lazy_exports(__name__, __file__)

__all__ = ["AUTHORS_SUFFIXES", "load_authors_model"]
