"""Interop with the GENIE authors' released models."""

from genie_inr.interop.authors_model import AUTHORS_SUFFIXES, load_authors_model

__all__ = ["AUTHORS_SUFFIXES", "load_authors_model"]
