"""The applications from Python: texture editing, ROI editing, decompose / recompose and coating
transfer give the CLI's numbers (`rgnf edit`, `decompose`, `recompose`, `coating`), keep their
invariants, and refuse bad input with ValueError."""

import ast
import json
import subprocess

import numpy as np
import pytest

import rgnf
from conftest import PARITY_TOL, octahedron
from test_api import runtime_parameters

TOL = PARITY_TOL


def run_cli(cli, *args):
    out = subprocess.run([str(cli), *map(str, args)], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    return out


def diagonal(V):
    return float(np.linalg.norm(np.ptp(V, axis=0)))


# --- Texture editing ---------------------------------------------------------------------------


def test_texture_edit_equals_rgnf_edit_with_several_t(cli, bunny_path, tmp_path):
    out, normals = tmp_path / "out.ply", tmp_path / "n.txt"
    run_cli(cli, "edit", bunny_path, "-o", out, "--t", "0,2,-1", "--sigma-s", "3", "--lambda", "0.2",
            "--normals-out", normals, "-q")
    V, F = rgnf.read_mesh(bunny_path)
    results, N = rgnf.texture_edit(V, F, [0.0, 2.0, -1.0], sigma_s=3.0, lambda_=0.2, return_normals=True)
    assert isinstance(results, list) and len(results) == 3
    np.testing.assert_array_equal(N, rgnf.read_normals(normals, expected_faces=len(F)))
    for X, tag in zip(results, ("0", "2", "m1")):
        np.testing.assert_allclose(X, rgnf.read_mesh(tmp_path / f"out_t{tag}.ply")[0], rtol=0, atol=TOL)
    # A number gives one array, the same as that entry of the list.
    np.testing.assert_allclose(rgnf.texture_edit(V, F, 2.0, sigma_s=3.0, lambda_=0.2), results[1], rtol=0, atol=TOL)


def test_texture_edit_at_t0_is_filter_mesh_and_linear_in_t(bunny):
    V, F = bunny
    np.testing.assert_allclose(rgnf.texture_edit(V, F, 0.0, sigma_s=4.0), rgnf.filter_mesh(V, F, sigma_s=4.0),
                               rtol=0, atol=TOL)
    # Eq. 2's minimiser (no flip repair, which is not linear) is linear in the targets:
    # x(t) = t x(1) + (1 - t) x(0).
    X0, X1, X3 = rgnf.texture_edit(V, F, [0.0, 1.0, 3.0], sigma_s=4.0, flip_repair=False)
    np.testing.assert_allclose(X0, rgnf.filter_mesh(V, F, sigma_s=4.0, flip_repair=False), rtol=0, atol=TOL)
    d = diagonal(V)
    np.testing.assert_allclose(X3, 3 * X1 - 2 * X0, rtol=0, atol=1e-9 * d)
    assert np.abs(X3 - X0).max() > 2.5 * np.abs(X1 - X0).max() > 0
    # t = 1 with plain Poisson keeps the input.
    np.testing.assert_allclose(rgnf.texture_edit(V, F, 1.0, lambda_=0.0), V, rtol=0, atol=1e-9 * d)


def test_texture_edit_bad_input_raises_value_error(bunny):
    V, F = bunny
    cases = [
        (lambda: rgnf.texture_edit(V[:, :2], F), r"texture_edit: V must have shape \(#V, 3\), got shape \(1839, 2\)"),
        (lambda: rgnf.texture_edit(V, F, 1e4), "t must be finite"),
        (lambda: rgnf.texture_edit(V, F, [np.nan]), "t must be finite"),
        (lambda: rgnf.texture_edit(V, F, []), "t is empty"),
        (lambda: rgnf.texture_edit(V, F, [[1.0, 2.0]]), r"t must be a number or a 1-D sequence.*shape \(1, 2\)"),
        (lambda: rgnf.texture_edit(V, F, "2"), "t must be a number"),
        (lambda: rgnf.texture_edit(V, F, sigma_r=0), "sigma_r"),
        (lambda: rgnf.texture_edit(V, F, target="bend"), "bend"),
    ]
    for call, needle in cases:
        with pytest.raises(ValueError, match=needle) as info:
            call()
        assert isinstance(info.value, rgnf.InvalidInputError)


# --- ROI editing ---------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def sphere_region(bunny):
    V, F = bunny
    center = V[100]
    radius = 0.25 * diagonal(V)
    return center, radius


def test_region_helpers(bunny, sphere_region, tmp_path):
    V, F = bunny
    center, radius = sphere_region
    region = rgnf.region_from_sphere(V, F, center, radius)
    expected = np.flatnonzero(np.linalg.norm(V - center, axis=1) <= radius)
    np.testing.assert_array_equal(region, expected)
    assert region.dtype == np.int64
    np.testing.assert_array_equal(rgnf.region_from_vertices(V, F, [5, 3, 5, 9]), [3, 5, 9])
    np.testing.assert_array_equal(rgnf.region_from_faces(V, F, [0, 1]), np.unique(F[[0, 1]]))
    path = tmp_path / "ids.txt"
    path.write_text("# vertices\n7, 3\n11 # more\n")
    np.testing.assert_array_equal(rgnf.read_index_file(path), [7, 3, 11])


def test_roi_editor_equals_rgnf_edit_roi(cli, bunny_path, sphere_region, tmp_path):
    V, F = rgnf.read_mesh(bunny_path)
    center, radius = sphere_region
    ids = tmp_path / "ids.txt"
    far = np.argsort(np.linalg.norm(V - center, axis=1))[-60:]  # a second region away from the sphere
    ids.write_text("\n".join(map(str, far)))
    sphere = ",".join(repr(float(x)) for x in (*center, radius))
    run_cli(cli, "edit", bunny_path, "-o", tmp_path / "one.ply", "--roi-sphere", sphere, "--t", "2", "--sigma-s", "3",
            "-q")
    run_cli(cli, "edit", bunny_path, "-o", tmp_path / "two.ply", "--roi-vertices", ids, "--roi-sphere", sphere,
            "--roi-t", "-1,3", "--sigma-s", "3", "--feather-rings", "1", "--fixed-rings", "1", "-q")

    N = rgnf.rolling_guidance_filter(V, F, sigma_s=3.0)
    one = rgnf.RoiEditor(V, F, [rgnf.region_from_sphere(V, F, center, radius)])
    X = one.edit(N, 2.0)
    np.testing.assert_allclose(X, rgnf.read_mesh(tmp_path / "one.ply")[0], rtol=0, atol=TOL)
    fixed = ~one.free_mask
    assert 0 < one.num_free < len(V) and one.num_free == one.free_mask.sum()
    np.testing.assert_array_equal(X[fixed], V[fixed])  # bit for bit outside the free vertices
    assert np.abs(X - V).max() > 0
    np.testing.assert_array_equal(one.edit(N, [2.0]), X)
    # t = 1 with plain Poisson (no E_smooth) changes nothing.
    plain = rgnf.RoiEditor(V, F, [rgnf.region_from_sphere(V, F, center, radius)], lambda_=0.0)
    np.testing.assert_allclose(plain.edit(N, 1.0), V, rtol=0, atol=1e-9 * diagonal(V))

    two = rgnf.RoiEditor(V, F, [rgnf.read_index_file(ids), rgnf.region_from_sphere(V, F, center, radius)],
                         feather_rings=1, fixed_rings=1)
    np.testing.assert_allclose(two.edit(N, [-1.0, 3.0]), rgnf.read_mesh(tmp_path / "two.ply")[0], rtol=0, atol=TOL)
    assert two.num_regions == 2 and len(two.ring_sizes) == 1
    assert set(np.unique(two.vertex_region)) == {-1, 0, 1}
    face_t = two.face_t([-1.0, 3.0])
    assert face_t.shape == (len(F),) and face_t.min() >= -1.0 and face_t.max() <= 3.0
    report = one.seam_report(X)
    assert report["seam_edges"] > 0 and report["moved_max"] == pytest.approx(np.abs(X - V).max(axis=0).max(), rel=1)
    assert one.info["fixed_vertices"] == len(V) - one.num_free


def test_roi_editor_bad_input_raises_value_error(bunny):
    V, F = bunny
    N = rgnf.face_normals(V, F)
    big = rgnf.region_from_sphere(V, F, V[0], 0.2 * diagonal(V))
    editor = rgnf.RoiEditor(V, F, [big])
    cases = [
        (lambda: rgnf.RoiEditor(V[:, :2], F, [big]), r"RoiEditor: V must have shape \(#V, 3\), got shape \(1839, 2\)"),
        (lambda: rgnf.RoiEditor(V, F, [1, 2, 3]), r"regions\[0\] must be a 1-D sequence"),
        (lambda: rgnf.RoiEditor(V, F, [[len(V)]]), r"regions\[0\]: vertex 1839 is out of range"),
        (lambda: rgnf.RoiEditor(V, F, [[]]), r"regions\[0\]: the region has no vertex"),
        (lambda: rgnf.RoiEditor(V, F, [big], fixed_rings=3), "fixed_rings"),
        (lambda: rgnf.RoiEditor(V, F, [[0, 1, 2]]), "no vertex of the regions is left free"),
        (lambda: editor.edit(N[:10], 2.0), r"N must have shape \(3674, 3\), got shape \(10, 3\)"),
        (lambda: editor.edit(N, [1.0, 2.0]), "region"),
        (lambda: editor.seam_report(V[:5]), r"V2 must have shape \(1839, 3\)"),
        (lambda: rgnf.region_from_sphere(V, F, [0, 0], 1.0), r"center must have shape \(3,\)"),
        (lambda: rgnf.region_from_sphere(V, F, V[0], -1.0), "radius"),
        (lambda: rgnf.region_from_vertices(V, F, [-1]), r"vertex -1 is out of range \[0, 1839\)"),
        (lambda: rgnf.region_from_faces(V, F, [len(F)]), r"face 3674 is out of range"),
    ]
    for call, needle in cases:
        with pytest.raises(ValueError, match=needle):
            call()


# --- Decompose / recompose ------------------------------------------------------------------------


def test_decompose_equals_rgnf_decompose_and_recompose(cli, bunny_path, tmp_path):
    prefix = tmp_path / "d"
    run_cli(cli, "decompose", bunny_path, "-o", prefix, "--sigma-s", "2,4,8", "--lambda", "0.3", "-q")
    manifest = json.loads((tmp_path / "d.json").read_text())
    V, F = rgnf.read_mesh(bunny_path)
    d = rgnf.decompose(V, F, [2.0, 4.0, 8.0], lambda_=0.3)
    assert len(d["bases"]) == len(d["details"]) == 3
    np.testing.assert_array_equal(d["F"], F)
    assert d["mean_edge_length"] == manifest["mean_edge_length"]
    for k, layer in enumerate(manifest["layers"]):
        assert d["sigma_s_abs"][k] == layer["sigma_s_abs"]
        assert d["sigma_s"][k] == pytest.approx(layer["sigma_s"], rel=1e-15)
        np.testing.assert_allclose(d["bases"][k], rgnf.read_mesh(tmp_path / layer["base"])[0], rtol=0, atol=TOL)
        np.testing.assert_allclose(d["details"][k], rgnf.read_normals(tmp_path / layer["detail"]), rtol=0, atol=TOL)
    # Unit gains give the input back; other gains equal rgnf recompose.
    np.testing.assert_allclose(rgnf.recompose(d["bases"][-1], d["details"]), V, rtol=0, atol=1e-9 * diagonal(V))
    gains = [2.0, 0.0, -1.0]
    run_cli(cli, "recompose", tmp_path / "d.json", "-o", tmp_path / "r.ply", "--gains", "2,0,-1", "-q")
    np.testing.assert_allclose(rgnf.recompose(d["bases"][-1], d["details"], gains),
                               rgnf.read_mesh(tmp_path / "r.ply")[0], rtol=0, atol=TOL)
    # One number applies to every layer; 0 gives the coarsest base.
    np.testing.assert_array_equal(rgnf.recompose(d["bases"][-1], d["details"], 0.0), d["bases"][-1])


def test_decompose_in_model_units_and_telescoping(bunny):
    V, F = bunny
    le = rgnf.mean_edge_length(V, F)
    d = rgnf.decompose(V, F, sigma_s_abs=[2 * le, 5 * le], iterations=3)
    assert d["sigma_s_abs"] == [2 * le, 5 * le]
    np.testing.assert_array_equal(d["details"][0], V - d["bases"][0])
    np.testing.assert_array_equal(d["details"][1], d["bases"][0] - d["bases"][1])
    np.testing.assert_allclose(rgnf.recompose(d["bases"][-1], d["details"], [1, 1]), V, rtol=0, atol=1e-9 * diagonal(V))


def test_decompose_bad_input_raises_value_error(bunny):
    V, F = bunny
    base, details = V.copy(), [np.zeros_like(V), np.zeros_like(V)]
    cases = [
        (lambda: rgnf.decompose(V, F[:, :2]), r"decompose: F must have shape \(#F, 3\), got shape \(3674, 2\)"),
        (lambda: rgnf.decompose(V, F, [4.0, 2.0]), "increasing"),
        (lambda: rgnf.decompose(V, F, []), "no scale"),
        (lambda: rgnf.decompose(V, F, [-1.0, 2.0]), "sigma_s must be finite and > 0"),
        (lambda: rgnf.recompose(base, [details[0], V[:10]]), r"details\[1\] must have shape \(1839, 3\), got shape \(10, 3\)"),
        (lambda: rgnf.recompose(base[:, :2], details), r"base must have shape"),
        (lambda: rgnf.recompose(base, details, [1.0, 2.0, 3.0]), "gain"),
        (lambda: rgnf.recompose(base, details, [1.0, np.inf]), "not finite"),
        (lambda: rgnf.recompose(base, V), r"details\[0\] must have shape \(1839, 3\), got shape \(3,\)"),
    ]
    for call, needle in cases:
        with pytest.raises(ValueError, match=needle):
            call()


# --- Coating ----------------------------------------------------------------------------------


def test_coating_extract_and_apply_equal_rgnf_coating(cli, tmp_path):
    src = tmp_path / "src.ply"
    run_cli(cli, "synth", "sphere-bumps", "-o", src, "--resolution", "3", "-q")
    V, F = rgnf.read_mesh(src)
    coating_file = tmp_path / "c.txt"
    run_cli(cli, "coating", "extract", src, "-o", coating_file, "--sigma-s", "4", "--base-out", tmp_path / "b.ply", "-q")
    c = rgnf.extract_coating(V, F, sigma_s=4.0)
    cli_c = rgnf.read_coating(coating_file)
    for name in ("base", "laplacian", "displacement"):
        np.testing.assert_allclose(getattr(c, name), getattr(cli_c, name), rtol=0, atol=TOL)
        assert not getattr(c, name).flags.writeable
    np.testing.assert_array_equal(c.F, F)
    assert c.peel == cli_c.peel and c.peel["sigma_s"] == 4.0 and c.peel["peel"] == "rgn"
    np.testing.assert_allclose(rgnf.peel(V, F, **c.peel), c.base, rtol=0, atol=TOL)
    np.testing.assert_allclose(c.base, rgnf.read_mesh(tmp_path / "b.ply")[0], rtol=0, atol=TOL)

    # Apply onto a differently textured sphere (same faces), peeled as the source was.
    target = tmp_path / "target.ply"
    run_cli(cli, "synth", "sphere-bumps", "-o", target, "--resolution", "3", "--seed", "5", "--amplitude", "0.5", "-q")
    run_cli(cli, "coating", "apply", target, coating_file, "-o", tmp_path / "out.ply", "--anchor-weight", "0.5", "-q")
    TV, TF = rgnf.read_mesh(target)
    X, info = rgnf.apply_coating(TV, TF, c, anchor_weight=0.5, return_info=True)
    np.testing.assert_allclose(X, rgnf.read_mesh(tmp_path / "out.ply")[0], rtol=0, atol=TOL)
    assert info["correspondence"] == "vertex" and set(info) >= {"align_scale", "mean_distance", "edge_ratio"}


def test_coating_invariants(tmp_path):
    s = rgnf.synth("sphere-bumps", resolution=3)
    V, F = s["V"], s["F"]
    c = rgnf.extract_coating(V, F, peel="laplacian", laplacian_iterations=10)
    assert c.peel["peel"] == "laplacian" and c.peel["laplacian_iterations"] == 10
    # A mesh's own coating on its own base gives the mesh back.
    np.testing.assert_allclose(rgnf.apply_coating(c.base, F, c, target_is_base=True), V, rtol=0, atol=1e-9 * diagonal(V))
    np.testing.assert_allclose(c.base, rgnf.peel(V, F, peel="laplacian", laplacian_iterations=10), rtol=0, atol=0)
    # write / read round-trips exactly; coating_from_base gives the same coating.
    rgnf.write_coating(tmp_path / "c.txt", c)
    back = rgnf.read_coating(tmp_path / "c.txt")
    for name in ("base", "F", "laplacian", "displacement"):
        np.testing.assert_array_equal(getattr(back, name), getattr(c, name))
    again = rgnf.coating_from_base(V, F, c.base)
    np.testing.assert_array_equal(again.displacement, c.displacement)
    np.testing.assert_array_equal(again.laplacian, c.laplacian)
    assert "Coating(" in repr(c)


def test_coating_bad_input_raises_value_error(bunny, tmp_path):
    V, F = bunny
    c = rgnf.extract_coating(V, F, peel="laplacian")
    Vo, Fo = octahedron()
    cases = [
        (lambda: rgnf.extract_coating(V[:, :2], F), r"extract_coating: V must have shape \(#V, 3\), got shape \(1839, 2\)"),
        (lambda: rgnf.peel(V, F, peel="magic"), "magic"),
        (lambda: rgnf.peel(V, F, peel="laplacian", laplacian_step=2.0), "laplacian_step"),
        (lambda: rgnf.apply_coating(V, F, c, correspondence="nearest"), "nearest"),
        (lambda: rgnf.apply_coating(V, F, c, anchor_weight=0.0), "anchor"),
        (lambda: rgnf.apply_coating(Vo, Fo, c, correspondence="vertex", target_is_base=True), "coating's faces"),
        (lambda: rgnf.apply_coating(V[:, :2], F, c), r"apply_coating: V must have shape"),
        (lambda: rgnf.coating_from_base(V, F, V[:10]), r"base must have shape \(1839, 3\), got shape \(10, 3\)"),
    ]
    for call, needle in cases:
        with pytest.raises(ValueError, match=needle):
            call()
    bad = tmp_path / "bad.txt"
    bad.write_text("not a coating\n")
    with pytest.raises(rgnf.FormatError):
        rgnf.read_coating(bad)
    with pytest.raises(OSError):
        rgnf.read_coating(tmp_path / "missing.txt")
    with pytest.raises(TypeError):
        rgnf.apply_coating(V, F, "c.txt")


# --- Defaults ------------------------------------------------------------------------------------


def test_defaults_of_the_new_functions_come_from_the_option_structs():
    d = rgnf.defaults()
    checks = [(rgnf.texture_edit, d["texture_edit"]), (rgnf.RoiEditor.__init__, d["roi"]),
              (rgnf.decompose, d["decompose"]), (rgnf.peel, d["peel"]), (rgnf.extract_coating, d["peel"]),
              (rgnf.apply_coating, d["apply_coating"]), (rgnf.synth, d["synth"]), (rgnf.compare, d["compare"])]
    for func, group in checks:
        signature = dict(runtime_parameters(func))
        for key, value in group.items():
            assert ast.literal_eval(signature[key]) == value, (func.__name__, key)
    for func in (rgnf.texture_edit, rgnf.decompose, rgnf.peel):
        signature = dict(runtime_parameters(func))
        for key, value in {**d["filter"], **d["reconstruct"]}.items():
            if key in signature and not (func is rgnf.decompose and key.startswith("sigma_s")):  # its own scale lists
                assert ast.literal_eval(signature[key]) == value, (func.__name__, key)
