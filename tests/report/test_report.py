"""The report: every figure from a bag, labels that match the analysis, missing panels explained."""
from __future__ import annotations

import argparse
import base64
import math
from pathlib import Path

import numpy as np
import pytest
from matplotlib import image as mpimg

from rotor_twin import __version__
from rotor_twin import analysis as A
from rotor_twin.config import load_scenario
from rotor_twin.offline import simulate_to_bag
from rotor_twin.pipeline import Update
from rotor_twin.report import figures as F
from rotor_twin.report.html import write_report
from rotor_twin.report.panels import flag_bands, pretty_combination
from rotor_twin.report.style import si_scale
from rotor_twin_msgs_py import topics as T
from rotor_twin_msgs_py.diagnostics import ERROR, OK, WARN, Status

ROOT = Path(__file__).resolve().parents[2]
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


# ------------------------------------------------------------------------------ fixtures
@pytest.fixture(scope="module")
def torus(tmp_path_factory):
    """config/default.yaml (gear-coupling torus), 4 s at 2 kHz, and its report."""
    d = tmp_path_factory.mktemp("torus")
    sc = load_scenario(ROOT / "config/default.yaml", overrides={"simulation.sample_rate": 2000.0})
    simulate_to_bag(sc, d / "bag", 4.0)
    return d / "bag", write_report(d / "bag", d / "report")


@pytest.fixture(scope="module")
def ramp(tmp_path_factory):
    """tests/scenarios/report_ramp.yaml: a 1100 -> 1500 rad/s run-up in 4 s, and its report."""
    d = tmp_path_factory.mktemp("ramp")
    simulate_to_bag(load_scenario(ROOT / "tests/scenarios/report_ramp.yaml"), d / "bag")
    return d / "bag", write_report(d / "bag", d / "report")


F1, F2, A1, A2, FS = 30.0, 47.5, 40e-6, 12e-6, 1000.0


def _write_bare_bag(path: Path, keyphasor: bool = False) -> None:
    """Only /rotor_twin/signals with x/y in m: no scenario, no forces, no angle channel; with
    ``keyphasor`` also once-per-rev TimeReference events of a shaft turning at F1."""
    from rotor_twin.bag.writer import BagWriter, jazzy_typestore
    from rotor_twin_msgs_py.blocks import SignalBlock, block_to_rosbags, seconds_to_stamp
    from rotor_twin_msgs_py.qos import profile

    ts = jazzy_typestore()
    rng = np.random.default_rng(1)
    n_blk, dt = 50, 1.0 / FS
    with BagWriter(path) as bag:
        bag.add_topic(T.SIGNALS.name, T.SIGNALS.msgtype, profile(T.SIGNALS.qos))
        if keyphasor:
            bag.add_topic(T.KEYPHASOR.name, T.KEYPHASOR.msgtype, profile(T.KEYPHASOR.qos))
            TR, H = ts.types["sensor_msgs/msg/TimeReference"], ts.types["std_msgs/msg/Header"]
            Time = ts.types["builtin_interfaces/msg/Time"]
            for k in range(1, int(4.0 * F1)):
                tk = k / F1
                st = seconds_to_stamp(tk, Time)
                bag.write_msg(T.KEYPHASOR.name, int(round(tk * 1e9)),
                              TR(header=H(stamp=st, frame_id="x"), time_ref=st, source="spindle"))
        for k in range(80):  # 4 s
            t = (k * n_blk + np.arange(1, n_blk + 1)) * dt
            x = A1 * np.cos(2 * np.pi * F1 * t) + A2 * np.cos(2 * np.pi * F2 * t)
            y = A1 * np.sin(2 * np.pi * F1 * t) - A2 * np.sin(2 * np.pi * F2 * t)
            yy = np.column_stack([x, y]) + 1e-8 * rng.normal(size=(n_blk, 2))
            blk = SignalBlock(t=t, y=yy, names=("x_P", "y_P"), units=("m", "m"), dt=dt)
            bag.write_msg(T.SIGNALS.name, int(round(t[-1] * 1e9)), block_to_rosbags(blk, ts))


@pytest.fixture(scope="module")
def bare(tmp_path_factory):
    d = tmp_path_factory.mktemp("bare")
    _write_bare_bag(d / "bag")
    return d / "bag", write_report(d / "bag", d / "report")


# ------------------------------------------------------------------------------ helpers
def _check_png(path: Path) -> np.ndarray:
    raw = path.read_bytes()
    assert raw[:8] == PNG_SIGNATURE, path
    assert len(raw) > 8_000, (path, len(raw))
    img = mpimg.imread(path)
    assert img.ndim == 3 and img.shape[0] > 200 and img.shape[1] > 300
    rgb = img[..., :3].reshape(-1, 3)
    assert rgb.std(axis=0).max() > 0.05, f"{path} is (nearly) a single colour"
    # more than background + one colour: at least a few distinct colours are drawn
    assert np.unique(np.round(rgb[:: max(1, rgb.shape[0] // 20000)] * 16), axis=0).shape[0] > 8
    return img


def _read_window(bag: Path, channels: list[str], t0: float, t1: float):
    """Independent read of the bag: the samples of ``channels`` with t0 <= t <= t1."""
    from rotor_twin.bag.reader import open_bag
    from rotor_twin_msgs_py.blocks import msg_to_block

    ts, ys = [], []
    with open_bag(bag) as b:
        for m in b.messages([T.SIGNALS.name]):
            blk = msg_to_block(m.decoded)
            ts.append(blk.t)
            ys.append(np.column_stack([blk.column(c) for c in channels]))
    t, y = np.concatenate(ts), np.concatenate(ys)
    keep = (t >= t0 - 1e-12) & (t <= t1 + 1e-12)
    return t[keep], y[keep]


# ------------------------------------------------------------------------------ the torus bag
def test_torus_report_has_the_page_and_every_figure(torus):
    bag, res = torus
    assert set(res.figures) == {"traces", "orbits", "spectrum", "poincare", "regime"}
    assert "constant" in res.missing["waterfall"]  # constant speed: the waterfall is explained
    assert not res.ramp
    page = res.html.read_text()
    for key, path in res.figures.items():
        assert path.parent == res.out_dir
        _check_png(path)
        # the page embeds exactly this PNG as a data URI
        assert base64.b64encode(path.read_bytes()).decode() in page, key
    assert page.count("data:image/png;base64,") == len(res.figures)
    assert res.missing["waterfall"] in page.replace("&lt;", "<").replace("&gt;", ">")
    # header: traceable to scenario, model, parameters and software version
    assert "default" in page and "gear_coupling_rotor" in page and "Brommundt" in page
    assert f"rotor-twin {__version__}" in page
    assert "e_U = 3.2e-05" in page and "m_a = 1" in page
    assert res.header["report_software"] == f"rotor-twin {__version__}"


def test_torus_peak_labels_match_an_independent_analysis(torus):
    bag, res = torus
    assert res.spectrum_channel == "x_B"
    t0, t1 = res.spectrum_window
    t, y = _read_window(bag, ["x_B", "y_B", "theta_rotor"], t0, t1)
    fs = 1.0 / np.median(np.diff(t))
    # the report reads the spectrum at the line spacing the live diagnostics used
    live = next(s for s in res.analysis.updates[-1].statuses if s.name == "spectrum")
    assert res.spectrum_resolution == pytest.approx(live.values["resolution_hz"], rel=1e-12)
    spec = A.amplitude_spectrum(y[:, 0], fs, resolution=res.spectrum_resolution)
    peaks = A.find_peaks(spec, max_peaks=12)  # as the live pipeline
    speed = A.shaft_speed(t, y[:, 2])
    ol = A.label_orders(peaks, {"rotor": speed}).labels("rotor")
    assert len(res.peak_labels) == len(peaks.peaks) > 3
    np.testing.assert_allclose([p.frequency for p in res.peak_labels], peaks.frequencies,
                               rtol=1e-12)
    assert [p.order for p in res.peak_labels] == ol
    # what the figure shows is these labels (one base frequency: no combination labels)
    assert res.drawn_labels["spectrum"][:len(ol)] == ol
    assert all(p.combination is None for p in res.peak_labels)
    # ... and the live monitor's lines of its last window (the same 4 s) carry the same labels
    assert [ln["label"] for ln in live.values["lines"][:len(ol)]] == ol
    # full spectrum: orders of x + i y with signed frequencies (backward whirl negative)
    full = A.full_spectrum(y[:, 0], y[:, 1], fs, resolution=spec.resolution)
    fpk = A.find_peaks(full, max_peaks=12)
    fol = A.label_orders(fpk, {"rotor": speed}).labels("rotor")
    assert [p.text for p in res.full_peak_labels] == fol
    assert res.drawn_labels["spectrum"][len(ol):] == fol
    # the physics of Sect. 4.1: self-excited whirl at 0.53X strongest, the unbalance at 1X
    assert ol[0] == "0.53X" and "1X" in ol
    assert "-0.53X" in fol or "-1X" in fol  # elliptic orbit: a backward component exists
    assert res.shaft_hz == pytest.approx(1490.6857 / (2 * np.pi), rel=1e-4)
    # forced at 1X by the unbalance: stroboscopic at the keyphasor, the torus of Sect. 4.1
    assert res.section_mode == "stroboscopic" and res.section_kind == "quasi_periodic"


def test_autonomous_limit_cycle_gets_a_hyperplane_section(tmp_path):
    """Balanced rotor (e_U = 0, Brommundt Sect. 3.2): self-excited whirl at 0.75X, no 1X line, so
    a keyphasor strobe would draw a closed curve; the report (as the pipeline) uses the
    hyperplane section and finds the one point of a limit cycle."""
    bag = ROOT / "bags/gear_coupling_limit_cycle"
    if not bag.exists():
        pytest.skip("sample bag not shipped")
    res = write_report(bag, tmp_path / "r")
    assert res.section_mode == "hyperplane" and res.section_kind == "periodic"
    assert "1X" not in [p.order for p in res.peak_labels[:3]]
    assert res.peak_labels[0].order == "3/4X" or res.peak_labels[0].order.startswith("0.7")
    _check_png(res.figures["poincare"])


# ------------------------------------------------------------------------------ the ramp bag
def test_ramp_report_draws_the_waterfall(ramp):
    bag, res = ramp
    assert res.ramp and "waterfall" in res.figures
    assert set(res.figures) == {"traces", "orbits", "spectrum", "waterfall", "poincare", "regime"}
    for path in res.figures.values():
        _check_png(path)
    page = res.html.read_text()
    assert "175" in page or "176" in page  # the caption names the speed range (1100 rad/s)
    assert res.missing == {}


def test_waterfall_figure_draws_order_lines_on_the_speed_axis():
    fs, dur = 2000.0, 4.0
    t = np.arange(0, dur, 1 / fs)
    f_s = 20.0 + 5.0 * t  # run-up 20 -> 40 Hz
    ang = 2 * np.pi * np.cumsum(f_s) / fs
    x = np.sin(ang)
    wf = A.waterfall(t, x, segment_length=512, angle=ang)
    fig = F.waterfall_figure(wf.times, wf.speeds, wf.frequencies, wf.amplitudes, channel="x",
                             unit="m", orders=(1.0, 2.0), natural_frequencies={"f_1": 60.0},
                             fmax=100.0)
    ax = fig.axes[0]
    lines = [ln for ln in ax.get_lines() if len(ln.get_xdata()) == wf.times.size]
    assert len(lines) == 2
    for k, ln in zip((1.0, 2.0), lines):  # f = k × speed along the speed axis
        np.testing.assert_allclose(ln.get_xdata(), k * np.sort(wf.speeds))
    assert {t.get_text() for t in ax.texts} >= {"1X", "2X", "f_1"}
    # the 1X ridge is where the amplitude is: slice maxima sit at the slice speed
    kmax = wf.frequencies[np.argmax(wf.amplitudes, axis=1)]
    assert np.max(np.abs(kmax - wf.speeds)) < 2 * wf.resolution


# ------------------------------------------------------------------------------ the bare bag
def test_bag_without_keyphasor_or_forces_still_gives_a_report(bare):
    bag, res = bare
    assert {"traces", "orbits", "spectrum", "poincare"} <= set(res.figures)
    for path in res.figures.values():
        _check_png(path)
    # no keyphasor: the section is the pipeline's hyperplane (y = mean, upward), and says so
    assert res.section_mode == "hyperplane"
    assert "no keyphasor: upward crossings of y_P" in res.html.read_text()
    assert "force" in res.missing["forces"]
    assert "keyphasor" in res.missing["keyphasor"]
    assert "waterfall" in res.missing
    page = res.html.read_text()
    for why in (res.missing["keyphasor"], res.missing["waterfall"]):
        assert why.split(":")[0] in page
    # no shaft speed: lines labelled by frequency; they are the synthetic lines
    assert res.shaft_hz is None and all(p.order is None for p in res.peak_labels)
    f = sorted(p.frequency for p in res.peak_labels[:2])
    assert f == pytest.approx([F1, F2], abs=0.05)
    assert res.peak_labels[0].text == f"{res.peak_labels[0].frequency:.4g} Hz"
    # the full spectrum tells the forward 30 Hz whirl from the backward 47.5 Hz one
    fl = sorted(res.full_peak_labels[:2], key=lambda p: p.frequency)
    assert fl[0].frequency == pytest.approx(-F2, abs=0.05)
    assert fl[1].frequency == pytest.approx(F1, abs=0.05)
    assert fl[1].amplitude == pytest.approx(A1, rel=0.02)
    assert fl[0].amplitude == pytest.approx(A2, rel=0.02)


def test_keyphasor_topic_alone_gives_orders_dots_and_a_stroboscopic_section(tmp_path):
    """No angle channel, only /rotor_twin/keyphasor pulses of a shaft at 30 Hz: the 30 Hz forward
    whirl is 1X, the backward 47.5 Hz line -1.58X, each orbit gets one dot per pulse, and the
    section is stroboscopic (forced at 1X) at the pulses."""
    _write_bare_bag(tmp_path / "bag", keyphasor=True)
    res = write_report(tmp_path / "bag", tmp_path / "r")
    assert res.shaft_hz == pytest.approx(F1, rel=1e-9)
    assert res.peak_labels[0].order == "1X"
    fwd, bwd = sorted(res.full_peak_labels[:2], key=lambda p: -p.frequency)
    assert fwd.frequency == pytest.approx(F1, abs=0.05) and fwd.order == "1X"
    assert bwd.frequency == pytest.approx(-F2, abs=0.05) and bwd.order == f"{-F2 / F1:.2f}X"
    assert res.section_mode == "stroboscopic"
    assert "keyphasor" not in res.missing
    assert "dots from the keyphasor topic" in res.html.read_text()
    _check_png(res.figures["poincare"])


def test_report_command_writes_the_page(bare, tmp_path, capsys):
    from rotor_twin.report.commands import add_report_parser, run_report

    bag, _ = bare
    p = argparse.ArgumentParser()
    add_report_parser(p.add_subparsers(dest="command"))
    args = p.parse_args(["report", str(bag), "-o", str(tmp_path / "r"), "--window", "2"])
    assert run_report(args) == 0
    out = capsys.readouterr().out
    assert "report.html" in out and "not drawn" in out
    assert (tmp_path / "r" / "report.html").stat().st_size > 20_000
    assert (tmp_path / "r" / "01_traces.png").exists()


# ------------------------------------------------------------------------------ units
def test_flag_bands_follow_the_updates():
    def upd(t, level=None, name="combination", flags=()):
        st = [Status("spectrum", OK, "ok")]
        if level is not None:
            st.append(Status(name, level, f"{name} raised"))
        return Update(t=t, statuses=st, flags=list(flags))

    from rotor_twin.pipeline import FLAG_NAMES

    comb = FLAG_NAMES.get("combination", "combination")
    ups = [upd(1.0), upd(2.0, WARN, flags=[comb]), upd(3.0, WARN, flags=[comb]),
           upd(4.0), upd(5.0, ERROR, name="lyapunov"), upd(6.0, flags=["chaos"])]
    bands = flag_bands(ups, end=6.5)
    got = [(b.t0, b.t1, b.name, b.level) for b in bands]
    assert got == [(2.0, 4.0, comb, "WARN"), (5.0, 6.0, "lyapunov", "ERROR"),
                   (6.0, 6.5, "chaos", "WARN")]
    assert bands[0].message == "combination raised"


def test_time_traces_shade_the_flags_and_keep_units():
    t = np.linspace(0, 10, 100_000)  # > 60 000 samples: drawn as a min/max envelope
    x = 30e-6 * np.sin(2 * np.pi * 5 * t)
    fig = F.time_traces(t, {"displacement": [F.Trace("x_B", "m", x)]},
                        [F.FlagBand(2.0, 4.0, "chaos", "WARN")], zoom=(9.0, 10.0))
    main, zoom = fig.axes[0], fig.axes[1]
    assert main.get_ylabel() == "displacement [µm]"
    spans = [p for p in main.patches
             if abs(p.get_x() - 2.0) < 1e-9 and abs(p.get_width() - 2.0) < 1e-9]
    assert len(spans) == 1
    assert main.get_legend() is not None and "flag: chaos (WARN)" in [
        t.get_text() for t in main.get_legend().get_texts()]
    # the envelope keeps the peaks (in µm) although 100 000 samples are drawn as 2000 bins
    ylo, yhi = main.dataLim.intervaly
    assert ylo == pytest.approx(-30.0, rel=0.01) and yhi == pytest.approx(30.0, rel=0.01)
    assert main.dataLim.intervalx[1] == pytest.approx(10.0, abs=0.01)  # every sample covered
    assert zoom.get_xlim() == (9.0, 10.0)


def test_si_scale_and_combination_text():
    assert si_scale([3e-5, -1e-4], "m").unit == "µm" and si_scale([3e-5], "m").factor == 1e6
    assert si_scale([4500.0], "N").unit == "kN"
    assert si_scale([3.0], "rad").unit == "rad" and si_scale([0.0], "m").unit == "m"
    assert pretty_combination("2*f_LP-f_HP") == "2f_LP − f_HP"
    assert pretty_combination("f1+f2 | 3*f1/2") == "f1 + f2 | 3f1/2"


def test_combination_labels_come_from_the_scenario_bases():
    """Two base frequencies: lines get their combination label next to the order."""
    from rotor_twin.report.panels import label_peaks

    fs, n = 2000.0, 8000
    t = np.arange(n) / fs
    f1, f2 = 25.0, 30.6
    x = (np.sin(2 * np.pi * f1 * t) + 0.5 * np.sin(2 * np.pi * f2 * t)
         + 0.2 * np.sin(2 * np.pi * (2 * f1 - f2) * t))
    spec = A.amplitude_spectrum(x, fs)
    peaks = A.find_peaks(spec, max_peaks=5)
    labs = label_peaks(peaks, A.shaft_speed(t, 2 * np.pi * f1 * t), "LP", {"f_LP": f1, "f_HP": f2})
    by_f = {round(p.frequency, 1): p for p in labs}
    assert by_f[25.0].text == "1X"  # a harmonic of the order shaft: no redundant "f_LP"
    assert by_f[30.6].combination == "f_HP" and "f_HP" in by_f[30.6].text
    assert by_f[19.4].combination == "2*f_LP-f_HP" and by_f[19.4].text.endswith("2f_LP − f_HP")
    independent = A.label_combinations(peaks, {"f_LP": f1, "f_HP": f2})
    assert [p.combination for p in labs] == [c.label for c in independent.labels]
    assert not math.isnan(by_f[19.4].amplitude)


def test_screenshot_page_of_the_main_figures(torus, tmp_path):
    from rotor_twin.report.screenshot import report_screenshot

    _, res = torus
    p = report_screenshot(res, tmp_path / "shot.png", width=1200)
    img = _check_png(p)
    assert img.shape[1] == 1200
    # every drawn figure is on the page: the page is at least as tall as its rows
    assert img.shape[0] > 1200 * 0.6
    assert p.stat().st_size < 400_000
