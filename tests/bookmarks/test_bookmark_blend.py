"""Restoring and blending stored poses on the real axe scene (and a small ball-joint model)."""

from __future__ import annotations

from functools import cache

import mujoco
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation, Slerp

import scenes
from squidgets3d.bookmarks import blend, joint_dofs, with_values
from squidgets3d.errors import InputError

KEYS = ("stance", "raise", "strike")
FAST = settings(max_examples=25, deadline=None)

BALL_XML = """
<mujoco>
  <worldbody>
    <body name="base">
      <freejoint name="free"/>
      <geom size="0.1"/>
      <body name="arm" pos="0 0 0.3">
        <joint name="shoulder" type="ball"/>
        <geom size="0.05"/>
        <body name="fore" pos="0 0 0.3">
          <joint name="elbow" type="hinge" axis="0 1 0"/>
          <joint name="slide" type="slide" axis="0 0 1"/>
          <geom size="0.04"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


@cache
def scene():
    return scenes.load("axe_chopper")


def key(name: str) -> np.ndarray:
    return np.array(scene().keyframe_qpos(name), dtype=float)


def joints_of(kind: str) -> list[str]:
    return [n for n in scene().joint_names if scene().joint(n).type == kind]


def _slerp(qa: np.ndarray, qb: np.ndarray, w: float) -> np.ndarray:
    rots = Rotation.from_quat(np.stack([qa, qb]), scalar_first=True)
    return Slerp([0.0, 1.0], rots)([w]).as_quat(scalar_first=True)[0]


def _same_rotation(q: np.ndarray, ref: np.ndarray, atol: float = 1e-9) -> None:
    q = q / np.linalg.norm(q)
    sign = 1.0 if float(q @ ref) >= 0 else -1.0
    np.testing.assert_allclose(sign * q, ref, atol=atol)


@pytest.mark.parametrize(("first", "second"), [("stance", "raise"), ("raise", "strike")])
def test_endpoints_are_exact(first: str, second: str) -> None:
    m = scene().model
    names = list(scene().joint_names)
    base = key("strike")
    a, b = key(first), key(second)
    np.testing.assert_array_equal(blend(m, base, a, b, 0.0, names), a)
    np.testing.assert_array_equal(blend(m, base, a, b, 1.0, names), b)
    some = ["right_elbow", "axe_root"]
    np.testing.assert_array_equal(blend(m, base, a, b, 0.0, some), with_values(m, base, a, some))
    np.testing.assert_array_equal(blend(m, base, a, b, 1.0, some), with_values(m, base, b, some))


def test_hinges_at_the_midpoint_are_the_mean() -> None:
    m = scene().model
    a, b = key("stance"), key("raise")
    out = blend(m, key("strike"), a, b, 0.5, list(scene().joint_names))
    hinges = joints_of("hinge")
    assert len(hinges) == 35
    for n in hinges:
        s = scene().joint(n).qpos
        np.testing.assert_allclose(out[s], (a[s] + b[s]) / 2, atol=1e-12, rtol=0)


@pytest.mark.parametrize("w", [0.1, 0.5, 0.73])
def test_free_joints_translate_linearly_and_slerp(w: float) -> None:
    m = scene().model
    a, b = key("stance"), key("strike")
    out = blend(m, key("raise"), a, b, w, list(scene().joint_names))
    free = joints_of("free")
    assert free == ["root", "axe_root"]
    for n in free:
        s = scene().joint(n).qpos
        np.testing.assert_allclose(out[s][:3], a[s][:3] + w * (b[s][:3] - a[s][:3]), atol=1e-12)
        _same_rotation(out[s][3:], _slerp(a[s][3:], b[s][3:], w))
        assert np.linalg.norm(out[s][3:]) == pytest.approx(1.0, abs=1e-12)
    for n in joints_of("hinge"):
        s = scene().joint(n).qpos
        np.testing.assert_allclose(out[s], a[s] + w * (b[s] - a[s]), atol=1e-12)


def test_slerp_takes_the_shorter_way_across_hemispheres() -> None:
    m = scene().model
    a, b = key("stance"), key("raise")
    s = scene().joint("axe_root").qpos
    flipped = b.copy()
    flipped[s.start + 3 : s.stop] = -b[s][3:]  # the same rotation, other hemisphere
    assert float(a[s][3:] @ flipped[s][3:]) < 0
    for w in (0.25, 0.5, 0.8):
        out = blend(m, a, a, flipped, w, ["axe_root"])
        ref = _slerp(a[s][3:], b[s][3:], w)  # scipy: rotations, so the shorter way
        _same_rotation(out[s][3:], ref)
        _same_rotation(out[s][3:], blend(m, a, a, b, w, ["axe_root"])[s][3:], atol=1e-12)
        # the shorter way: the rotation from a is the share w of the whole a-b rotation
        qa = Rotation.from_quat(a[s][3:], scalar_first=True)
        rel = Rotation.from_quat(out[s][3:], scalar_first=True) * qa.inv()
        full = Rotation.from_quat(b[s][3:], scalar_first=True) * qa.inv()
        assert full.magnitude() < np.pi
        assert rel.magnitude() == pytest.approx(w * full.magnitude(), abs=1e-9)


@FAST
@given(st.integers(0, 2**32 - 1), st.floats(0.0, 1.0))
def test_ball_free_hinge_slide_on_a_small_model(seed: int, w: float) -> None:
    m = mujoco.MjModel.from_xml_string(BALL_XML)
    rng = np.random.default_rng(seed)

    def pose() -> np.ndarray:
        q = np.zeros(m.nq)
        q[:3] = rng.uniform(-1, 1, 3)
        q[3:7] = Rotation.random(random_state=rng).as_quat(scalar_first=True)
        q[7:11] = Rotation.random(random_state=rng).as_quat(scalar_first=True)
        q[11:13] = rng.uniform(-2, 2, 2)
        return q

    a, b, base = pose(), pose(), pose()
    names = ["free", "shoulder", "elbow", "slide"]
    out = blend(m, base, a, b, w, names)
    np.testing.assert_allclose(out[:3], a[:3] + w * (b[:3] - a[:3]), atol=1e-12)
    _same_rotation(out[3:7], _slerp(a[3:7], b[3:7], w))
    _same_rotation(out[7:11], _slerp(a[7:11], b[7:11], w))
    np.testing.assert_allclose(out[11:13], a[11:13] + w * (b[11:13] - a[11:13]), atol=1e-12)
    # only the ball joint: everything else is base, bit for bit
    only = blend(m, base, a, b, w, ["shoulder"])
    keep = np.r_[0:7, 11:13]
    np.testing.assert_array_equal(only[keep], base[keep])
    _same_rotation(only[7:11], _slerp(a[7:11], b[7:11], w))
    np.testing.assert_array_equal(joint_dofs(m, ["slide", "shoulder"]), [6, 7, 8, 10])


@pytest.mark.parametrize("w", [0.0, 0.3, 0.5, 1.0])
def test_joints_not_named_keep_base_exactly(w: float) -> None:
    m = scene().model
    a, b = key("stance"), key("raise")
    base = key("strike")
    # a base whose quaternions are off unit length by a hair (as a pose read from a file
    # or a solver may be): blending other joints must not renormalise them
    base[3:7] *= 1.0 + 1e-9
    base[45:49] *= 1.0 - 1e-9
    named = ["right_elbow", "right_shoulder_flex", "lumbar_flex"]
    out = blend(m, base, a, b, w, named)
    idx = [scene().joint(n).qpos.start for n in named]
    others = np.setdiff1d(np.arange(m.nq), idx)
    np.testing.assert_array_equal(out[others], base[others])
    np.testing.assert_array_equal(blend(m, base, a, b, w, []), base)


def test_with_values_copies_exactly() -> None:
    m = scene().model
    base, src = key("stance"), key("strike")
    src[42] = np.nextafter(src[42], 10.0)  # axe_root x: one ulp off
    out = with_values(m, base, src, ["axe_root", "left_knee"])
    for n in scene().joint_names:
        s = scene().joint(n).qpos
        want = src[s] if n in ("axe_root", "left_knee") else base[s]
        np.testing.assert_array_equal(out[s], want)
    assert out is not base
    before = base.copy()
    out[0] = 99.0
    np.testing.assert_array_equal(base, before)  # base untouched


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda m, q: with_values(m, q, q, ["no_such_joint"]), "unknown joint 'no_such_joint'"),
        (lambda m, q: blend(m, q, q, q, 0.5, ["right_elbow", "nope"]), "unknown joint 'nope'"),
        (lambda m, q: joint_dofs(m, ["nope"]), "unknown joint 'nope'"),
        (lambda m, q: with_values(m, q[:-1], q, ["root"]), "base pose: expected 49"),
        (lambda m, q: with_values(m, q, np.r_[q, 0.0], ["root"]), "stored pose: expected 49"),
        (lambda m, q: with_values(m, np.where(np.arange(49) == 5, np.nan, q), q, ["root"]),
         "base pose.*finite"),
        (lambda m, q: blend(m, q, q, np.full(49, np.nan), 0.5, ["root"]), "stored pose.*finite"),
        (lambda m, q: blend(m, q, q, q, 1.5, ["root"]), "blend weight"),
        (lambda m, q: blend(m, q, q, q, -0.1, ["root"]), "blend weight"),
        (lambda m, q: blend(m, q, q, q, float("nan"), ["root"]), "blend weight"),
    ],
)  # fmt: skip
def test_bad_input_raises_input_error_naming_it(call, message: str) -> None:
    with pytest.raises(InputError, match=message):
        call(scene().model, key("stance"))


def test_joint_dofs_of_the_scene() -> None:
    m = scene().model
    np.testing.assert_array_equal(joint_dofs(m, ["root"]), np.arange(6))
    np.testing.assert_array_equal(joint_dofs(m, ["axe_root", "root"]), [*range(6), *range(41, 47)])
    elbow = joint_dofs(m, ["right_elbow", "right_elbow"])
    assert elbow.tolist() == [
        int(m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "right_elbow")])
    ]
