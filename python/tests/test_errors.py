"""Bad input raises the exceptions of `clamp.errors` with the library's message, naming the file,
argument or value; nothing raises pyo3's PanicException."""

import itertools

import numpy as np
import pytest

import clamp
from clamp import errors

GOOD = np.stack(
    [
        np.stack([np.linspace(0, 1, 20) * (1 + 0.1 * m), np.sin(np.linspace(0, 3, 20)) + 0.01 * m], 1)
        for m in range(3)
    ]
)


def test_the_exception_classes():
    assert issubclass(errors.InvalidInputError, ValueError)
    assert issubclass(errors.FileError, OSError)
    for name in errors.__all__:
        cls = getattr(errors, name)
        assert issubclass(cls, errors.ClampError)
        assert getattr(clamp, name) is cls


def test_missing_demonstrations(tmp_path):
    missing = tmp_path / "no such folder"
    with pytest.raises(errors.DemonstrationError, match="no such folder: No such file"):
        clamp.learn(missing)
    with pytest.raises(errors.DemonstrationError, match=r"nope\.csv: No such file"):
        clamp.load_demonstrations(tmp_path / "nope.csv")
    with pytest.raises(errors.DemonstrationError, match="directory holds no .csv files"):
        clamp.learn(tmp_path)
    with pytest.raises(errors.DemonstrationError, match="no such folder"):
        clamp.evaluate([missing])


def test_bad_demonstration_files(tmp_path, data):
    bad = tmp_path / "bad.csv"
    bad.write_text("t,px\n0,1\nx,2\n")
    with pytest.raises(errors.DemonstrationError, match=r'bad\.csv: line 3, column "t": "x" is not a number'):
        clamp.load_demonstrations(bad)
    with pytest.raises(errors.DemonstrationError, match=r'no column "qq" \(the header has t,px,py,pz'):
        clamp.learn(data / "box_closing", pos_columns=["qq"])
    with pytest.raises(errors.DemonstrationError, match="reference = 99: there are 6 demonstrations"):
        clamp.learn(data / "box_closing", reference=99)


def test_bad_skill_files(tmp_path):
    wrong = tmp_path / "wrong.json"
    wrong.write_text('{"format": "nope"}')
    with pytest.raises(errors.SkillError, match=r'wrong\.json: skill: format: is "nope"; a skill file has "format": "clamp-skill"'):
        clamp.Skill.load(wrong)
    text = tmp_path / "text.json"
    text.write_text("not json")
    with pytest.raises(errors.SkillError, match=r"text\.json: .*not JSON: line 1"):
        clamp.Skill.load(text)
    with pytest.raises(errors.SkillError, match="No such file"):
        clamp.Skill.load(tmp_path / "missing.json")
    with pytest.raises(errors.SkillError, match="format: missing"):
        clamp.Skill.from_json("{}")


def test_a_truncated_skill_file(box_closing_skill, tmp_path):
    cut = tmp_path / "cut.json"
    cut.write_text(box_closing_skill.to_json()[:5000])
    with pytest.raises(errors.SkillError, match=r"cut\.json"):
        clamp.Skill.load(cut)


def test_wrong_shapes_are_named():
    with pytest.raises(errors.InvalidInputError, match=r"positions has shape \(3, 4\), expected \(M, T, k\)"):
        clamp.learn(np.zeros((3, 4)), dt=0.1)
    with pytest.raises(ValueError, match=r"positions has shape \(3, 4\)"):
        clamp.demonstrations(np.zeros((3, 4)), dt=0.1)
    with pytest.raises(errors.InvalidInputError, match=r"positions has shape \(5,\), expected \(T, k\)"):
        clamp.Demonstration(np.zeros(5), dt=0.1)
    with pytest.raises(errors.InvalidInputError, match=r"times has shape \(3,\), expected \(5,\): positions has 5 samples"):
        clamp.Demonstration(np.zeros((5, 2)), times=[0, 1, 2])
    with pytest.raises(errors.InvalidInputError, match=r"velocities has shape \(5, 3\)"):
        clamp.Demonstration(np.zeros((5, 2)), dt=0.1, velocities=np.zeros((5, 3)))
    with pytest.raises(errors.InvalidInputError, match=r"velocities has shape \(3, 20, 1\), expected \(3, 20, 2\)"):
        clamp.demonstrations(GOOD, dt=0.1, velocities=np.zeros((3, 20, 1)))
    with pytest.raises(errors.InvalidInputError, match=r"names has 2 entries, positions has 3"):
        clamp.demonstrations(GOOD, dt=0.1, names=["a", "b"])


def test_wrong_state_shapes_for_a_skill(box_closing_skill):
    s = box_closing_skill
    with pytest.raises(errors.InvalidInputError, match=r"states has shape \(3, 6\), expected \(250, 6\)"):
        s.log_likelihood(np.zeros((3, 6)))
    with pytest.raises(errors.InvalidInputError, match=r"states has shape \(250, 3\), expected \(T, 6"):
        s.transition_log_likelihood(np.zeros((250, 3)))


def test_values_that_are_not_finite():
    with pytest.raises(errors.InvalidInputError, match="positions has a value that is not finite .NaN at flat index 0"):
        clamp.learn(np.full((3, 4, 2), np.nan), dt=0.1)
    positions = GOOD[0].copy()
    positions[4, 1] = np.inf
    with pytest.raises(errors.InvalidInputError, match=r"not finite \(inf at flat index 9\)"):
        clamp.Demonstration(positions, dt=0.1)
    with pytest.raises(errors.InvalidInputError, match="times has a value that is not finite"):
        clamp.Demonstration(GOOD[0], times=[np.nan] * 20)
    with pytest.raises(errors.InvalidInputError, match="not an array of numbers"):
        clamp.Demonstration([["a", "b"], ["c", "d"]], dt=0.1)


def test_unknown_names(data):
    with pytest.raises(errors.InvalidInputError, match='align="warp": expected "dtw" or "none"'):
        clamp.learn(data / "box_closing", align="warp")
    with pytest.raises(errors.InvalidInputError, match='coupling="diagonal": expected "per-axis" or "full"'):
        clamp.learn(data / "box_closing", coupling="diagonal")
    with pytest.raises(errors.InvalidInputError, match='align="warp"'):
        clamp.prepare(data / "box_closing", align="warp")
    with pytest.raises(errors.RobotError, match='unknown robot "robbie"'):
        clamp.evaluate(data / "box_closing", robot="robbie")


def test_sample_periods_that_are_not_positive(data):
    for dt in (0.0, -0.1, float("nan"), float("inf")):
        with pytest.raises(errors.InvalidInputError, match="dt must be finite and > 0"):
            clamp.learn(GOOD, dt=dt)
        with pytest.raises(errors.InvalidInputError, match="dt must be finite and > 0"):
            clamp.Demonstration(GOOD[0], dt=dt)
    # Through files the library's loader refuses it, with its own words.
    with pytest.raises(errors.DemonstrationError, match="delta_t = 0: the sample period must be finite and > 0"):
        clamp.learn(data / "box_closing", dt=0.0)
    with pytest.raises(errors.DemonstrationError, match="delta_t = -1"):
        clamp.load_demonstrations(data / "box_closing", dt=-1.0)
    with pytest.raises(errors.DemonstrationError, match="delta_t = -0.1: must be finite and > 0"):
        clamp.TrainingSet(np.zeros((3, 5, 4)), -0.1)


def test_too_few_demonstrations():
    with pytest.raises(errors.DemonstrationError, match=r"1 demonstration\(s\) given; learning needs at least 2"):
        clamp.learn(GOOD[:1], dt=0.1)
    with pytest.raises(errors.DemonstrationError, match=r"0 demonstration\(s\) given"):
        clamp.learn([])
    with pytest.raises(errors.EvaluationError, match="leave-one-out needs at least 3 demonstrations"):
        clamp.evaluate(GOOD[:2], dt=0.1)


def test_out_of_range_settings(data):
    with pytest.raises(errors.SkillError, match="lambda = -1: must be finite and ≥ 0"):
        clamp.learn(data / "box_closing", lambda_=-1.0)
    with pytest.raises(errors.SkillError, match="variance_floor"):
        clamp.learn(data / "box_closing", variance_floor=float("nan"))
    # A floor that puts the covariances out of floating-point range (this was a panic).
    with pytest.raises(errors.SkillError, match="out of floating-point range"):
        clamp.learn(GOOD, dt=0.1, variance_floor=1e300)
    with pytest.raises(errors.InvalidInputError, match="states must be at least 2"):
        clamp.learn(data / "box_closing", states=1)
    with pytest.raises(errors.InvalidInputError, match="give times or dt, not both"):
        clamp.Demonstration(GOOD[0], dt=0.1, times=np.arange(20.0))
    with pytest.raises(errors.InvalidInputError, match="give the sample times"):
        clamp.Demonstration(GOOD[0])
    with pytest.raises(errors.DemonstrationError, match="times must be strictly increasing"):
        clamp.Demonstration(GOOD[0][:5], times=[0, 1, 1, 2, 3])
    with pytest.raises(errors.InvalidInputError, match="width must be at least 400"):
        clamp.Skill.from_json(clamp.learn(GOOD, dt=0.1).to_json()).plot("x.png", width=10)
    with pytest.raises(errors.InvalidInputError, match="demos must be"):
        clamp.learn(42)


def _weird_arrays():
    return [
        None, 0, 1.5, "x", [], [[]], [[[]]], np.zeros(0), np.zeros((0, 2)), np.zeros((2, 0)),
        np.zeros((1, 2)), np.zeros((2, 2)), np.zeros((3, 2, 2)), np.zeros((3, 1, 2)),
        np.zeros((3, 2, 0)), np.zeros((2, 2, 2, 2)), np.full((3, 4, 2), np.nan),
        np.full((3, 4, 2), 1e308), np.ones((3, 4, 2)), np.array([[1, 2], [3]], dtype=object),
        {"a": 1}, GOOD, GOOD[:, :2], GOOD[:, :, :1],
    ]


def _no_panic(call):
    try:
        call()
    except BaseException as e:  # PanicException derives from BaseException, not Exception.
        assert type(e).__name__ != "PanicException", f"{call}: panicked: {e}"
        assert isinstance(e, Exception), f"{call}: raised {type(e).__name__}: {e}"


def test_no_input_panics(box_closing_skill, tmp_path):
    skill = box_closing_skill
    small = clamp.learn(GOOD, dt=0.1, align="none")
    calls = []
    for a in _weird_arrays():
        calls += [
            lambda a=a: clamp.learn(a, dt=0.1),
            lambda a=a: clamp.learn(a, dt=0.1, align="none", states=2),
            lambda a=a: clamp.prepare(a, dt=0.1, align="none"),
            lambda a=a: clamp.demonstrations(a, dt=0.1),
            lambda a=a: clamp.demonstrations(GOOD, times=a),
            lambda a=a: clamp.demonstrations(GOOD, dt=0.1, velocities=a),
            lambda a=a: clamp.Demonstration(a, dt=0.1),
            lambda a=a: clamp.Demonstration(GOOD[0], times=a),
            lambda a=a: clamp.Demonstration(GOOD[0], dt=0.1, velocities=a),
            lambda a=a: clamp.TrainingSet(a, 0.1),
            lambda a=a: skill.log_likelihood(a),
            lambda a=a: skill.transition_log_likelihood(a),
            lambda a=a: small.log_likelihood(a),
            lambda a=a: clamp.evaluate(a, dt=0.1),
            lambda a=a: clamp.evaluate(GOOD, dt=0.1, seed_conf=a),
            lambda a=a: clamp.evaluate(GOOD, dt=0.1, grid=a),
            lambda a=a: clamp.evaluate(GOOD, dt=0.1, grid={"lambda": a}),
            lambda a=a: clamp.evaluate(GOOD, dt=0.1, robot=a),
        ]
    for states, reference in itertools.product([None, 2, 3, 1000], [None, 0, 2, 3]):
        calls.append(lambda s=states, r=reference: clamp.learn(GOOD, dt=0.1, states=s, reference=r))
    for lam, floor in itertools.product([0.0, 1e300, -0.0], [0.0, 1e300]):
        calls.append(lambda l=lam, f=floor: clamp.learn(GOOD, dt=0.1, lambda_=l, variance_floor=f))
    # Two samples per demonstration, identical demonstrations, a 1-D and a 4-D workspace.
    calls += [
        lambda: clamp.learn(GOOD[:, :2], dt=0.1),
        lambda: clamp.learn(np.repeat(GOOD[:1], 3, axis=0), dt=0.1),
        lambda: clamp.evaluate(np.repeat(GOOD[:1], 3, axis=0), dt=0.1),
        lambda: clamp.learn(GOOD[:, :, :1], dt=0.1),
        lambda: clamp.evaluate(np.concatenate([GOOD, GOOD], axis=2), dt=0.1),
        lambda: clamp.evaluate(GOOD, dt=0.1, robot="jaco2"),
        lambda: clamp.evaluate(GOOD, dt=0.1, basis=0),
        lambda: clamp.evaluate(GOOD, dt=0.1, basis=1000),
        lambda: clamp.evaluate(GOOD, dt=0.1, states=2),
        lambda: clamp.evaluate(GOOD, dt=0.1, grid={"states": [2, 3]}),
        lambda: clamp.Skill.from_json(""),
        lambda: clamp.Skill.from_json("[]"),
        lambda: clamp.Skill.from_json(small.to_json().replace('"dims": 2', '"dims": 3')),
        lambda: clamp.Skill.from_json(small.to_json().replace('"num_intervals": 19', '"num_intervals": 0')),
        lambda: clamp.Skill.load(tmp_path),
        lambda: skill.save(tmp_path),
        lambda: skill.sample(0),
        lambda: skill.plot(tmp_path / "x.bmp"),
        lambda: skill.plot(tmp_path / "x.png", width=400, height=200),
    ]
    for call in calls:
        _no_panic(call)


def test_training_set_shapes_in_the_callers_layout():
    # Odd widths and single states are refused with the shape as passed, (M, N + 1, 2k).
    with pytest.raises(errors.InvalidInputError, match=r"states has shape \(3, 10, 3\), expected \(M, N \+ 1, 2k\)"):
        clamp.TrainingSet(np.zeros((3, 10, 3)), 0.1)
    with pytest.raises(errors.InvalidInputError, match=r"states has shape \(3, 1, 4\)"):
        clamp.TrainingSet(np.zeros((3, 1, 4)), 0.1)
    with pytest.raises(errors.InvalidInputError, match=r"velocities has shape \(4, 2\), expected \(5, 2\): the shape of positions"):
        clamp.Demonstration(np.zeros((5, 2)), dt=0.1, velocities=np.zeros((4, 2)))
