"""The Python package against the command line: the same numbers, shapes and dtypes, and
the same one-line errors."""
import json
import pathlib
import subprocess

import numpy as np
import pytest

import anteumbler as au

# Coefficients from Python and from `paths --json` (which prints them with round-trip
# precision) must agree to this, relative to the strongest path.
COEFF_TOL = 1e-12
HERE = pathlib.Path(__file__).resolve().parent
TX = (1.0, 2.0, 1.5)
RX = (6.0, 4.0, 1.2)


def cli_paths(cli, *extra):
    doc = json.loads(
        cli("paths", "--scene", "hall", "--tx", ",".join(map(str, TX)), "--rx",
            ",".join(map(str, RX)), "--json", *extra).stdout
    )
    return doc


@pytest.mark.parametrize(
    "cli_args, kwargs",
    [
        ((), {}),
        (("--sort", "gain"), {"sort": "gain"}),
        (("--diffraction", "--max-edges", "1"), {"diffraction": True, "max_edges": 1}),
        (("--diffuse", "--diffuse-rays", "2000"), {"diffuse": True, "diffuse_rays": 2000}),
        (
            ("--tx-tilt", "30,45", "--rx-antenna", "short_dipole", "--no-transmission",
             "--max-depth", "2"),
            {"tx_tilt_deg": (30.0, 45.0), "rx_antenna": "short_dipole",
             "transmission": False, "max_depth": 2},
        ),
    ],
)
def test_paths_equal_the_cli(cli, cli_args, kwargs):
    doc = cli_paths(cli, *cli_args)
    p = au.paths(au.Scene.builtin("hall"), TX, RX, **kwargs)
    assert len(p) == doc["num_paths"] == len(doc["paths"])
    a_cli = np.array([q["a_re"] + 1j * q["a_im"] for q in doc["paths"]])
    scale = np.abs(a_cli).max()
    assert np.all(np.abs(p.a - a_cli) <= COEFF_TOL * scale)
    np.testing.assert_array_equal(p.delay_s, [q["delay_s"] for q in doc["paths"]])
    assert p.interactions == [q["interactions"] for q in doc["paths"]]
    for i, q in enumerate(doc["paths"]):
        n = len(q["vertices"])
        assert p.num_interactions[i] == n
        np.testing.assert_array_equal(p.vertices_m[i, :n], np.array(q["vertices"]).reshape(n, 3))
        assert np.all(np.isnan(p.vertices_m[i, n:]))
        assert np.all(p.interaction_codes[i, n:] == -1)
    assert p.path_gain_db == pytest.approx(doc["path_gain_db"], abs=1e-12)
    assert p.coherent_gain_db == pytest.approx(doc["coherent_gain_db"], abs=1e-12)
    assert p.frequency_hz == doc["frequency_hz"]


def test_paths_arrays_have_documented_shapes_and_dtypes():
    p = au.paths(au.Scene.builtin("hall"), TX, RX, diffraction=True)
    n = len(p)
    depth = int(p.num_interactions.max())
    assert n > 0
    for arr, dtype, shape in [
        (p.delay_s, np.float64, (n,)),
        (p.a, np.complex128, (n,)),
        (p.gain_db, np.float64, (n,)),
        (p.interaction_codes, np.int8, (n, depth)),
        (p.vertices_m, np.float64, (n, depth, 3)),
        (p.materials, np.int64, (n, depth)),
        (p.num_interactions, np.int64, (n,)),
    ]:
        assert arr.dtype == dtype and arr.shape == shape
    assert {"reflection", "diffraction"} <= {k for ks in p.interactions for k in ks}
    # H at one frequency is the coherent sum of the coefficients' phasors.
    f = np.array([[5.18e9, 5.19e9], [5.2e9, 5.21e9]])
    h = p.H(f)
    assert h.shape == f.shape and h.dtype == np.complex128
    expected = (p.a[None, :] * np.exp(-2j * np.pi * f.reshape(-1, 1) * p.delay_s[None, :])).sum(1)
    np.testing.assert_allclose(h.reshape(-1), expected, rtol=1e-9, atol=1e-15)


def test_scene_arrays_describe_the_mesh():
    s = au.Scene.builtin("office")
    t = s.triangles
    assert t.dtype == np.float32 and t.shape == (len(s), 3, 3)
    m = s.triangle_material
    assert m.dtype == np.uint32 and m.shape == (len(s),) and m.max() < len(s.materials)
    assert s.material_thickness_m.shape == (len(s.materials),)
    assert len(s.material_kinds) == len(s.materials)
    assert s.triangle_object.max() < len(s.objects)


def test_antenna_field_broadcasts_and_follows_the_dipole():
    a = au.antenna("short_dipole")
    theta = np.linspace(0.01, np.pi - 0.01, 7)[:, None]
    phi = np.linspace(0, 2 * np.pi, 5)[None, :]
    ct, cp = a.field(theta, phi)
    assert ct.shape == (7, 5) and ct.dtype == np.complex128 and cp.shape == (7, 5)
    # A short dipole's field is ~ sin(theta), the same at every phi, no phi component.
    ratio = np.abs(ct) / np.sin(theta)
    np.testing.assert_allclose(ratio, ratio[3, 0], rtol=1e-9)
    np.testing.assert_allclose(np.abs(cp), 0.0, atol=1e-12)
    ct0, _ = a.field(np.pi / 2, 0.0)
    assert ct0.shape == ()


def test_errors_are_exceptions_with_the_cli_message(cli, tmp_path):
    missing = tmp_path / "missing.gltf"
    line = cli("scene", missing, check=False).stderr.strip()
    assert line.startswith("error: ")
    with pytest.raises(au.AnteumblerError) as e:
        au.Scene.load(missing)
    assert str(e.value) == line[len("error: "):]
    hall = au.Scene.builtin("hall")
    cases = [
        (lambda: au.paths(hall, (1, 2, float("nan")), RX), "tx"),
        (lambda: au.paths(hall, (1e308, 1.0, 1.0), RX), "tx position"),
        (lambda: au.paths(hall, TX, RX, sort="loudest"), "sort"),
        (lambda: au.paths(hall, TX, RX, tx_antenna="no_such_antenna"), "no_such_antenna"),
        (lambda: au.paths(hall, TX, RX, rx_tilt_deg=(200.0, 0.0)), "rx_tilt_deg"),
        (lambda: au.paths(hall, TX, RX, freq_hz=-1.0), "freq"),
        (lambda: au.Scene.builtin("castle"), "castle"),
        (lambda: au.antenna("half_wave_dipole").field([0.1], [float("inf")]), "non-finite"),
        (lambda: au.csi("hall", "AP99", 0.0), "AP99"),
        (lambda: au.Capture(np.zeros((2, 2, 2, 29))), "shape"),
        (lambda: au.read_dat(tmp_path / "none.dat"), "none.dat"),
        (lambda: au.fit_projection([0.0, 1.0], [1.0]), "states"),
        (lambda: au.intersect_planes([0.0, 1.0], [0.1]), "intersect_planes"),
        (lambda: au.evaluate(tmp_path / "x", quick=True, only=["R99"]), "R99"),
        (lambda: au.evaluate(tmp_path / "x", quick=True, shard=(3, 2)), "--shard"),
        (lambda: au.merge([tmp_path / "nowhere"], tmp_path / "m"), "shard.json"),
    ]
    for call, needle in cases:
        with pytest.raises(au.AnteumblerError) as e:
            call()
        msg = str(e.value)
        assert needle in msg and "\n" not in msg, msg
    assert not (tmp_path / "x").exists() and not (tmp_path / "m").exists()


def capture_fields(c):
    return [c.csi, c.timestamp_low, c.bfee_count, c.rssi, c.noise_dbm, c.agc,
            c.antenna_sel, c.fake_rate_n_flags]


def test_csi_writes_dat_that_reads_back_identically(cli, tmp_path):
    first = tmp_path / "scan.dat"
    c = au.csi("hall", "AP2", 30.0, seed=4, samples=20000, out=first)
    packets, ntx, nrx, k = c.csi.shape
    assert c.csi.dtype == np.complex128 and k == 30 and (ntx, nrx) == (3, 3)
    assert packets == len(c.states_rad) * c.packets_per_state
    x = au.read_dat(first)
    # The .dat file holds the capture's CSI as the NIC reports it.
    np.testing.assert_array_equal(x.csi, c.csi)
    again = tmp_path / "again.dat"
    au.write_dat(again, x)
    y = au.read_dat(again)
    for fx, fy in zip(capture_fields(x), capture_fields(y)):
        assert fx.dtype == fy.dtype
        np.testing.assert_array_equal(fx, fy)
    assert first.read_bytes() == again.read_bytes()
    # The same scan from the CLI: the same bytes.
    cli_dat = tmp_path / "cli.dat"
    cli("csi", "--scenario", "hall", "--ap", "AP2", "--plane-deg", "30", "--seed", "4",
        "--samples", "20000", "--out", cli_dat)
    assert cli_dat.read_bytes() == first.read_bytes()
    # coupling=False is the CLI's --no-coupling: the same bytes again, and not the coupled ones.
    iso = tmp_path / "iso.dat"
    au.csi("hall", "AP2", 30.0, seed=4, samples=20000, out=iso, coupling=False)
    cli_iso = tmp_path / "cli_iso.dat"
    cli("csi", "--scenario", "hall", "--ap", "AP2", "--plane-deg", "30", "--seed", "4",
        "--samples", "20000", "--out", cli_iso, "--no-coupling")
    assert cli_iso.read_bytes() == iso.read_bytes()
    assert iso.read_bytes() != first.read_bytes()


def test_a_capture_from_arrays_round_trips(tmp_path):
    rng = np.random.default_rng(3)
    n = 6
    csi = rng.integers(-100, 100, (n, 2, 3, 30)) + 1j * rng.integers(-100, 100, (n, 2, 3, 30))
    c = au.Capture(
        csi,
        timestamp_low=list(range(1000, 1000 + n)),
        bfee_count=list(range(n)),
        rssi=[[30, 31, 32]] * n,
        noise_dbm=[-92] * n,
        agc=[40] * n,
        fake_rate_n_flags=[0x4101] * n,
    )
    path = tmp_path / "arrays.dat"
    au.write_dat(path, c)
    back = au.read_dat(path)
    for a, b in zip(capture_fields(c), capture_fields(back)):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(back.csi, csi)


def test_estimate_and_the_pipeline_stages_agree_with_the_cli(cli, tmp_path):
    planes = [0.0, 90.0]
    caps = []
    for i, b in enumerate(planes):
        caps.append(au.csi("hall", "AP2", b, seed=2, samples=20000, out=tmp_path / f"p{i}.dat"))
    s = np.degrees(caps[0].states_rad)
    plan = tmp_path / "plan.toml"
    text = 'band = "5g40"\nrotating_rx = 0\nfixed_rx = 1\n'
    for i, b in enumerate(planes):
        text += (
            f'[[plane]]\ncsi = "p{i}.dat"\nazimuth_deg = {b}\n'
            f"states_deg = {{ start = {float(s[0])!r}, step = {float(s[1] - s[0])!r}, count = {len(s)} }}\n"
            f"packets_per_state = {caps[i].packets_per_state}\n"
        )
    plan.write_text(text)
    ours = au.estimate(plan)
    doc = json.loads(cli("estimate", "--plan", plan, "--json").stdout)
    assert len(ours) == len(doc["antennas"]) == 3
    for a, b in zip(ours, doc["antennas"]):
        assert a["tx"] == b["tx"] and a["nlos"] == b["nlos"]
        if b["alpha_deg"] is None:
            assert a["alpha_deg"] is None
        else:
            assert a["alpha_deg"] == pytest.approx(b["alpha_deg"], abs=1e-9)
            assert a["beta_deg"] == pytest.approx(b["beta_deg"], abs=1e-9)
            # The standard error of the estimate, as the CLI prints it.
            assert a["sigma_deg"] == pytest.approx(b["sigma_deg"], abs=1e-9)
        assert a["plane_of"] == [p["plane"] for p in b["planes"]]
    # The stages by hand give the plan's estimate of the first antenna.
    fits = []
    for c in caps:
        r = au.state_power_ratios(c, 0)
        assert r.shape == (len(c.states_rad),) and r.dtype == np.float64
        fits.append(au.fit_projection(c.states_rad, r))
    np.testing.assert_allclose(
        [f["projection_rad"] for f in fits],
        [np.radians(p["projection_deg"]) for p in ours[0]["planes"]],
        atol=1e-9,
    )


def test_fit_projection_recovers_a_closed_form():
    a = np.radians(np.arange(-90.0, 90.0, 2.0))
    for true in [-1.2, -0.3, 0.0, 0.7, 1.5]:
        power = 2.0 + 1.5 * np.cos(2 * (a - true))
        f = au.fit_projection(a, power)
        assert f["projection_rad"] == pytest.approx(true, abs=1e-9)
        assert f["contrast"] == pytest.approx(0.75, abs=1e-9)
    e = au.intersect_planes([0.0, np.pi / 2], [0.0, 0.0])
    assert e["axis"].shape == (3,)
    assert np.linalg.norm(e["axis"]) == pytest.approx(1.0, abs=1e-12)


def test_radiomap_is_a_grid():
    m = au.radiomap("office", "AP7", cell_m=1.0)
    assert m.power_dbm.shape == (len(m.y_m), len(m.x_m)) and m.power_dbm.dtype == np.float64
    assert np.all(np.diff(m.x_m) > 0) and np.all(np.diff(m.y_m) > 0)
    assert np.isfinite(m.power_dbm).sum() > m.power_dbm.size // 2
    assert m.tx_m.shape == (3,)
    # The AP's antennas solved together or alone: the same room, other patterns.
    iso = au.radiomap("office", "AP7", cell_m=1.0, coupling=False)
    assert iso.power_dbm.shape == m.power_dbm.shape
    both = np.isfinite(iso.power_dbm) & np.isfinite(m.power_dbm)
    assert np.abs(iso.power_dbm[both] - m.power_dbm[both]).max() > 0.1


def test_shards_from_python_merge_to_the_cli_run(cli, tmp_path):
    opts = dict(quick=True, repeats=1, only=["R2", "R11"], side_by_side=["none"])
    units = au.list_units(**opts)
    assert units == ["R2", "R11"]
    got = [au.evaluate(tmp_path / f"s{k}", shard=(k, 2), **opts) for k in (1, 2)]
    assert sorted(sum(got, [])) == sorted(units)
    au.merge([tmp_path / "s1", tmp_path / "s2"], tmp_path / "merged", figure_format="png,svg,pdf")
    figures = tmp_path / "merged" / "figures"
    pngs = sorted(figures.glob("*.png"))
    assert pngs and all(p.with_suffix(".svg").is_file() and p.with_suffix(".pdf").is_file()
                        for p in pngs)
    assert (tmp_path / "merged" / "report.html").is_file()
    cli("evaluate", "--quick", "--repeats", "1", "--only", "R2,R11", "--side-by-side", "none",
        "--out", tmp_path / "cli")
    assert (tmp_path / "merged" / "results.json").read_bytes() == (
        tmp_path / "cli" / "results.json"
    ).read_bytes()


def test_the_box_study_is_units_of_the_sweep():
    opts = dict(quick=True, only=["R1", "R3"], side_by_side=["none"])
    assert au.list_units(**opts) == [
        "R1", "R3", "R1-box-cone", "R3-box-cone-5g40", "R3-box-cone-2g20", "R1-box-traced",
        "R3-box-traced-5g40", "R3-box-traced-2g20",
    ]
    assert au.list_units(box_study=False, **opts) == ["R1", "R3"]


def test_the_slurm_script_parses():
    script = HERE.parent / "examples" / "slurm_evaluate.sh"
    subprocess.run(["bash", "-n", str(script)], check=True)


def test_the_dask_example_merges_its_shards(cli, tmp_path):
    out = tmp_path / "report"
    args = ["--quick", "--repeats", "1", "--only", "R2,R11", "--side-by-side", "none"]
    subprocess.run(
        [__import__("sys").executable, str(HERE.parent / "examples" / "dask_sweep.py"),
         "--out", str(out), "--workers", "2", *args],
        check=True,
    )
    cli("evaluate", *args, "--out", tmp_path / "cli")
    assert (out / "results.json").read_bytes() == (tmp_path / "cli" / "results.json").read_bytes()


def test_long_calls_release_the_gil():
    # While a radio map is computed in one thread, this one keeps running Python code: the
    # call does not hold the interpreter lock.
    import threading
    import time

    span = {}

    def work():
        span["start"] = time.perf_counter()
        au.radiomap("hall", "AP1", cell_m=0.25)
        span["end"] = time.perf_counter()

    t = threading.Thread(target=work)
    ticks = []
    t.start()
    while t.is_alive():
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    t.join()
    margin = 0.05
    inside = [x for x in ticks if span["start"] + margin < x < span["end"] - margin]
    assert span["end"] - span["start"] > 4 * margin
    assert len(inside) > 10, (span, len(ticks))


def test_csi_offset_moves_the_robot(tmp_path):
    base = au.csi("hall", "AP1", 0.0, seed=3, samples=20000)
    same = au.csi("hall", "AP1", 0.0, seed=3, samples=20000, offset_m=(0.0, 0.0, 0.0))
    np.testing.assert_array_equal(base.csi, same.csi)
    # 5 cm up: the floor echo's phase turns, the channel changes.
    up = au.csi("hall", "AP1", 0.0, seed=3, samples=20000, offset_m=(0.0, 0.0, 0.05))
    assert not np.array_equal(base.csi, up.csi)
    with pytest.raises(au.AnteumblerError, match="offset_m"):
        au.csi("hall", "AP1", 0.0, samples=20000, offset_m=(0.0, float("nan"), 0.0))


def test_sionna_folder_loads_like_the_scene_it_was_written_from(cli, tmp_path):
    """`scene --export-sionna` then `Scene.load("scene.xml")`: the same triangles to the bit
    and the same paths; the hand-written Sionna room loads too."""
    cli("scene", "hall", "--export-sionna", tmp_path / "hall")
    hall = au.Scene.builtin("hall")
    back = au.Scene.load(tmp_path / "hall" / "scene.xml")
    assert back.triangles.tobytes() == hall.triangles.tobytes()
    assert back.materials == hall.materials and back.objects == hall.objects
    a, b = au.paths(hall, TX, RX), au.paths(back, TX, RX)
    assert a.delay_s.tobytes() == b.delay_s.tobytes() and a.a.tobytes() == b.a.tobytes()
    room = au.Scene.load(pathlib.Path(__file__).resolve().parents[2] / "tests/data/sionna_room/scene.xml")
    assert len(room) == 12


def test_audit_matches_the_cli_and_its_shards_merge(cli, tmp_path):
    """A small building (the hall, two APs) audited from Python: the same APs and route as
    `anteumbler audit`, and two shards merged into the same audit."""
    aps = HERE.parents[1] / "tests" / "data" / "audit" / "hall_aps.toml"
    opts = dict(scene="hall", aps=aps, quick=True, max_edges=0)
    report = au.audit(tmp_path / "py", **opts)
    cli("audit", "--scene", "hall", "--aps", aps, "--quick", "--max-edges", "0",
        "--out", tmp_path / "cli")
    from_cli = json.loads((tmp_path / "cli" / "audit.json").read_text())
    assert report["aps"] == from_cli["aps"] and report["route"] == from_cli["route"]
    flagged = [(a["id"], x["index"]) for a in report["aps"] for x in a["antennas"] if x["flagged"]]
    truly = [(a["id"], x["index"]) for a in report["aps"] for x in a["antennas"]
             if x["true_off_nominal_deg"] > report["flag_deg"]]
    assert flagged == truly and len(truly) == 2
    shards = [tmp_path / f"s{k}" for k in (1, 2)]
    for k, d in enumerate(shards, start=1):
        assert au.audit(d, shard=(k, 2), **opts) is None
    au.merge(shards, tmp_path / "merged")
    merged = json.loads((tmp_path / "merged" / "audit.json").read_text())
    assert merged["aps"] == report["aps"]
    with pytest.raises(au.AnteumblerError, match="flag_deg"):
        au.audit(tmp_path / "bad", flag_deg=-1.0, **opts)
