"""Shared fixtures of the Python tests: the shared meshes, the CLI binary, small procedural meshes.

ctest runs these with PYTHONPATH=build/python, RGNF_CLI=build/bin/rgnf and RGNF_SHARED_DIR set
(python/CMakeLists.txt); run by hand with the same variables:
    PYTHONPATH=build/python RGNF_CLI=build/bin/rgnf /usr/bin/python3 -m pytest python/tests
"""

import os
import pathlib

import numpy as np
import pytest

import rgnf

HERE = pathlib.Path(__file__).resolve().parent

# Python against the CLI, absolute, on meshes of diagonal ~3 (bunny): the two agree to ~1e-13, and the
# flip repair's heavily weighted patch solves can magnify that a few hundred times where faces flip.
PARITY_TOL = 1e-9
SOURCE_DIR = HERE.parent.parent


def shared_dir():
    return pathlib.Path(os.environ.get("RGNF_SHARED_DIR", SOURCE_DIR.parent / "shared"))


def shared_mesh_path(name):
    path = shared_dir() / "meshes" / name
    if not path.is_file():
        pytest.skip(f"shared mesh {path} is missing")
    return path


def cli_path():
    path = pathlib.Path(os.environ.get("RGNF_CLI", SOURCE_DIR / "build" / "bin" / "rgnf"))
    if not path.is_file():
        pytest.skip(f"CLI binary {path} is missing (build the rgnf target)")
    return path


@pytest.fixture(scope="session")
def bunny_path():
    return shared_mesh_path("bunny_tiny_npm.obj")


@pytest.fixture(scope="session")
def bunny(bunny_path):
    """(V, F) of the tiny bunny (1839 vertices, 3674 faces); do not modify."""
    V, F = rgnf.read_mesh(bunny_path)
    V.setflags(write=False)
    F.setflags(write=False)
    return V, F


@pytest.fixture(scope="session")
def fandisk_path():
    return shared_mesh_path("fandisk.off")


@pytest.fixture(scope="session")
def cli():
    return cli_path()


def octahedron():
    """A closed unit octahedron: 6 vertices, 8 outward-facing triangles (float64, int32)."""
    V = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=np.float64)
    F = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]],
                 dtype=np.int32)
    return V, F


def grid(n, noise=0.0, seed=1):
    """An n x n vertex grid on z = 0 (2 (n-1)^2 triangles), optionally with z noise."""
    x, y = np.meshgrid(np.arange(n, dtype=np.float64), np.arange(n, dtype=np.float64), indexing="ij")
    z = np.random.default_rng(seed).normal(0.0, noise, x.shape) if noise > 0 else np.zeros_like(x)
    V = np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1)
    idx = np.arange(n * n).reshape(n, n)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    F = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)]).astype(np.int32)
    return V, F
