"""Thesis §3.3 / Table 3.2 (design A): the conventional guard A deck (data/decks/guard_a) struck
by the 1000 kg rigid car at 50 km/h as a moving planar rigid wall, run to 0.1 s.

Checks a clean energy balance and reports peak acceleration, peak intrusion and absorbed energy
beside Table 3.2's design-A row (2160 m/s^2, 0.05 m, 91.1 % at 50 km/h). The deck is the
contact-free version of the thesis model (no deformable car, no contact, no self-contact of the
tubes, assumed dimensions: data/decks/guard_a/README.md), so the numbers are reported and bounded
by physics, not matched to the table.
"""
import json
import os

import numpy as np
import pytest

import underride

DATA = os.environ.get("UNDERRIDE_DATA_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "data"))
GUARD = os.path.join(DATA, "decks", "guard_a", "guard_a.k")
TABLE_3_2_A_50KMH = {"accel_peak_ms2": 2160.0, "intrusion_m": 0.05, "energy_absorbed_pct": 91.1}


def guard_a_measures(wall: dict, mass: float, v0: float) -> dict:
    """Table 3.2's measures from the moving wall's history (rwforc columns as numpy arrays).

    The car's deceleration is the wall force over its mass. The constraint wall stops each node
    it meets within one step, so the raw force has impulsive spikes; the deceleration averaged
    over 0.5 ms and 1 ms windows (the change of the car's velocity) is reported beside it.
    """
    t, v = wall["time"], wall["velocity"]
    out = {"accel_peak_raw_ms2": float(np.max(wall["normal"])) / mass,
           "intrusion_m": float(np.max(wall["displacement"])),
           "intrusion_time_s": float(t[int(np.argmax(wall["displacement"]))]),
           "car_velocity_end_ms": float(v[-1])}
    for name, win in (("accel_peak_0p5ms_ms2", 5.0e-4), ("accel_peak_1ms_ms2", 1.0e-3)):
        grid = np.arange(0.0, t[-1], win)
        out[name] = float(np.max(-np.diff(np.interp(grid, t, v)) / win))
    out["energy_absorbed_pct"] = 100.0 * (1.0 - (v[-1] / v0) ** 2)
    return out


@pytest.mark.slow
def test_guard_a_50kmh_energy_balance_and_table_3_2(tmp_path):
    threads = int(os.environ.get("UNDERRIDE_FE_THREADS", "2"))
    r = underride.fe.run(GUARD, out=tmp_path / "guard_a", threads=threads)
    s = r.summary
    assert s["normal"], s["message"]
    assert s["end_time"] == pytest.approx(0.1, abs=1e-5)  # the last step may pass ENDTIM
    # Clean energy balance: total (kinetic + internal + hourglass + rigid-wall work) over the
    # initial kinetic energy within 0.2 % over the whole plastic run (~7e4 cycles; measured
    # 1.00000-1.00004 with the central difference's own kinetic energy and the wall impulses
    # booked against it, docs/fe.md; 1.000-1.010 with the earlier estimates).
    assert 0.998 < s["energy_ratio_min"] and s["energy_ratio_max"] < 1.002
    wall_info = r.model["rigid_walls"][0]
    m = guard_a_measures(r.wall(1), wall_info["mass"], wall_info["v0"])
    m.update({"cycles": s["cycles"], "wall_time_s": s["wall_time_s"], "threads": threads,
              "energy_ratio_min": s["energy_ratio_min"], "energy_ratio_max": s["energy_ratio_max"],
              "hourglass_over_internal_end": s["hourglass_energy_final"] / s["internal_energy_final"],
              "table_3_2_design_a_50kmh": TABLE_3_2_A_50KMH})
    (tmp_path / "guard_a_report.json").write_text(json.dumps(m, indent=2))
    print("\nguard A at 50 km/h: this deck | Table 3.2 design A")
    print(f"  peak acceleration {m['accel_peak_raw_ms2']:9.0f} m/s^2 raw, {m['accel_peak_0p5ms_ms2']:.0f} (0.5 ms),"
          f" {m['accel_peak_1ms_ms2']:.0f} (1 ms) | {TABLE_3_2_A_50KMH['accel_peak_ms2']:.0f}")
    print(f"  peak intrusion    {m['intrusion_m']:9.3f} m at {m['intrusion_time_s']:.4f} s | {TABLE_3_2_A_50KMH['intrusion_m']}")
    print(f"  energy absorbed   {m['energy_absorbed_pct']:9.1f} %  | {TABLE_3_2_A_50KMH['energy_absorbed_pct']}")
    # Physics: the guard stops the car before it passes under the 600 mm arms (the car rebounds),
    # the averaged deceleration is positive, and the guard absorbs at most all the kinetic energy.
    assert 0.0 < m["intrusion_m"] < 0.6
    assert m["car_velocity_end_ms"] < 0.0
    assert m["accel_peak_1ms_ms2"] > 0.0
    assert 0.0 < m["energy_absorbed_pct"] <= 100.0
