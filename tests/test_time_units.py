"""One time convention: every time option states its unit in --help (issue 20).

Window bounds are in tau, the time unit (``simulate --t0/--t1``: the numbers the files'
``t`` datasets and the JSON hold); lists of instants are given as t/T_half (``--times``).
Each option says which, in so many words, so that neither is read as the other."""

from __future__ import annotations

import re

from cli_support import invoke

from stringsplice.cli.main import COMMANDS

#: An option is a time option if its name says so: --t0, --t1, --times, --time-..., ...
TIME_NAME = re.compile(r"^--(t\d|times?|[a-z-]*time[a-z-]*)$")
#: The ways a unit is stated: the model's two, and wall-clock seconds (--scheduler-timeout)
UNIT = re.compile(r"in tau\b|as t/T_half\b|in (wall-clock )?seconds\b")


def _options(help_text: str) -> dict[str, str]:
    """{option name: its help text, lines joined} from click's --help layout."""
    out: dict[str, str] = {}
    name = None
    for line in help_text.splitlines():
        m = re.match(r"^  (-\w, )?(--[a-z0-9-]+)(.*)$", line)
        if m:
            name = m.group(2)
            out[name] = m.group(3)
        elif name and line.startswith("      "):
            out[name] += " " + line.strip()
        else:
            name = None
    return {k: re.sub(r"\s+", " ", v) for k, v in out.items()}


def test_every_time_option_states_its_unit() -> None:
    seen = {}
    for command in COMMANDS:
        options = _options(invoke(command, "--help").stdout)
        assert options, command  # the parser read this command's options
        for name, text in options.items():
            if TIME_NAME.match(name):
                seen[(command, name)] = text
                assert UNIT.search(text), (command, name, text)
    # the parser found the time options there are (a test that saw none would pass)
    assert {("simulate", "--t0"), ("simulate", "--t1"), ("simulate", "--times"),
            ("solve", "--times")} <= set(seen)


def test_window_bounds_are_in_tau_and_instants_in_t_over_T_half() -> None:
    # the one convention: bounds in tau, instants as t/T_half; each help says so
    sim = _options(invoke("simulate", "--help").stdout)
    assert "in tau" in sim["--t0"] and "in tau" in sim["--t1"]
    assert "as t/T_half" in sim["--times"]
    assert "as t/T_half" in _options(invoke("solve", "--help").stdout)["--times"]


def test_compare_says_tau_for_its_times(tmp_path) -> None:  # type: ignore[no-untyped-def]
    # compare printed t0 and t1 with the unit "T" (tau meant) and its plot said t [T]
    sim = tmp_path / "s.h5"
    invoke("simulate", "--kink", "0", "--n", "10", "--frames", "5", "--t0", "-0.5",
           "--t1", "-0.4", "-o", sim)
    rows = {line.split()[0]: line.split() for line in
            invoke("compare", sim, "--kink", "0").stdout.splitlines()[1:] if line.strip()}
    assert rows["t0"][1:3] == ["-0.5", "tau"] and rows["t1"][1:3] == ["-0.4", "tau"]
    assert "t / T_half = " in " ".join(rows["t0"])
    out = tmp_path / "c.h5"
    invoke("compare", sim, "--kink", "0", "-o", out)
    from stringsplice import io as ssio
    from stringsplice.plot import compare as compare_plot

    fig = compare_plot.compare_figure(ssio.read(out))
    labels = {ax.get_xlabel() for ax in fig.axes[:3]}
    assert labels == {r"time $t\,/\,T_{1/2}$"}
