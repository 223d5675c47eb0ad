"""The CLI contract: keys, units and error messages of ``gear-fmu``."""

import json

import numpy as np
import pytest

from gear_fmu.cli import main
from gear_fmu.analysis.sweep import resonance_range


HCR = "hcr-40-60"


def test_pairs(capsys):
    assert main(["pairs", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert {r["name"] for r in rows} == {"A", "B-1.37", "B-1.75", "B-1.77", "fzg-c", "hcr-40-60", "reducer-25-50"}


def test_stiffness_json_contract(capsys, tmp_path):
    png = tmp_path / "k.png"
    assert main(["stiffness", "B-1.37", "--json", "--points", "60", "--harmonics", "5", "--plot", str(png)]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in (
        "pair", "torque", "etc", "foundation", "plane", "involute_contact_ratio", "extended_contact_ratio",
        "mean_stiffness", "harmonics", "equivalent_mass", "natural_frequency", "mesh_position",
        "mesh_stiffness", "load_share", "elapsed_seconds",
    ):
        assert key in out
    assert out["pair"] == "B-1.37" and out["torque"] == 170.0 and out["etc"] is True
    assert out["plane"] == "stress" and out["foundation"] == "series"
    assert [h["order"] for h in out["harmonics"]] == [1, 2, 3, 4, 5]
    assert len(out["mesh_position"]) == len(out["mesh_stiffness"]) == 60
    assert len(out["load_share"]) == 2 and len(out["load_share"][1]) == 60
    assert out["elapsed_seconds"] > 0
    assert png.stat().st_size > 10_000


def test_stiffness_options(capsys):
    assert main(["stiffness", "A", "--torque", "25", "--no-etc", "--foundation", "sainsot", "--json", "--set", "bore_radius=0.012"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["etc"] is False and out["foundation"] == "sainsot"
    assert out["extended_contact_ratio"] == out["involute_contact_ratio"]


def test_errors_are_messages_not_tracebacks(capsys):
    assert main(["stiffness", "B-1.37", "--set", "poisson_ratio=0.7"]) == 2
    assert "poisson_ratio must be in (0, 0.5)" in capsys.readouterr().err
    assert main(["stiffness", "nope.toml"]) == 2
    assert "not found" in capsys.readouterr().err
    assert main(["stiffness", "B-1.77", "--torque", "20000"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("gear-fmu: error: ") and "extended contact ratio reaches 3" in err and err.count("\n") == 1


def test_build_command_and_script(tmp_path, capsys):
    import subprocess
    import sys
    import zipfile
    from pathlib import Path

    out = tmp_path / "b.fmu"
    assert main(["build", "B-1.37", "-o", str(out), "--torques", "4", "--torque-range", "50", "150"]) == 0
    assert "GearMesh_B_1_37" in capsys.readouterr().out
    assert "modelDescription.xml" in zipfile.ZipFile(out).namelist()
    script = Path(__file__).resolve().parents[1] / "build_fmu.py"
    res = subprocess.run([sys.executable, str(script), "nothing.toml"], capture_output=True, text=True, timeout=120)
    assert res.returncode == 2 and "gear-pair file not found" in res.stderr
    assert main(["build", "B-1.37", "--torque-range", "100", "50"]) == 2
    assert "0 < MIN < MAX" in capsys.readouterr().err


# ------------------------------------------------------------------ bad input: one line, status 2, no traceback

import subprocess
import sys



def _one_error_line(capsys, *fragments):
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("gear-fmu: error: "), err
    for fragment in fragments:
        assert fragment in err[0], (fragment, err[0])
    return err[0]


@pytest.fixture
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("GEAR_FMU_CACHE", str(folder))
    return folder


def test_a_truncated_or_non_zip_fmu(tmp_path, fmus, capsys):
    truncated = tmp_path / "truncated.fmu"
    truncated.write_bytes(fmus["B-1.37"].path.read_bytes()[:2000])
    text = tmp_path / "text.fmu"
    text.write_text("not an FMU")
    for path in (truncated, text):
        assert main(["sweep", str(path)]) == 2
        _one_error_line(capsys, "is not a readable FMU")
        assert main(["info", str(path)]) == 2
        _one_error_line(capsys, "is not a readable FMU")


def test_a_directory_as_an_output_file_fails_before_any_work(tmp_path, cache, capsys):
    folder = tmp_path / "adir"
    folder.mkdir()
    for argv, option in ((["build", "B-1.37", "-o", str(folder)], "-o"),
                         (["sweep", "B-1.37", "--csv", str(folder)], "--csv"),
                         (["sweep", "B-1.37", "--plot", str(folder)], "--plot"),
                         (["stiffness", "B-1.37", "--plot", str(folder)], "--plot")):
        assert main(argv) == 2
        _one_error_line(capsys, f"{option} {folder} is a directory")
    assert not cache.exists()  # nothing was built before the check


def test_a_closed_stdout_is_quiet():
    proc = subprocess.Popen([sys.executable, "-m", "gear_fmu.cli", "pairs"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()
    err = proc.stderr.read().decode()
    # the write meets the closed pipe (the process starts long after the close): quiet, status 141
    assert proc.wait(timeout=120) == 141 and err == ""


@pytest.mark.parametrize("setting, message", [
    ("half_backlash=-1", "half_backlash must be in [0, 0.0003] m"),
    ("harmonics=9", "harmonics must be in [1, 8]"),
    ("harmonics=2.5", "harmonics must be a whole number (got 2.5)"),
    ("damping_ratio=abc", "damping_ratio must be a number (got 'abc')"),
    ("damping_when_apart=yes", "damping_when_apart must be true or false (got 'yes')"),
    ("no_such_parameter=1", "the FMU has no parameter or input 'no_such_parameter'"),
    ("dte=1e-6", "dte is an output"),
    ("etc_enabled=false", "etc_enabled cannot be given as an FMU parameter here: it is set by the etc argument (--no-etc)"),
    ("pinion_torque=100", "pinion_torque cannot be given as an FMU parameter here"),
])
@pytest.mark.parametrize("via", ["fmu", "direct"])
def test_every_rejected_set_on_an_fmu(fmus, capsys, setting, message, via):
    assert main(["sweep", str(fmus["B-1.37"].path), "--steps", "2", "--via", via, "--set", setting]) == 2
    _one_error_line(capsys, message)


def test_an_fmu_given_to_stiffness_or_build(fmus, capsys):
    for command in ("stiffness", "build"):
        assert main([command, str(fmus["B-1.37"].path)]) == 2
        _one_error_line(capsys, f"'{command}' takes a gear pair", "not an FMU")


def test_an_unwritable_cache_says_it_is_the_cache(tmp_path, monkeypatch, capsys):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    monkeypatch.setenv("GEAR_FMU_CACHE", str(blocker / "cache"))
    assert main(["sweep", "B-1.37", "--steps", "2"]) == 2
    _one_error_line(capsys, "the FMU cache", "is not writable", "GEAR_FMU_CACHE")


def test_warnings_are_one_line(capsys):
    assert main(["stiffness", "B-1.37", "--set", "face_width=1.5", "--json"]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["gear-fmu: warning: face_width = 1.5 m is above 1 m: in mm? (SI units: metres)"]


@pytest.mark.parametrize("setting, fragment", [("youngs_modulus=2.06e5", "youngs_modulus = 206000 Pa is below 1e9 Pa"),
                                               ("module=0.2", "module = 0.2 m is above 0.1 m")])
def test_plausibility_warnings_for_unit_slips(setting, fragment):
    from model import load_pair
    from model.pair import PlausibilityWarning
    from model.pairfile import parse_overrides

    with pytest.warns(PlausibilityWarning, match=fragment.replace("(", r"\(").replace(")", r"\)")):
        try:
            load_pair("B-1.37", parse_overrides([setting]))
        except ValueError:
            pass  # the slip may also break a geometric check; the warning came first


def test_version(capsys):
    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0 and capsys.readouterr().out.strip() == "gear-fmu 0.1.0"


def test_info_of_an_fmu(fmus, capsys):
    assert main(["info", str(fmus["B-1.37"].path), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["pair"] == "B-1.37" and info["runtime"] == "python" and info["fmi_version"] == "2.0"
    assert info["torque_range"] == [10.0, 200.0]
    assert info["interfaces"] == ["CoSimulation"] and info["input_derivatives"] is False  # PythonFMU: CS only
    params = {v["name"]: v for v in info["parameters"]}
    assert params["half_backlash"]["unit"] == "m" and params["damping_ratio"]["start"] == "0.04"
    assert {v["name"] for v in info["inputs"]} == {"pinion_torque", "gear_speed"}
    assert {v["name"]: v["unit"] for v in info["outputs"]}["dte"] == "m"
    assert main(["info", str(fmus["B-1.37"].path)]) == 0
    assert "pair B-1.37, python runtime, FMI 2.0" in capsys.readouterr().out


def test_info_names_the_derivative_order_the_constants_and_the_kernels_platforms(fmus, tmp_path, capsys):
    """What an integrator needs from ``info``: the input derivatives' real order (2, as the XML says),
    the pair's inertias and mass with their values, columns that hold long names, and for a Python
    FMU where its compiled kernel runs."""
    import zipfile

    from gear_fmu.export.build import build_fmu
    from gear_fmu.fmu_info import tables_from_fmu
    from model import load_pair

    native = build_fmu(load_pair("B-1.37"), tmp_path / "native.fmu", runtime="native").path
    assert main(["info", str(native)]) == 0
    text = capsys.readouterr().out
    assert "interfaces: ModelExchange and CoSimulation, with input derivatives up to order 2" in text
    assert main(["info", str(native), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    tables = tables_from_fmu(native)
    constants = {v["name"]: float(v["start"]) for v in info["constants"]}
    assert constants["pinion_inertia"] == tables["pinion_inertia"] and constants["gear_inertia"] == tables["gear_inertia"]
    assert constants["equivalent_mass"] == tables["equivalent_mass"]
    rows = [line for line in text.splitlines() if line.startswith("    ")]
    assert any(line.split()[0] == "unloaded_transmission_error" for line in rows)
    # every row's type column starts at the same place, the longest name included
    starts = {line.index(line.split()[1], 4 + len(line.split()[0])) for line in rows}
    assert len(starts) == 1
    python_fmu = fmus["B-1.37"].path
    with zipfile.ZipFile(python_fmu) as z:
        kernels = sorted({n.split("/")[2] for n in z.namelist() if n.startswith("resources/kernels/") and n.count("/") >= 3})
    assert main(["info", str(python_fmu)]) == 0
    line = next(x for x in capsys.readouterr().out.splitlines() if x.startswith("  binaries:"))
    if kernels:
        assert f"its kernel compiled for {', '.join(kernels)}, elsewhere kernel.py" in line
    else:
        assert "its kernel is kernel.py" in line


def test_a_sweep_torque_outside_the_fmus_table_is_refused_with_the_rebuild_command(fmus, capsys):
    assert main(["sweep", str(fmus["B-1.37"].path), "--torque", "250"]) == 2
    _one_error_line(capsys, "outside the stiffness table", "gear-fmu build B-1.37 --torque-range 10 250")


def test_a_pair_sweep_builds_a_table_that_covers_its_torque(cache, capsys):
    """The default table reaches 1120 N.m for B-1.37 (1.5 GPa); a sweep torque above it widens it."""
    assert main(["sweep", "B-1.37", "--torque", "1500", "--steps", "2", "--transient-cycles", "2",
                 "--recorded-cycles", "1", "--direction", "up", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    (fmu,) = cache.glob("*.fmu")
    from gear_fmu.fmu_info import tables_from_fmu

    tables = tables_from_fmu(fmu)
    assert tables["torque"][-1] == 1500.0 and out["torque"] == 1500.0 and len(tables["torque"]) == 100
    assert main(["sweep", "B-1.37", "--torque", "250", "--torque-range", "10", "200"]) == 2
    _one_error_line(capsys, "--torque 250 N.m lies outside --torque-range 10 200")


def test_sweep_of_pair_a_runs_in_triple_contact(cache, capsys):
    """Pair A has three loaded pairs above T3 = 50.3 N.m: its default sweep runs at the top of its
    default table (79.9 N.m, 1.5 GPa; the 170 N.m of B-1.37 would be 2.4 GPa), with one warning line,
    over the range that follows its f_n (2000-16000 Hz, not B-1.37's 500-3500)."""
    assert main(["sweep", "A", "--steps", "3", "--direction", "up",
                 "--transient-cycles", "2", "--recorded-cycles", "1", "--json"]) == 0
    captured = capsys.readouterr()
    out = json.loads(captured.out)
    assert out["torque"] == 79.9
    assert captured.err.strip() == ("gear-fmu: warning: pair A: the default table ends at 79.9 N.m (nominal contact "
                                    "stress 1.5 GPa at the top): sweeping at 79.9 N.m instead of 170 (choose with --torque)")
    fn = out["natural_frequency"]
    assert out["settings"]["fmin"] <= fn / 4 and out["settings"]["fmax"] >= 1.2 * fn > 12000.0
    assert (out["settings"]["fmin"], out["settings"]["fmax"]) == resonance_range(fn)
    assert out["down"] == {k: [] for k in out["down"]} and out["jump_down"] == []
    (fmu,) = cache.glob("A*.fmu")
    from gear_fmu.fmu_info import tables_from_fmu

    tables = tables_from_fmu(fmu)
    assert tables["torque"][0] == 0.799 and tables["torque"][-1] == 79.9
    ecr = np.array(tables["etc"]["extended_contact_ratio"])
    assert ecr[0] < 2.0 < ecr[-1] and np.all(np.diff(ecr) > 0)  # one table across ECR = 2


def test_cache_list_and_clear(cache, capsys):
    assert main(["cache", "list"]) == 0
    assert f"0 FMU(s) in {cache}" in capsys.readouterr().out
    assert main(["sweep", "B-1.37", "--steps", "2", "--transient-cycles", "1", "--recorded-cycles", "1", "--json"]) == 0
    capsys.readouterr()
    assert main(["cache", "list"]) == 0
    assert f"1 FMU(s) in {cache}" in capsys.readouterr().out
    compiled = cache / "kernels" / "0123456789abcdef" / "__pycache__"
    compiled.mkdir(parents=True)
    (compiled / "gear_fmu_kernel.advance.nbi").write_bytes(b"index")
    libraries = list((cache / "kernel-libraries").rglob("gear_fmu_kernel*"))  # the FMU's build compiled one
    assert main(["cache", "clear"]) == 0
    assert f"removed {2 + len(libraries)} file(s)" in capsys.readouterr().out and not list(cache.glob("*.fmu"))
    assert not (cache / "kernels").exists() and not (cache / "kernel-libraries").exists()


def test_cache_location_is_in_the_help(cache, capsys):
    with pytest.raises(SystemExit):
        main(["--help"])
    assert str(cache) in "".join(capsys.readouterr().out.split())  # argparse wraps lines at hyphens


def test_start_values_accept_numpy_scalars_but_not_bool_for_numbers():
    import numpy as np

    from gear_fmu.systems.host import ParameterError, coerce_start_values

    declared = {"harmonics": ("Integer", "parameter"), "damping_ratio": ("Float64", "parameter"),
                "etc_enabled": ("Boolean", "parameter")}
    out = coerce_start_values(declared, {"harmonics": np.int64(8), "damping_ratio": np.float32(0.05),
                                         "etc_enabled": np.bool_(False)})
    assert out == {"harmonics": 8, "damping_ratio": pytest.approx(0.05), "etc_enabled": False}
    assert type(out["harmonics"]) is int and type(out["etc_enabled"]) is bool
    for name, bad in (("harmonics", True), ("damping_ratio", False), ("etc_enabled", 1), ("harmonics", 8.0)):
        with pytest.raises(ParameterError):
            coerce_start_values(declared, {name: bad})


def test_the_default_table_reaches_the_load_capacity_and_stays_below_four_loaded_pairs():
    """The top is the torque of a 1.5 GPa nominal contact stress for steel (scaled with E' for a
    softer material), cut (never rounded up) to three digits; the bottom 1 % of it; a torque asked
    for widens it, and one at or above the ECR = 3 torque (the model's limit) is refused."""
    from gear_fmu.export.build import DEFAULT_RANGE_TORQUES, default_table, default_torque_range, round_down
    from model import ContactRatioError, build_model, contact_ratio_torque, load_pair
    from model.capacity import pitch_contact_stress

    # cut, never rounded up: 0.999 x 100.7 = 100.6 must not become 101 (above the limit)
    assert round_down(100.5993) == 100.0 and round_down(50.2474) == 50.2 and round_down(0.0123456) == 0.0123
    for x in (100.5993, 99.96, 1.0049, 7.777e4):
        assert round_down(x) <= x
    for name, top in (("A", 79.9), ("B-1.37", 1120.0), ("fzg-c", 247.0)):
        pair = load_pair(name)
        table = default_table(pair)
        assert table.torque_range == (round_down(top / 100), top) and table.torques == DEFAULT_RANGE_TORQUES
        assert 1.49e9 < pitch_contact_stress(pair, top) <= 1.5e9  # at most 1.5 GPa: cut, not rounded up
    # the high-contact-ratio pair in acetal (E = 3 GPa): E'/E'_steel = 0.0156 of 1.5 GPa
    pair = load_pair(HCR, {"youngs_modulus": 3.0e9, "poisson_ratio": 0.35, "density": 1410.0})
    table = default_table(pair)
    assert pitch_contact_stress(pair, table.torque_range[1]) == pytest.approx(23.3e6, rel=0.01)
    assert "0.0233 GPa" in table.reason
    limit = contact_ratio_torque(build_model(pair), 3.0)
    assert default_torque_range(pair, covering=0.9 * limit) == (table.torque_range[0], 0.9 * limit)
    with pytest.raises(ContactRatioError, match="reaches 3"):
        default_torque_range(pair, covering=limit * 1.01)


def test_stiffness_over_the_hunting_period(capsys, tmp_path):
    import json as _json

    deviations = "[5e-6" + ",0.0" * 49 + "]"
    png = tmp_path / "h.png"
    assert main(["stiffness", "B-1.37", "--period", "hunting", "--set", f"pinion.flank_deviations={deviations}",
                 "--json", "--plot", str(png)]) == 0
    out = _json.loads(capsys.readouterr().out)
    assert out["cycles"] == 50 and len(out["static_transmission_error"]) == 5000 and png.stat().st_size > 20_000
    orders = {round(s["order"]): s["amplitude"] for s in out["spectrum"]}
    assert orders[1] > 0.05 * orders[50]  # the once-per-revolution impulse
    assert main(["stiffness", "B-1.37", "--set", f"pinion.flank_deviations={deviations}"]) == 0
    assert "warning: the one-cycle results describe the nominal teeth" in capsys.readouterr().err
    # the FMU carries them over the hunting period (tests/test_hunting_fmu.py checks its dynamics)
    assert main(["build", "B-1.37", "--set", f"pinion.flank_deviations={deviations}", "--torques", "3",
                 "-o", str(tmp_path / "x.fmu")]) == 0
    assert "hunting period of 50 mesh cycles" in capsys.readouterr().out


def test_the_default_sweep_range_follows_f_n():
    """0.2 f_n cut to one significant digit, 1.2 f_n rounded up to two."""
    assert resonance_range(2908.0) == (500.0, 3500.0)  # B-1.37 at 170 N.m: the range of earlier versions
    assert resonance_range(13000.0) == (2000.0, 16000.0)
    assert resonance_range(1000.0) == (200.0, 1200.0)
    assert resonance_range(99.3) == (10.0, 120.0)
    for fn in np.geomspace(50.0, 5e4, 37):
        low, high = resonance_range(fn)
        assert 0.1 * fn < low <= 0.2 * fn and 1.2 * fn <= high < 1.3 * fn


def test_a_given_range_that_misses_the_resonance_warns_once(fmus, capsys):
    fmu = str(fmus["B-1.37"].path)
    assert main(["sweep", fmu, "--fmin", "100", "--fmax", "400", "--steps", "2", "--direction", "up",
                 "--transient-cycles", "1", "--recorded-cycles", "1"]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("gear-fmu: warning: the sweep 100-400 Hz misses f_n/4 .. 1.2 f_n = 727-3490 Hz")
    assert "leave out --fmin/--fmax for 500-3500 Hz" in err[0]
    assert main(["sweep", fmu, "--fmin", "2000", "--fmax", "2100", "--steps", "2", "--direction", "up",
                 "--transient-cycles", "1", "--recorded-cycles", "1"]) == 0
    assert capsys.readouterr().err == ""
    assert main(["sweep", fmu, "--fmin", "4000"]) == 2
    _one_error_line(capsys, "--fmin 4000 Hz leaves no range against the default --fmax 3500 Hz", "give both")


def test_sweeping_a_source_only_fmu_says_how_to_get_a_binary(tmp_path, capsys):
    fmu = tmp_path / "src.fmu"
    assert main(["build", "B-1.37", "--runtime", "native", "--source-only", "-o", str(fmu)]) == 0
    capsys.readouterr()
    assert main(["sweep", str(fmu)]) == 2
    _one_error_line(capsys, "has no binary, so it cannot run here", "--source-only",
                    "'gear-fmu build B-1.37 --runtime native'")


@pytest.mark.parametrize("argv, fragment", [
    (["sweep", "B-1.37", "--bogus"], "unrecognized arguments: --bogus (see 'gear-fmu --help')"),
    ([], "the following arguments are required: command"),
    (["stiffness"], "the following arguments are required: pair (see 'gear-fmu stiffness --help')"),
    (["stiffness", "B-1.37", "--points", "x"], "argument --points: invalid int value: 'x'"),
    (["build", "B-1.37", "--runtime", "x"], "argument --runtime: invalid choice: 'x'"),
])
def test_argument_errors_are_one_line_that_points_to_the_help(argv, fragment, capsys):
    with pytest.raises(SystemExit) as done:
        main(argv)
    assert done.value.code == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert captured.out == "" and len(lines) == 1 and lines[0].startswith("gear-fmu: error: "), lines
    assert fragment in lines[0] and "--help')" in lines[0]


@pytest.mark.parametrize("argv, fragment", [
    (["stiffness", "B-1.37", "--points", "10000000"], "points P must be in [8, 100000] (got 10000000)"),
    (["stiffness", "B-1.37", "--points", "50000", "--harmonics", "1000"], "N <= 200 at this P"),
    (["stiffness", "B-1.37", "--points", "20000", "--period", "hunting"], "the limit is 500000"),
    (["sweep", "B-1.37", "--steps", "100000", "--transient-cycles", "1000"], "the limit is 2e+07, about 20 minutes"),
    (["sweep", "B-1.37", "--recorded-cycles", "5000", "--samples-per-cycle", "1024"], "samples per cycle"),
])
def test_work_is_bounded_before_it_starts(argv, fragment, capsys):
    """A size that would take gigabytes or hours is refused at once, with the limit and why (the
    issue: --points 10000000 ran for minutes towards 18 GB)."""
    assert main(argv) == 2
    _one_error_line(capsys, fragment)


def test_pairs_columns_line_up_for_long_names(capsys):
    assert main(["pairs"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert any(line.startswith("reducer-25-50 ") for line in lines)
    assert len({line.index(" ICR ") for line in lines}) == 1
