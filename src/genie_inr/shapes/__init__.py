"""Shapes: mesh files, normalization, analytic primitives and ground-truth SDFs."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from genie_inr.shapes.catalog import (
        SHAPE_NAMES,
        double_torus_mesh,
        load_oriented_mesh,
        make_shape,
        shape_from_mesh_file,
        shape_mesh_in_original_frame,
    )
    from genie_inr.shapes.mesh_io import check_mesh, load_mesh, save_mesh
    from genie_inr.shapes.mesh_sdf import mesh_signed_distance, mesh_unsigned_distance, mesh_winding_number
    from genie_inr.shapes.normalization import NORMALIZED_EXTENT, Normalization
    from genie_inr.shapes.orientation import OrientationRepair, orient_faces
    from genie_inr.shapes.point_cloud import POINT_CLOUD_SUFFIXES, load_point_cloud
    from genie_inr.shapes.primitives import box_sdf, capped_cylinder_sdf, sphere_sdf, torus_sdf
    from genie_inr.shapes.shape import Shape
else:
    from genie_inr.lazy_exports import lazy_exports

    __getattr__, __dir__ = lazy_exports(__name__, __file__)

__all__ = [
    "POINT_CLOUD_SUFFIXES",
    "load_point_cloud",
    "NORMALIZED_EXTENT",
    "SHAPE_NAMES",
    "Normalization",
    "OrientationRepair",
    "Shape",
    "box_sdf",
    "capped_cylinder_sdf",
    "check_mesh",
    "double_torus_mesh",
    "load_mesh",
    "load_oriented_mesh",
    "make_shape",
    "mesh_signed_distance",
    "mesh_unsigned_distance",
    "mesh_winding_number",
    "orient_faces",
    "save_mesh",
    "shape_from_mesh_file",
    "shape_mesh_in_original_frame",
    "sphere_sdf",
    "torus_sdf",
]
