"""Plücker lines: construction, closest point, normalisation, bracket, random lines."""

import numpy as np
import pytest

from handsynth.kinematics import (
    check_line,
    line_bracket,
    line_point,
    normalize_line,
    plucker_line,
    random_line,
)


def test_plucker_line_is_independent_of_the_point_on_it():
    s = np.array([1.0, 2.0, 2.0])
    c = np.array([0.5, -1.0, 3.0])
    a = plucker_line(s, c)
    b = plucker_line(3 * s, c - 4.0 * s)
    np.testing.assert_allclose(a, b, atol=1e-12)
    check_line(a)
    np.testing.assert_allclose(np.linalg.norm(a[:3]), 1.0)


def test_line_point_is_the_closest_point_to_the_origin():
    rng = np.random.default_rng(1)
    s = rng.normal(size=(6, 3))
    c = rng.normal(size=(6, 3))
    p = line_point(plucker_line(s, c))
    unit = s / np.linalg.norm(s, axis=-1, keepdims=True)
    np.testing.assert_allclose(np.sum(p * unit, axis=-1), 0.0, atol=1e-12)
    np.testing.assert_allclose(plucker_line(s, p), plucker_line(s, c), atol=1e-12)


def test_normalize_line_projects_onto_the_quadric_and_keeps_lines():
    rng = np.random.default_rng(2)
    raw = rng.normal(size=(5, 6))
    lines = normalize_line(raw)
    check_line(lines)
    proper = plucker_line(raw[:, :3], raw[:, 3:])
    np.testing.assert_allclose(normalize_line(2.5 * proper), proper, atol=1e-12)


def test_bracket_is_antisymmetric_and_matches_cross_products_for_rotations():
    rng = np.random.default_rng(3)
    a, b = rng.normal(size=(2, 4, 6))
    np.testing.assert_allclose(line_bracket(a, b), -line_bracket(b, a), atol=1e-12)
    x = np.array([1.0, 0, 0, 0, 0, 0])
    y = np.array([0, 1.0, 0, 0, 0, 0])
    np.testing.assert_allclose(line_bracket(x, y), [0, 0, 1, 0, 0, 0])


def test_random_lines_pass_through_the_ball():
    rng = np.random.default_rng(4)
    center = np.array([10.0, 0.0, -5.0])
    lines = random_line(rng, 2.0, 200, center=center)
    check_line(lines)
    # distance from the centre to each line is at most the radius
    s, s0 = lines[:, :3], lines[:, 3:]
    dist = np.linalg.norm(s0 - np.cross(center, s), axis=-1)
    assert dist.max() <= 2.0 + 1e-12
    assert dist.max() > 1.0


def test_check_line_rejects_bad_lines():
    with pytest.raises(ValueError, match="shape"):
        check_line(np.zeros(5))
    with pytest.raises(ValueError, match="unit"):
        check_line([2.0, 0, 0, 0, 0, 0])
    with pytest.raises(ValueError, match=r"s \. s0"):
        check_line([1.0, 0, 0, 1.0, 0, 0])
