"""The README example runs and writes what `rgnf filter --sigma-s 2,4,8` writes."""

import pathlib
import subprocess
import sys

import numpy as np

import rgnf
from conftest import PARITY_TOL

EXAMPLE = pathlib.Path(__file__).resolve().parent.parent / "examples" / "filter_three_scales.py"


def test_example_matches_the_cli(bunny_path, cli, tmp_path):
    out = subprocess.run([sys.executable, str(EXAMPLE), str(bunny_path), str(tmp_path / "py")],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.count("sigma_s=") == 3
    subprocess.run([str(cli), "filter", str(bunny_path), "-o", str(tmp_path / "cli.ply"), "--sigma-s", "2,4,8",
                    "--sigma-r", "0.3", "--iterations", "5", "--lambda", "0.5", "-q"], check=True, timeout=300)
    for s in (2, 4, 8):
        V_py, F_py = rgnf.read_mesh(tmp_path / f"py_s{s}.ply")
        V_cli, F_cli = rgnf.read_mesh(tmp_path / f"cli_s{s}.ply")
        np.testing.assert_array_equal(F_py, F_cli)
        np.testing.assert_allclose(V_py, V_cli, rtol=0, atol=PARITY_TOL)
