"""The one ray-triangle intersection: analytic crossings, parallel rays, edges, and both of its users."""

import numpy as np
import pytest

from genie_inr.mesh import count_self_intersections, ray_triangle_hits
from genie_inr.view.picking import first_ray_hit

SLANTED = (np.array([[1.0, 0.0, 0.0]]), np.array([[0.0, 1.0, 0.0]]), np.array([[0.0, 0.0, 1.0]]))


def test_ray_meets_the_plane_x_plus_y_plus_z_equals_1_at_its_centroid():
    # o + t d with d = (1, 1, 1) meets x + y + z = 1 at t = 1/3, the centroid: u = v = 1/3.
    hits = ray_triangle_hits([0.0, 0.0, 0.0], [1.0, 1.0, 1.0], *SLANTED)
    assert hits.t[0] == pytest.approx(1.0 / 3.0, rel=1e-14)
    assert hits.u[0] == pytest.approx(1.0 / 3.0, rel=1e-14) and hits.v[0] == pytest.approx(1.0 / 3.0, rel=1e-14)
    assert hits.inside().tolist() == [True]


def test_barycentric_coordinates_and_ray_parameter_of_an_axis_aligned_crossing():
    a, b, c = [[0.0, 0.0, 0.0]] * 2, [[1.0, 0.0, 0.0]] * 2, [[0.0, 1.0, 0.0]] * 2
    hits = ray_triangle_hits([[0.2, 0.3, 1.0], [0.7, 0.6, -3.0]], [[0.0, 0.0, -2.0], [0.0, 0.0, 1.0]], a, b, c)
    np.testing.assert_allclose(hits.t, [0.5, 3.0], rtol=1e-14)
    np.testing.assert_allclose(hits.u, [0.2, 0.7], rtol=1e-14)
    np.testing.assert_allclose(hits.v, [0.3, 0.6], rtol=1e-14)
    assert hits.inside().tolist() == [True, False]  # 0.7 + 0.6 > 1: the second crosses the plane outside


def test_parallel_rays_do_not_cross_and_the_test_does_not_depend_on_scale():
    parallel = ray_triangle_hits([0.0, 0.0, 0.0], [1.0, -1.0, 0.0], *SLANTED)  # (1, -1, 0) lies in the plane
    assert parallel.crosses_plane.tolist() == [False] and parallel.inside().tolist() == [False]
    scale = 1e-6
    small = ray_triangle_hits([0.0, 0.0, 0.0], [scale, scale, scale], *(scale * p for p in SLANTED))
    assert small.crosses_plane.tolist() == [True]
    assert small.t[0] == pytest.approx(1.0 / 3.0, rel=1e-9) and small.u[0] == pytest.approx(1.0 / 3.0, rel=1e-9)


def test_an_edge_counts_as_inside_only_without_a_margin():
    a, b, c = [[0.0, 0.0, 0.0]], [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]]
    on_edge = ray_triangle_hits([0.5, 0.0, 1.0], [0.0, 0.0, -1.0], a, b, c)  # v = 0: on the edge ab
    assert on_edge.v[0] == 0.0
    assert on_edge.inside().tolist() == [True] and on_edge.inside(1e-9).tolist() == [False]


def test_picking_and_self_intersections_use_the_same_crossing():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0.2, 0.2, -1], [0.3, 0.2, 1], [0.2, 0.3, 1]])
    first = first_ray_hit([0.25, 0.25, 2.0], [0.0, 0.0, -1.0], V, np.array([[0, 1, 2]]))
    assert first is not None and first.tolist() == [0.25, 0.25, 0.0]
    # The second face's edges from (0.2, 0.2, -1) cross the first face's interior: one crossing pair.
    assert count_self_intersections(V, np.array([[0, 1, 2], [3, 4, 5]])) == 1
    apart = V.copy()
    apart[3:, 2] += 2.0  # lifted above the first face: no crossing
    assert count_self_intersections(apart, np.array([[0, 1, 2], [3, 4, 5]])) == 0
