"""python/install_pth.py (run by scripts/setup.sh) makes the built package importable, idempotently."""

import os
import pathlib
import subprocess
import sys

import rgnf

SCRIPT = pathlib.Path(__file__).resolve().parent.parent / "install_pth.py"
PACKAGE_PARENT = pathlib.Path(rgnf.__file__).resolve().parent.parent  # build/python


def run(*args, env=None):
    return subprocess.run([sys.executable, str(SCRIPT), *map(str, args)], capture_output=True, text=True,
                          env=env, timeout=120)


def test_pth_file_makes_rgnf_importable_from_a_clean_environment(tmp_path):
    site_dir = tmp_path / "site-packages"
    first = run(PACKAGE_PARENT, "--site-dir", site_dir)
    assert first.returncode == 0, first.stderr
    pth = site_dir / "rgnf.pth"
    assert pth.read_text() == f"{PACKAGE_PARENT}\n"
    assert "wrote" in first.stdout
    again = run(PACKAGE_PARENT, "--site-dir", site_dir)
    assert again.returncode == 0 and "up to date" in again.stdout
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    # -S: the interpreter's own site directories go on the path without running their .pth files,
    # so an rgnf.pth installed there for another checkout of rgnf cannot answer for this one.
    code = ("import site, sys\n"
            "sys.path.extend(d for d in site.getsitepackages() if d not in sys.path)\n"
            f"site.addsitedir({str(site_dir)!r})\n"
            "import rgnf\n"
            "print(rgnf.__file__)\n")
    probe = subprocess.run([sys.executable, "-S", "-c", code], capture_output=True, text=True, env=env, cwd="/",
                           timeout=120)
    assert probe.returncode == 0, probe.stderr
    assert pathlib.Path(probe.stdout.strip()).resolve() == pathlib.Path(rgnf.__file__).resolve()


def test_a_missing_build_is_reported(tmp_path):
    out = run(tmp_path / "nothing", "--site-dir", tmp_path / "site")
    assert out.returncode == 1 and "build the project first" in out.stderr
    assert not (tmp_path / "site" / "rgnf.pth").exists()
