"""The Python API gives the CLI's numbers: the same normals bit for bit (--normals-out writes
shortest round-trip decimals) and the same vertices to 1e-12 (-o as binary PLY: exact doubles; the
sparse solve may round differently between processes), for single runs and for the CLI's
one-factorisation parameter lists."""

import subprocess

import numpy as np
import pytest

import rgnf
from conftest import PARITY_TOL

TOL = PARITY_TOL


def run_cli(cli, *args):
    out = subprocess.run([str(cli), *map(str, args)], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    return out


@pytest.mark.parametrize("mesh_fixture, flags, kwargs", [
    ("bunny_path", [], {}),
    ("bunny_path", ["--sigma-s", "2", "--sigma-r", "0.2", "--iterations", "3", "--backend", "exact",
                    "--lambda", "0", "--target", "rotate"],
     dict(sigma_s=2.0, sigma_r=0.2, iterations=3, backend="exact", lambda_=0.0, target="rotate")),
    ("fandisk_path", ["--sigma-s", "4", "--backend", "cluster", "--lambda", "1"],
     dict(sigma_s=4.0, backend="cluster", lambda_=1.0)),
    ("bunny_path", ["--update", "sun", "--sun-iterations", "7", "--sigma-s-abs", "1.1"],
     dict(update="sun", sun_iterations=7, sigma_s_abs=1.1)),
])
def test_filter_mesh_equals_rgnf_filter(request, cli, tmp_path, mesh_fixture, flags, kwargs):
    path = request.getfixturevalue(mesh_fixture)
    out, normals = tmp_path / "out.ply", tmp_path / "n.txt"
    run_cli(cli, "filter", path, "-o", out, "--normals-out", normals, "-q", *flags)
    V, F = rgnf.read_mesh(path)
    V2, N2 = rgnf.filter_mesh(V, F, return_normals=True, **kwargs)
    cli_V, cli_F = rgnf.read_mesh(out)
    cli_N = rgnf.read_normals(normals, expected_faces=len(F))
    np.testing.assert_array_equal(cli_F, F)
    np.testing.assert_array_equal(N2, cli_N)
    np.testing.assert_allclose(V2, cli_V, rtol=0, atol=TOL)
    # The pieces give the same as the whole.
    N = rgnf.rolling_guidance_filter(V, F, **{k: v for k, v in kwargs.items()
                                              if k in ("sigma_s", "sigma_s_abs", "sigma_r", "iterations", "backend")})
    np.testing.assert_array_equal(N, cli_N)


def test_three_scales_with_one_factorisation_equal_the_cli_list(cli, bunny_path, tmp_path):
    out, normals = tmp_path / "out.ply", tmp_path / "n.txt"
    run_cli(cli, "filter", bunny_path, "-o", out, "--normals-out", normals, "--sigma-s", "2,4,8", "-q")
    V, F = rgnf.read_mesh(bunny_path)
    recon = rgnf.PoissonReconstructor(V, F)
    for s in (2, 4, 8):
        N = rgnf.rolling_guidance_filter(V, F, sigma_s=float(s))
        np.testing.assert_array_equal(N, rgnf.read_normals(tmp_path / f"n_s{s}.txt"))
        np.testing.assert_allclose(recon.solve(N), rgnf.read_mesh(tmp_path / f"out_s{s}.ply")[0], rtol=0, atol=TOL)


def test_cli_reads_what_python_writes(cli, bunny, tmp_path):
    V, F = bunny
    V2 = V + 0.001 * np.sin(V)  # not the file's values: the CLI must really read ours
    for name in ("m.ply", "m.obj", "m.off"):
        rgnf.write_mesh(tmp_path / name, V2, F)
        run_cli(cli, "convert", tmp_path / name, tmp_path / ("back_" + name.replace(".", "_") + ".ply"))
        back_V, back_F = rgnf.read_mesh(tmp_path / ("back_" + name.replace(".", "_") + ".ply"))
        np.testing.assert_array_equal(back_V, V2)
        np.testing.assert_array_equal(back_F, F)
