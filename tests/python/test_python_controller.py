# SPDX-License-Identifier: BSD-3-Clause
"""ehs.Controller with the whole input and output of the C ABI (ehs_rt_input / ehs_rt_output):
streamed setpoint and derivatives, enable, statuses, k_d and the named diagnostics, in step and in
step_many. Run by tests/python/python_api.cmake with PYTHONPATH=<build>/python and EHS_SOURCE_DIR."""
import math

import numpy as np
import pytest

import ehs


def controller(name="experiment_1khz"):
    return ehs.Controller(ehs.load(ehs.data_path("paper", name + ".toml")))


def test_step_returns_the_whole_output():
    c = controller()
    out = c.step(1e-3, 0.0)
    assert set(out) == {"current_mA", "reference_m", "status", "status_code", "k_d", "diagnostics"}
    names = [d["name"] for d in c.diagnostics()]
    assert names == ["z1_hat", "z2_hat", "z3_hat", "z4_hat", "k_d"]
    assert list(out["diagnostics"]) == names
    assert all(math.isfinite(v) for v in out["diagnostics"].values())
    assert out["status"] == "ok" and out["status_code"] == 0


def test_streamed_setpoint_enable_and_statuses():
    c = controller()
    out = c.step(1e-3, 0.0, setpoint_m=0.005, setpoint_velocity_m_s=0.0, setpoint_acceleration_m_s2=0.0,
                 setpoint_jerk_m_s3=0.0)
    assert out["reference_m"] == 0.005  # all derivatives given: used as they are
    off = c.step(2e-3, 0.0, setpoint_m=0.005, enabled=False)
    assert off["status"] == "disabled" and off["current_mA"] == 0.0
    bad = c.step(3e-3, float("nan"))
    assert bad["status"] == "non_finite_position" and bad["status_code"] < 0 and math.isfinite(bad["current_mA"])
    with pytest.raises(ValueError, match="unknown input field 'setpoint'.*setpoint_m"):
        c.step(4e-3, 0.0, setpoint=0.1)


def test_step_many_full_equals_step_by_step():
    n = 300
    t = np.arange(1, n + 1) * 1e-3
    y = 0.002 * np.sin(2 * np.pi * t)
    y[100] = np.nan
    sp = np.where(t > 0.15, 0.004, np.nan)
    en = np.where((t > 0.2) & (t < 0.22), 0.0, 1.0)
    a = controller()
    many = a.step_many(t, y, full=True, setpoint_m=sp, enabled=en)
    b = controller()
    for i in range(n):
        kw = {"enabled": bool(en[i])}
        if not math.isnan(sp[i]):
            kw["setpoint_m"] = sp[i]
        o = b.step(t[i], y[i], **kw)
        assert many["current_mA"][i] == o["current_mA"], i
        assert many["reference_m"][i] == o["reference_m"], i
        assert many["status"][i] == o["status_code"], i
        assert many["k_d"][i] == o["k_d"], i
        for name, v in o["diagnostics"].items():
            assert many["diagnostics"][name][i] == v, (i, name)
    codes = set(many["status"].tolist())
    assert -1 in codes and 5 in codes  # non_finite_position, disabled (ehs_rt.h's codes)
    assert (many["k_d"][many["status"] == 5] == 0).all()  # the output's k_d: 0 while disabled
    # Without full: the currents only, as before.
    assert np.array_equal(controller().step_many(t, y, setpoint_m=sp, enabled=en), many["current_mA"])
    with pytest.raises(ValueError, match="setpoint_m must be a 1-D array as long as times_s"):
        controller().step_many(t, y, setpoint_m=sp[:10])
    with pytest.raises(ValueError, match="unknown input field 'velocity'"):
        controller().step_many(t, y, velocity=y)
