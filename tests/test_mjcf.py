"""The MJCF builder: sizes, masses, joints, actuators, friction, placement, terrains, with
every reference switch off (evomorph's earlier model: position servos, robot-terrain contacts
only); tests/test_reference_physics.py has the reference's model."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from named_bodies import OVERLAPPING

from evomorph.body.geometry import layout
from evomorph.body.grid import place
from evomorph.body.modules import catalogue_for
from evomorph.body.tree import parse_body
from evomorph.reference import NONE
from evomorph.sim.mjcf import (
    EARLIER_CLEARANCE_M,
    FLAT_MARGIN_M,
    FLOOR_GAP_M,
    PhysicsOptions,
    body_problem,
    build_model,
)
from evomorph.sim.terrain import plain_terrain, rough_terrain

MIXED = {
    "type": "core",
    "children": {
        "front": {"type": "hinge", "children": {"front": {"type": "brick"}}},
        "right": {"type": "linear_actuator", "children": {"front": {"type": "brick"}}},
        "left": {"type": "hinge", "orientation": 90, "children": {"front": {"type": "hinge"}}},
    },
}


EARLIER = catalogue_for(NONE.physics)


def _compile(tree=MIXED, terrain=None, catalogue=EARLIER, **physics):
    body = place(parse_body(tree))
    model, info = build_model(
        body,
        terrain or plain_terrain(),
        catalogue,
        physics=PhysicsOptions(**physics),
        reference=NONE,
    )
    return body, model, info


def test_masses_and_sizes_reach_the_model() -> None:
    body, model, info = _compile()
    total = sum(EARLIER.mass_kg(m.type) for m in body.modules)
    assert model.body_mass[1:].sum() == pytest.approx(total, rel=1e-9)
    lay = layout(body, EARLIER)
    for box in lay.boxes:
        gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"m{box.module}_{box.part}")
        assert gid >= 0
        np.testing.assert_allclose(model.geom_size[gid], box.half_size_m, rtol=1e-12)
        # geom mass = density x volume
        body_id = model.geom_bodyid[gid]
        assert model.body_mass[body_id] >= box.mass_kg - 1e-12
    # core body: core box + the parent-side frames of its hinge and LA children
    hinge, la = EARLIER.hinge, EARLIER.linear_actuator
    core_mass = EARLIER.core.box.mass_kg + 2 * hinge.frame.mass_kg + la.frame.mass_kg
    assert model.body_mass[info.core_body_id] == pytest.approx(core_mass)
    assert model.nbody == 1 + len(lay.group_parent)  # world + one body per rigid group


def test_joints_actuators_friction_and_options() -> None:
    body, model, info = _compile()
    hinge, la = EARLIER.hinge, EARLIER.linear_actuator
    assert model.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE
    assert model.body_jntadr[info.core_body_id] == 0
    assert model.nu == len(body.actuators) == 4
    for a, m in enumerate(body.actuators):
        j = model.actuator_trnid[a, 0]
        assert model.jnt_limited[j]
        assert model.actuator_forcelimited[a] and model.actuator_ctrllimited[a]
        assert model.actuator_biasprm[a, 2] == 0.0  # kv = 0
        dof = model.jnt_dofadr[j]
        if m.type == "hinge":
            assert model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE
            np.testing.assert_allclose(model.jnt_range[j], [-0.785, 0.785])
            np.testing.assert_allclose(model.actuator_forcerange[a], [-0.17658, 0.17658])
            np.testing.assert_allclose(model.actuator_ctrlrange[a], [-0.785, 0.785])
            assert model.actuator_gainprm[a, 0] == hinge.kp_nm_per_rad == 3.0
            assert model.dof_damping[dof] == pytest.approx(0.17658 / 5.236)
            assert model.dof_armature[dof] == pytest.approx(2e-4)
            np.testing.assert_allclose(model.jnt_axis[j], np.abs(m.right) * np.sign(m.right))
        else:
            assert model.jnt_type[j] == mujoco.mjtJoint.mjJNT_SLIDE
            np.testing.assert_allclose(model.jnt_range[j], [0.0, la.stroke_m])
            np.testing.assert_allclose(model.actuator_forcerange[a], [-0.17658, 0.17658])
            np.testing.assert_allclose(model.actuator_ctrlrange[a], [0.0, 0.035])
            assert model.actuator_gainprm[a, 0] == la.kp_n_per_m
            np.testing.assert_allclose(model.jnt_axis[j], m.forward)
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert model.opt.timestep == 0.005
    np.testing.assert_allclose(model.opt.gravity, [0, 0, -9.8])
    np.testing.assert_array_equal(info.side, [0, 1, -1, -1])  # front, right, left, left
    np.testing.assert_allclose(info.ctrl_gain, [1, la.stroke_m / 2, 1, 1])


def _contact_pairs(model: mujoco.MjModel) -> set[tuple[str, str]]:
    return {
        (model.geom(int(g1)).name, model.geom(int(g2)).name)
        for g1, g2 in zip(model.pair_geom1, model.pair_geom2, strict=True)
    }


@pytest.mark.parametrize("kind", ["plain", "rough"])
def test_contacts_robot_with_ground_only_with_friction(kind: str) -> None:
    terrain = plain_terrain() if kind == "plain" else rough_terrain(size_m=2.0, seed=3)
    grounds = ["ground"] if kind == "plain" else ["field", "floor"]
    body, model, _ = _compile(terrain=terrain, friction=0.7)
    robot = [model.geom(g).name for g in range(model.ngeom) if model.geom_bodyid[g] > 0]
    assert len(robot) == len(layout(body, EARLIER).boxes)
    # every robot geom meets every ground geom, and nothing else meets anything
    assert _contact_pairs(model) == {(g, r) for r in robot for g in grounds}
    assert model.npair == len(robot) * len(grounds)
    assert not model.geom_contype.any() and not model.geom_conaffinity.any()
    np.testing.assert_array_equal(model.pair_dim, 3)
    np.testing.assert_allclose(model.pair_friction, [[0.7, 0.7, 0.005, 1e-4, 1e-4]] * model.npair)
    # and they do touch: the robot comes to rest on the ground, not below it
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, 400)
    assert data.ncon > 0
    assert {model.geom(int(c.geom[0])).name for c in data.contact[: data.ncon]} <= set(grounds)


def test_linear_actuator_override_reaches_the_model() -> None:
    catalogue = EARLIER.with_linear_actuator(max_force_n=2.0, stroke_m=0.1, length_m=0.1)
    _, model, info = _compile(catalogue=catalogue)
    a = info.actuator_kinds.index("linear_actuator")
    np.testing.assert_allclose(model.actuator_forcerange[a], [-2.0, 2.0])
    np.testing.assert_allclose(model.jnt_range[model.actuator_trnid[a, 0]], [0.0, 0.1])
    # the servo stiffness scales with the force: saturation at the reference's 5 mm error
    assert model.actuator_gainprm[a, 0] == pytest.approx(35.0 * 2.0 / 0.17658)
    assert 2.0 / model.actuator_gainprm[a, 0] == pytest.approx(0.17658 / 35.0)


def test_spawn_two_centimetres_above_plain_ground() -> None:
    _, model, info = _compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    robot = model.geom_bodyid > 0
    lowest = np.min(
        [
            data.geom_xpos[g, 2] - np.abs(data.geom_xmat[g].reshape(3, 3)) @ model.geom_size[g]
            for g in np.flatnonzero(robot)
        ],
        axis=0,
    )[2]
    assert lowest == pytest.approx(EARLIER_CLEARANCE_M, abs=1e-9)
    np.testing.assert_allclose(data.qpos[:3], [0, 0, info.spawn_z_m])
    np.testing.assert_allclose(data.qpos[3:7], [1, 0, 0, 0])  # facing +y as built


def test_rough_terrain_height_field_and_border() -> None:
    terrain = rough_terrain(size_m=4.0, seed=5)
    _, model, info = _compile(terrain=terrain)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    assert model.nhfield == 1
    h = terrain.heights_m
    x0, x1, y0, y1 = info.layout.footprint_m()
    assert info.spawn_z_m + info.layout.lowest_z_m == pytest.approx(
        terrain.max_height_m(x0, x1, y0, y1) + EARLIER_CLEARANCE_M
    )
    field = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "field")
    geomgroup = None
    rng = np.random.default_rng(0)
    for _ in range(20):  # vertices of the grid: ray hits the stored height
        i, j = rng.integers(1, h.shape[0] - 1), rng.integers(1, h.shape[1] - 1)
        x = terrain.origin_x_m + j * terrain.spacing_m
        y = terrain.origin_y_m + i * terrain.spacing_m
        geomid = np.array([-1], dtype=np.int32)
        dist = mujoco.mj_ray(
            model, data, np.array([x, y, 1.0]), np.array([0, 0, -1.0]), geomgroup, 1, 1, geomid
        )
        assert geomid[0] == field
        assert 1.0 - dist == pytest.approx(h[i, j], abs=1e-5)
    # around the grid: flat ground at z = 0 in the same field out to FLAT_MARGIN_M, then a
    # floor plane below the deepest hollow; and nothing covers a hollow
    edge = terrain.size_m / 2 + FLAT_MARGIN_M
    for x, y, name, z in (
        (2.5, 0.0, "field", 0.0),
        (-edge + 0.3, 7.0, "field", 0.0),
        (0.3, -2.2, "field", 0.0),
        (1.0, edge + 0.5, "floor", float(h.min()) - FLOOR_GAP_M),
        (-40.0, 3.0, "floor", float(h.min()) - FLOOR_GAP_M),
    ):
        geomid = np.array([-1], dtype=np.int32)
        dist = mujoco.mj_ray(
            model, data, np.array([x, y, 1.0]), np.array([0, 0, -1.0]), None, 1, 1, geomid
        )
        assert model.geom(geomid[0]).name == name
        assert 1.0 - dist == pytest.approx(z, abs=1e-6)
    lowest = np.unravel_index(np.argmin(h), h.shape)
    assert h[lowest] < 0  # the field has hollows and they stay open
    x = terrain.origin_x_m + lowest[1] * terrain.spacing_m
    y = terrain.origin_y_m + lowest[0] * terrain.spacing_m
    dist = mujoco.mj_ray(
        model, data, np.array([x, y, 1.0]), np.array([0, 0, -1.0]), None, 1, 1, geomid
    )
    assert 1.0 - dist == pytest.approx(h[lowest], abs=1e-5)


def test_overlapping_body_is_reported() -> None:
    body = place(parse_body(OVERLAPPING))
    reason = body_problem(body, EARLIER, reference=NONE)
    assert reason is not None and "overlap" in reason and "module 0 (core)" in reason
    assert body_problem(place(parse_body(MIXED)), EARLIER, reference=NONE) is None


@pytest.mark.parametrize("cone", ["pyramidal", "elliptic"])
def test_cone_option(cone: str) -> None:
    _, model, _ = _compile(cone=cone, impratio=10.0)
    expected = (
        mujoco.mjtCone.mjCONE_ELLIPTIC if cone == "elliptic" else mujoco.mjtCone.mjCONE_PYRAMIDAL
    )
    assert model.opt.cone == expected and model.opt.impratio == 10.0
