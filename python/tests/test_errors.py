"""Errors reach Python as exceptions carrying the CLI's located text; a Python controller's own
exception comes back out of ``run``."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import loopsim


def scenario_text(repo: Path) -> str:
    """cart_pendulum_lqr.toml with its URDF path made absolute, so the copy works anywhere."""
    text = (repo / "scenarios" / "cart_pendulum_lqr.toml").read_text()
    urdf = (repo / "urdf" / "cart_pendulum.urdf").as_posix()
    return text.replace('"../urdf/cart_pendulum.urdf"', f'"{urdf}"')


def test_typo_key_is_located(repo: Path, tmp_path: Path) -> None:
    lines = scenario_text(repo).splitlines()
    i = lines.index("q_diag = [1.0, 1.0, 10.0, 1.0]")
    lines[i] = "q_diagg = [1.0, 1.0, 10.0, 1.0]"
    bad = tmp_path / "bad.toml"
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(loopsim.InputError) as info:
        loopsim.Scenario.load(str(bad))
    e = info.value
    assert isinstance(e, ValueError) and isinstance(e, loopsim.LoopsimError)
    assert e.line == i + 1
    assert e.column == 1
    assert e.path is not None and Path(e.path).name == "bad.toml"
    assert f"bad.toml:{i + 1}:" in str(e)
    assert "q_diagg" in str(e)


def test_missing_file(tmp_path: Path) -> None:
    missing = tmp_path / "nope.toml"
    with pytest.raises(loopsim.LoopsimError) as info:
        loopsim.Scenario.load(str(missing))
    assert "nope.toml" in str(info.value)


def test_bad_toml_text(repo: Path) -> None:
    text = 'name = "x"\n[model\nkind = "cart_pendulum"\n'
    with pytest.raises(loopsim.InputError) as info:
        loopsim.Scenario.from_toml(text, path=str(repo / "scenarios" / "inline.toml"))
    e = info.value
    assert e.line == 2
    assert "inline.toml:2:" in str(e)


def test_validate_impossible_parameter(lqr_scenario: loopsim.Scenario) -> None:
    lqr_scenario.validate()  # the scenario itself is fine
    # R = 0 parses and overrides fine; only the design (validate) finds it impossible.
    bad = lqr_scenario.with_overrides({"controller.r_diag": [0.0]})
    with pytest.raises(loopsim.InputError) as info:
        bad.validate()
    e = info.value
    assert "r_diag" in e.message and "positive" in e.message
    assert e.help is not None
    # Located in the scenario's source (overrides written in) at the r_diag line.
    assert e.line is not None and bad.source.splitlines()[e.line - 1].startswith("r_diag")
    assert f":{e.line}:{e.column}: " in str(e)


def test_controller_wrong_number_of_inputs(lqr_scenario: loopsim.Scenario) -> None:
    with pytest.raises(loopsim.InputError) as info:
        loopsim.run(lqr_scenario, controller=lambda t, x: [0.0, 0.0, 0.0], plants=["analytic"])
    assert "the controller returned 3 value(s) at t = 0 s; the model has 1 input(s): force" in str(info.value)
    assert "return one value per input, in this order" in str(info.value)
    assert info.value.path is None


def test_controller_exception_is_reraised(lqr_scenario: loopsim.Scenario) -> None:
    calls = []

    def controller(t: float, x: np.ndarray) -> float:
        calls.append(t)
        if t >= 0.01:
            return 1.0 / 0
        return 0.0

    with pytest.raises(ZeroDivisionError) as info:
        loopsim.run(lqr_scenario, controller=controller, plants=["analytic"])
    # The run stopped at the failing sample: 10 good samples (t = 0 ... 9 ms), then the 11th.
    assert len(calls) == 11
    # The traceback reaches into the controller.
    assert info.traceback[-1].name == "controller"


def test_plant_step_rejects_non_finite(lqr_scenario: loopsim.Scenario) -> None:
    for kind in ("analytic", "physics"):
        p = loopsim.Plant(lqr_scenario, kind=kind)
        with pytest.raises(loopsim.InputError, match=r"u holds a non-finite number \(NaN\) at flat index 0"):
            p.step(float("nan"))
        with pytest.raises(loopsim.InputError, match=r"u holds a non-finite number \(inf\) at flat index 0"):
            p.step(np.array([np.inf]))
        with pytest.raises(loopsim.InputError, match="u has 2 entries; the model has 1 inputs") as e:
            p.step(np.zeros(2))
        assert "give one value per input: force" in str(e.value)


def test_unknown_plant_name(lqr_scenario: loopsim.Scenario) -> None:
    # Located at the key the plant name overrides, with the two names it could be.
    with pytest.raises(loopsim.InputError, match="unknown variant `physicss`, expected `physics` or `analytic`"):
        loopsim.run(lqr_scenario, plants=["physicss"])
    with pytest.raises(loopsim.InputError, match='unknown plant "physicss"') as e:
        loopsim.Plant(lqr_scenario, kind="physicss")
    assert 'plants are "physics" and "analytic"' in str(e.value)


def test_a_nan_from_a_python_controller_stops_the_run_as_diverged(
    lqr_scenario: loopsim.Scenario,
) -> None:
    """A non-finite output is a divergence of the loop (as for a compiled law): the run stops
    at that sample and says when and why; the samples before it are kept."""

    def law(t: float, x: np.ndarray) -> np.ndarray:
        return np.array([np.nan]) if t >= 1.0 else np.zeros(1)

    r = loopsim.run(lqr_scenario, controller=law, plants=["analytic"])
    d = r["analytic"]["diverged"]
    assert d is not None
    # The first sample at t ≥ 1 s (1 ms samples): t = 1.000 s, to rounding of the step count.
    assert abs(d["time_s"] - 1.0) < 1e-9
    assert "non-finite" in d["reason"] and "force" in d["reason"]
    assert r["analytic"]["t"][-1] <= 1.0 + 1e-9


def test_plants_named_twice_or_none(lqr_scenario: loopsim.Scenario) -> None:
    # plants= overrides `run.plants`, so the scenario's own checks answer, located there.
    for plants, why in ((["physics", "physics"], "listed twice"), ([], "no plant to run")):
        with pytest.raises(loopsim.InputError) as info:
            loopsim.run(lqr_scenario, plants=plants)
        assert why in str(info.value) and info.value.line is not None
