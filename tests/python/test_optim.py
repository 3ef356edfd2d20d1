"""Optimisation commands and Python API (underride optimize / pareto / fit, underride.optim):
output contracts, usage errors, and the Python mirror of the CLI. The physics is tested in C++
(tests/validation/optim)."""
import json
import os

import pytest

import underride.optim as uo

DATA = os.environ.get("UNDERRIDE_DATA_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "data"))
TARGETS = os.path.join(DATA, "references", "thesis-hil", "targets.toml")
TWO_VARS = ["--var", "damper.damping_ratio=0.1:2", "--var", "spring.k11=1e5:1e7"]


def test_optimize_json_contract(cli, tmp_path):
    out = tmp_path / "opt"
    p = cli("optimize", "--preset", "thesis-arbitrary", "--constraints", "0.15,0.75", "--solver",
            "nlopt_slsqp", *TWO_VARS, "--json", "--out", out)
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    for key in ("status", "design", "objective", "mu_d", "mu_a", "mu_e", "evaluations", "wall_time_s", "start"):
        assert key in d, key
    for key in ("design", "objective", "mu_d", "mu_a", "mu_e"):
        assert key in d["start"], key
    assert set(d["design"]) == {"damper.damping_ratio", "spring.k11"}
    assert d["status"] == "solved"
    assert d["mu_d"] <= 0.15 * (1 + 1e-6) and d["mu_a"] <= 0.75 * (1 + 1e-6)
    assert d["objective"] < d["start"]["objective"]
    assert d["weights"] == [6.67, 1.33, 1.2]  # thesis set 2 (MODEL.md section 5)
    assert "thesis_printed" in d and d["thesis_printed"]["feasible"] is False
    assert (out / "result.json").exists()
    optimum = (out / "optimum.toml").read_text()
    assert "k11" in optimum and "damping_ratio" in optimum
    # The written optimum is a loadable case that reproduces the optimal performance.
    q = cli("impact", out / "optimum.toml", "--json")
    assert q.returncode == 0, q.stderr
    assert abs(json.loads(q.stdout)["mu_d"] - d["mu_d"]) < 1e-6


def test_optimize_table_and_progress(cli):
    p = cli("optimize", "--preset", "thesis-arbitrary", "--constraints", "0.2,0.5", "--solver", "nlopt_cobyla",
            *TWO_VARS)
    assert p.returncode == 0, p.stderr
    assert "design variable" in p.stdout and "Table 3.3 printed" in p.stdout and "objective U" in p.stdout


def test_optimize_usage_errors(cli, tmp_path):
    p = cli("optimize", "--preset", "thesis-arbitrary")
    assert p.returncode == 2 and "--constraints" in p.stderr
    p = cli("optimize", "--preset", "thesis-arbitrary", "--constraints", "0.1")
    assert p.returncode == 2 and "wrong number of values" in p.stderr
    p = cli("optimize", "--preset", "thesis-arbitrary", "--constraints", "0.1,1", "--solver", "ipop")
    assert p.returncode == 2 and "did you mean 'ipopt'" in p.stderr and "nlopt_slsqp" in p.stderr
    p = cli("optimize", "--preset", "thesis-arbitrary", "--constraints", "0.1,1", "--var", "spring.k13=0:1")
    assert p.returncode == 2 and "did you mean 'spring.k1" in p.stderr
    bad = tmp_path / "sc.toml"
    bad.write_text("[scenarios.a]\nimpact.speed_kmh = 30\nwieght = 2\n")
    p = cli("optimize", "--preset", "thesis-arbitrary", "--constraints", "0.1,1", "--scenarios", bad)
    assert p.returncode == 2 and f"{bad}:3" in p.stderr and "weight" in p.stderr
    assert "Traceback" not in p.stderr and "terminate" not in p.stderr


def test_optimize_scenarios(cli, tmp_path):
    sc = tmp_path / "speeds.toml"
    sc.write_text("aggregate = \"worst_case\"\n[scenarios.s30]\nimpact.speed_kmh = 30\n"
                  "[scenarios.s50]\nimpact.speed_kmh = 50\n")
    p = cli("optimize", "--preset", "thesis-arbitrary", "--constraints", "0.2,1.5", "--solver", "nlopt_slsqp",
            *TWO_VARS, "--scenarios", sc, "--json")
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert [s["name"] for s in d["scenarios"]] == ["s30", "s50"]
    assert d["objective"] == pytest.approx(max(s["objective"] for s in d["scenarios"]), rel=1e-9)


def test_pareto_csv_png(cli, tmp_path):
    out = tmp_path / "par"
    p = cli("pareto", "--preset", "thesis-arbitrary", "--mu-d", "0.1,0.15", *TWO_VARS, "--out", out, "--plot")
    assert p.returncode == 0, p.stderr
    lines = (out / "pareto.csv").read_text().splitlines()
    header = lines[0].split(",")
    assert header[:9] == ["epsilon", "intrusion_limit_m", "feasible", "mu_d", "mu_a", "mu_e", "intrusion_max_m",
                          "accel_peak_ms2", "bound_accel_ms2"]
    assert len(lines) == 3
    assert (out / "pareto.png").stat().st_size > 1000
    p = cli("pareto", "--preset", "thesis-arbitrary", "--range", "0.2:0.1:3")
    assert p.returncode == 2 and "invalid range" in p.stderr


def test_fit_json_contract(cli):
    p = cli("fit", "--preset", "thesis-hil-damper", "--target", TARGETS, "--json")
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    for key in ("status", "parameters", "residuals", "std_error", "sensitivity", "targets"):
        assert key in d, key
    assert d["status"] == "converged"
    assert set(d["parameters"]) == {"spring.k11", "spring.k12"}
    assert len(d["residuals"]) == 8
    p = cli("fit", "--preset", "thesis-hil-damper")
    assert p.returncode == 2 and "--target" in p.stderr


def test_python_mirrors_cli(cli):
    assert uo.solvers() == sorted(uo.solvers()) and "ipopt" in uo.solvers()
    variables = [("damper.damping_ratio", 0.1, 2.0), ("spring.k11", 1e5, 1e7)]
    r = uo.optimize("thesis-arbitrary", constraints=(0.15, 0.75), solver="nlopt_slsqp", variables=variables)
    p = cli("optimize", "--preset", "thesis-arbitrary", "--constraints", "0.15,0.75", "--solver", "nlopt_slsqp",
            *TWO_VARS, "--json")
    d = json.loads(p.stdout)
    assert r["objective"] == pytest.approx(d["objective"], rel=1e-9)
    assert r["design"] == pytest.approx(d["design"], rel=1e-9)
    assert r["start"]["objective"] == pytest.approx(d["start"]["objective"], rel=1e-9)
    e = uo.evaluate("thesis-arbitrary", r["design"], constraints=(0.15, 0.75))
    assert e["objective"] == pytest.approx(r["objective"], rel=1e-12)
    front = uo.pareto("thesis-arbitrary", [0.15], variables=variables)
    assert front[0]["epsilon"] == 0.15 and front[0]["mu_d"] <= 0.15 * (1 + 1e-6)
    table = uo.pareto_table(front)
    assert table["mu_a"][0] == pytest.approx(front[0]["mu_a"])
    fig = uo.plot_pareto(table)
    assert fig.axes[0].get_xlabel() == "maximum intrusion (m)"
    f = uo.fit("thesis-hil-damper", TARGETS)
    assert f["status"] == "converged" and len(f["residuals"]) == 8
    with pytest.raises(Exception, match="unknown optimisation solver"):
        uo.optimize("thesis-arbitrary", constraints=(0.1, 1.0), solver="nope")


LUMPED_TARGETS = """[fit]
parameters = ["springs.front_frame.force_scale"]
lower = [0.5]
upper = [2.0]
"""


def test_lumped_case_routes_to_the_lumped_model(cli, tmp_path):
    # Targets from the lumped car's own run with a 15 % stronger front frame; fitted from 1.0.
    p = cli("impact", "--preset", "lumped-rigid-barrier", "--set", "springs.front_frame.force_scale=1.15", "--json")
    assert p.returncode == 0, p.stderr
    ref = json.loads(p.stdout)
    text = LUMPED_TARGETS
    for q in ("body_accel_peak_ms2", "event_duration_s", "body_displacement_max_m"):
        text += f'[targets.{q}]\nquantity = "{q}"\nvalue = {ref[q]!r}\n'
    text += f'[targets.frame]\nquantity = "plastic_energy_frac.front_frame"\nvalue = {ref["plastic_energy_frac"]["front_frame"]!r}\n'
    targets = tmp_path / "lumped_targets.toml"
    targets.write_text(text)
    p = cli("fit", "--preset", "lumped-rigid-barrier", "--target", targets, "--json")
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["model"] == "lumped_impact" and d["status"] == "converged"
    assert d["parameters"]["springs.front_frame.force_scale"] == pytest.approx(1.15, rel=1e-5)
    f = uo.fit("lumped-rigid-barrier", str(targets))
    assert f["model_name"] == "lumped_impact"
    assert f["parameters"]["springs.front_frame.force_scale"] == pytest.approx(1.15, rel=1e-5)
    # An unknown lumped quantity names the available ones.
    targets.write_text(LUMPED_TARGETS + '[targets.x]\nquantity = "body_accel_peek_ms2"\nvalue = 1.0\n')
    p = cli("fit", "--preset", "lumped-rigid-barrier", "--target", targets)
    assert p.returncode == 2 and "body_accel_peak_ms2" in p.stderr and "Traceback" not in p.stderr


def test_oblique_scenarios_equal_underride_impact(cli, tmp_path):
    scen = os.path.join(DATA, "scenarios", "oblique-50kmh-0-15-30.toml")
    out = tmp_path / "obl"
    p = cli("optimize", "--preset", "thesis-arbitrary", "--constraints", "0.15,0.8", "--var",
            "damper.damping_ratio=0.1:2", "--var", "spring.k11=5e4:1e7", "--scenarios", scen, "--json", "--out", out)
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["model"] == "rigid_impact"
    assert [s["name"] for s in d["scenarios"]] == ["a0", "a15", "a30"]
    assert d["mu_d"] <= 0.15 * (1 + 1e-6) and d["mu_a"] <= 0.8 * (1 + 1e-6)
    # Each scenario re-run by `underride impact` on the written optimum: the evaluator uses BDF,
    # the case Adams, both at rtol 1e-9, so they agree to the integration error (1e-5 relative).
    for s, angle in zip(d["scenarios"], (0, 15, 30)):
        q = cli("impact", out / "optimum.toml", "--set", f"impact.angle_deg={angle}", "--json")
        assert q.returncode == 0, q.stderr
        r = json.loads(q.stdout)
        for k in ("mu_d", "mu_a", "mu_e", "yaw_max_deg", "intrusion_max_m"):
            assert s[k] == pytest.approx(r[k], rel=1e-5, abs=1e-9), (angle, k)


def test_python_pulse_and_restart_options_mirror_cli(cli):
    # --pulse-samples 0 (mu_a by its maximum only) and --restarts 0, the same from Python.
    variables = [("damper.damping_ratio", 0.1, 2.0), ("spring.k11", 1e5, 1e7)]
    r = uo.optimize("thesis-arbitrary", constraints=(0.15, 0.75), solver="nlopt_slsqp", variables=variables,
                    pulse_samples=0, restarts=0)
    p = cli("optimize", "--preset", "thesis-arbitrary", "--constraints", "0.15,0.75", "--solver", "nlopt_slsqp",
            *TWO_VARS, "--pulse-samples", "0", "--restarts", "0", "--json")
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert r["objective"] == pytest.approx(d["objective"], rel=1e-9)
    assert r["design"] == pytest.approx(d["design"], rel=1e-9)
    with pytest.raises(Exception, match="pulse samples"):
        uo.optimize("thesis-arbitrary", constraints=(0.15, 0.75), variables=variables, pulse_samples=-1)
