"""The CLI contract: keys, units and error messages of ``gear-fmu``."""

import json

from gear_fmu.cli import main


def test_pairs(capsys):
    assert main(["pairs", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert {r["name"] for r in rows} == {"A", "B-1.37", "B-1.75", "B-1.77"}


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
    assert main(["stiffness", "B-1.77", "--torque", "700"]) == 2
    assert "third" in capsys.readouterr().err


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
