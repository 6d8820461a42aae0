"""The diagnostics pipeline: updates follow the data's time, not its chunking or arrival."""
from __future__ import annotations

import numpy as np
import pytest

from rotor_twin.config import DiagnosticsSection, build
from rotor_twin.pipeline import DiagnosticsPipeline, pick_channels, warm_up
from rotor_twin_msgs_py.blocks import SignalBlock

FS = 2000.0
F_ROT = 50.0


def _blocks(duration: float, n_per_block: int, quasi: bool = False) -> list[SignalBlock]:
    t = np.arange(1, int(duration * FS) + 1) / FS
    th = 2 * np.pi * F_ROT * t
    f2 = F_ROT * (0.5 * (np.sqrt(5) - 1)) if quasi else 0.5 * F_ROT
    x = 1e-5 * np.cos(th) + 4e-6 * np.cos(2 * np.pi * f2 * t)
    y = 1e-5 * np.sin(th) + 4e-6 * np.sin(2 * np.pi * f2 * t)
    y_all = np.column_stack([x, y, th, np.full_like(t, 2 * np.pi * F_ROT)])
    names, units = ("x_B", "y_B", "theta_rotor", "Omega_rotor"), ("m", "m", "rad", "rad/s")
    return [SignalBlock(t=t[i:i + n_per_block], y=y_all[i:i + n_per_block], names=names,
                        units=units, dt=1 / FS) for i in range(0, len(t), n_per_block)]


def _run(blocks, settings=None):
    s = settings or build(DiagnosticsSection, {"window": 2.0, "update_period": 0.5}, "d")
    p = DiagnosticsPipeline(s, {"shafts": [{"name": "rotor", "angle": "theta_rotor",
                                            "speed": "Omega_rotor"}]})
    out = []
    for b in blocks:
        out.extend(p.feed(b))
    return out


def _key(updates):
    return [(u.t, [(s.name, s.level, s.message, sorted(map(str, s.values.items())))
                   for s in u.statuses]) for u in updates]


def test_updates_do_not_depend_on_how_the_stream_is_chunked():
    a = _run(_blocks(5.0, 100))
    b = _run(_blocks(5.0, 37))  # blocks that straddle the update times
    c = _run(_blocks(5.0, 5000))  # one update time inside each block, several per block
    assert [u.t for u in a] == pytest.approx([0.5 * k for k in range(1, 11)])
    assert _key(a) == _key(b) == _key(c)


def test_not_enough_data_yet_then_a_period_2_verdict():
    ups = _run(_blocks(5.0, 100))
    first = {s.name: s for s in ups[0].statuses}
    assert first["regime"].level == 3 and "not enough data" in first["regime"].message
    last = {s.name: s for s in ups[-1].statuses}
    assert last["spectrum"].values["dominant_hz"] == pytest.approx(F_ROT, abs=0.05)
    assert last["spectrum"].values["whirl"] == "forward"
    assert last["poincare"].values["kind"] == "periodic" and last["poincare"].values["period"] == 2
    assert last["regime"].values["label"] == "period-2"
    assert ups[-1].flags == []


def test_quasi_periodic_stream_is_labelled_so():
    settings = build(DiagnosticsSection, {"window": 4.0, "update_period": 1.0}, "d")
    last = {s.name: s for s in _run(_blocks(8.0, 200, quasi=True), settings)[-1].statuses}
    assert last["poincare"].values["kind"] == "quasi_periodic"
    assert last["regime"].values["label"] == "quasi_periodic"


def test_a_replay_that_loops_starts_the_analysis_afresh():
    blocks = _blocks(3.0, 100)
    p = DiagnosticsPipeline(build(DiagnosticsSection, {"window": 2.0, "update_period": 0.5}, "d"),
                            {"shafts": [{"name": "rotor", "angle": "theta_rotor",
                                         "speed": "Omega_rotor"}]})
    first = [u for b in blocks for u in p.feed(b)]
    again = [u for b in blocks for u in p.feed(b)]  # time jumps back to the start
    assert _key(again) == _key(first)


def test_channel_choice_and_a_clear_error_for_a_missing_channel():
    names, units = ("theta", "x_B", "y_B", "Fx_B"), ("rad", "m", "m", "N")
    assert pick_channels(names, units, []) == ["x_B", "y_B"]
    assert pick_channels(names, units, ["Fx_B"]) == ["Fx_B"]
    with pytest.raises(KeyError, match="no channel 'z'"):
        pick_channels(names, units, ["z"])


def test_combination_resonance_flag_rises_with_dwell_and_hysteresis():
    """Two shafts at λ = 1.2; a strong 2 f1 - f2 line near a natural frequency from t = 4 s."""
    fs, f1, f2 = 1000.0, 30.0, 36.0
    t = np.arange(1, 12001) / fs
    comb = np.where((t > 4.0) & (t < 9.0), 3e-6, 0.0)  # on from 4 s to 9 s
    x = 1e-5 * np.cos(2 * np.pi * f1 * t) + 4e-6 * np.cos(2 * np.pi * f2 * t) \
        + comb * np.cos(2 * np.pi * (2 * f1 - f2) * t)
    y = 1e-5 * np.sin(2 * np.pi * f1 * t) + 4e-6 * np.sin(2 * np.pi * f2 * t) \
        + comb * np.sin(2 * np.pi * (2 * f1 - f2) * t)
    data = np.column_stack([x, y, 2 * np.pi * f1 * t, np.full_like(t, 2 * np.pi * f1),
                            2 * np.pi * f2 * t, np.full_like(t, 2 * np.pi * f2)])
    names = ("x_D", "y_D", "theta_LP", "Omega_LP", "theta_HP", "Omega_HP")
    units = ("m", "m", "rad", "rad/s", "rad", "rad/s")
    info = {"shafts": [{"name": "LP", "angle": "theta_LP", "speed": "Omega_LP"},
                       {"name": "HP", "angle": "theta_HP", "speed": "Omega_HP"}],
            "base_frequencies_hz": {"f_LP": f1, "f_HP": f2},
            "natural_frequencies_hz": {"mode_1": 24.4}}
    s = build(DiagnosticsSection, {"window": 1.0, "update_period": 0.5}, "d")
    pipe = DiagnosticsPipeline(s, info)
    ups = []
    for i in range(0, t.size, 50):
        ups += pipe.feed(SignalBlock(t=t[i:i + 50], y=data[i:i + 50], names=names, units=units,
                                     dt=1 / fs))
    on = [u.t for u in ups if "combination_resonance" in u.flags]
    assert on, [({x.name: x for x in u.statuses}["combination"].message) for u in ups]
    # raised only after the line has been there for the dwell (2.5 update periods) ...
    assert 4.0 + 1.25 <= on[0] <= 4.0 + 1.0 + 1.25 + 0.5
    # ... labelled, and cleared again after the line has gone, also after the dwell
    st = {x.name: x for x in ups[int(on[0] / 0.5) - 1].statuses}["combination"]
    assert "2*f_LP-f_HP" in st.message
    assert 9.0 + 1.25 <= on[-1] + 0.5 <= 9.0 + 1.0 + 1.25 + 0.5
    np.testing.assert_allclose(np.diff(on), 0.5)  # one contiguous episode: no flapping


@pytest.mark.parametrize("tone, expected", [(0.0, "period-1"), (0.1, "quasi_periodic")])
def test_interpolation_error_is_not_taken_for_a_small_torus(tone, expected):
    """A harmonic-rich orbit strobed at 11.7 samples per period, with or without a 10 % second
    incommensurate tone (x-y probe pair in metres, as a proximity-probe pair would give)."""
    fs, f = 20000.0, 1713.0  # incommensurate: the strobe falls at every sampling phase
    t = np.arange(1, 40001) / fs
    ph = 2 * np.pi * f * t
    ph2 = ph * (np.sqrt(2) - 1) / 7
    x = np.cos(ph) + 0.3 * np.cos(2 * ph + 0.4) + 0.1 * np.cos(3 * ph + 1.0) + tone * np.cos(ph2)
    y = np.sin(ph) + 0.3 * np.sin(2 * ph + 0.4) + 0.1 * np.sin(3 * ph + 1.0) + tone * np.sin(ph2)
    data = np.column_stack([x * 1e-5, y * 1e-5, ph, np.full_like(t, 2 * np.pi * f)])
    names, units = ("x_B", "y_B", "theta_mesh", "omega_mesh"), ("m", "m", "rad", "rad/s")
    s = build(DiagnosticsSection, {"window": 1.0, "update_period": 1.0}, "d")
    pipe = DiagnosticsPipeline(s, {"shafts": [{"name": "mesh", "angle": "theta_mesh",
                                               "speed": "omega_mesh"}]})
    ups = []
    for i in range(0, t.size, 1000):
        ups += pipe.feed(SignalBlock(t=t[i:i + 1000], y=data[i:i + 1000], names=names,
                                     units=units, dt=1 / fs))
    last = {x.name: x for x in ups[-1].statuses}
    assert last["regime"].values["label"] == expected, last["poincare"]


def test_embedding_is_reused_while_the_signal_stays_put_and_rechosen_when_it_moves(monkeypatch):
    import rotor_twin.analysis.lyapunov as L

    calls: list[int] = []
    real = L.choose_embedding
    monkeypatch.setattr(L, "choose_embedding", lambda *a, **k: calls.append(1) or real(*a, **k))
    fs, n = 2000.0, 100
    t = np.arange(1, int(24.0 * fs) + 1) / fs
    f = np.where(t < 12.0, 20.0, 40.0)  # the dominant line doubles at t = 12 s
    ph = 2 * np.pi * np.cumsum(f) / fs
    y_all = np.column_stack([np.cos(ph) + 0.3 * np.cos(0.37 * ph), np.sin(ph)])
    blocks = [SignalBlock(t=t[i:i + n], y=y_all[i:i + n], names=("x_B", "y_B"), units=("m", "m"),
                          dt=1 / fs) for i in range(0, len(t), n)]

    def run(every):
        calls.clear()
        s = build(DiagnosticsSection, {"window": 4.0, "update_period": 1.0, "lyapunov_every": 1,
                                       "embedding_every": every}, "d")
        lyap = [(u.t, st.values) for u in _run(blocks, s) for st in u.statuses
                if st.name == "lyapunov" and st.level == 0]
        assert sum(v["t_estimate"] == tt for tt, v in lyap) >= 20  # λ at every update
        return lyap, len(calls)

    # only the jump of the dominant line makes a fresh choice: one at the start, one after it
    lyap, n_calls = run(1000)
    assert n_calls == 2
    before = {v["delay"] for tt, v in lyap if tt <= 12.0}
    after = {v["delay"] for tt, v in lyap if tt >= 16.0}
    assert len(before) == 1 and len(after) == 1 and before != after
    # on the schedule: every 4th estimate chooses afresh (24 updates: 6 choices)
    _, n_calls = run(4)
    assert 5 <= n_calls <= 7


def test_warm_up_runs_every_analysis_on_both_kinds_of_section():
    # the diagnostics node's start-up run: every analysis must succeed (an ERROR or a STALE
    # status would mean a path was not exercised), the forced signal through the
    # stroboscopic section, the autonomous one through the hyperplane
    from rotor_twin_msgs_py.diagnostics import OK, WARN

    ups = warm_up(build(DiagnosticsSection, {"window": 8.0, "lyapunov_min_samples": 20000},
                        "diagnostics"))
    assert len(ups) == 2
    for u in ups:
        assert [s.name for s in u.statuses] == ["spectrum", "poincare", "lyapunov",
                                                "combination", "regime"]
        assert all(s.level in (OK, WARN) for s in u.statuses), [s.message for s in u.statuses]
        assert "λ_max" in u.statuses[2].message
    kinds = [u.statuses[1].message for u in ups]
    assert "stroboscopic" in kinds[0] and "hyperplane" in kinds[1]
    assert "quasi_periodic" in kinds[0] and "quasi_periodic" in ups[0].statuses[4].message
