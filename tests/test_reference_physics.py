"""The reference's robots (`evomorph.reference.PHYSICS`), each switch on a small case computed by
hand from the reference source (docs/reproduction.md names the files and lines): the hinge's
plate, the module geometry, the linear actuator's plate, self-collision, the velocity servo,
the spawn and the overlap rule."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from named_bodies import OVERLAP_ACROSS_LINKS, OVERLAPPING

from evomorph.body.geometry import layout
from evomorph.body.grid import place
from evomorph.body.modules import DEFAULT_CATALOGUE, catalogue_for
from evomorph.body.tree import parse_body
from evomorph.reference import BUGS, NONE, PHYSICS, ReferenceSwitches
from evomorph.sim.evaluator import SimulationSettings, prepare, run_episode
from evomorph.sim.mjcf import body_problem, build_model, mjcf_xml
from evomorph.sim.terrain import plain_terrain, reference_terrain

ALL = ReferenceSwitches()
HINGE_BRICK = {
    "type": "core",
    "children": {"front": {"type": "hinge", "children": {"front": {"type": "brick"}}}},
}
LA_BRICK = {
    "type": "core",
    "children": {"front": {"type": "linear_actuator", "children": {"front": {"type": "brick"}}}},
}


def chain(n: int, kind: str = "hinge") -> dict:
    """The core and ``n`` modules of ``kind`` in a line from its front slot."""
    node: dict | None = None
    for _ in range(n):
        node = {"type": kind, **({"children": {"front": node}} if node else {})}
    return {"type": "core", "children": {"front": node}}


def _parts(data: dict, catalogue=DEFAULT_CATALOGUE) -> dict:
    lay = layout(place(parse_body(data)), catalogue)
    return lay, {(b.module, b.part): b for b in lay.boxes}


def _span(box, axis: int) -> tuple[float, float]:
    c, h = box.center_m[axis], box.half_size_m[axis]
    return (c - h, c + h)


def test_the_hinge_and_its_plate_where_the_reference_builder_puts_them() -> None:
    # The reference's SDF builder, hinge on the core's front and a brick on it (mm, y along
    # the limb from the core's centre): frame 44.5–66.5; servo 58.775–83.275, x ±12.875;
    # servo2 82.275–83.275, x −18…+16 (1 mm along the axis −x), z ±17; joint at 60.15 about
    # −x; brick 81.775–122.775.
    lay, parts = _parts(HINGE_BRICK)
    mm = pytest.approx
    assert _span(parts[1, "frame"], 1) == mm((0.0445, 0.0665))
    assert _span(parts[1, "servo"], 1) == mm((0.058775, 0.083275))
    assert _span(parts[1, "servo"], 0) == mm((-0.012875, 0.012875))
    plate = parts[1, "servo2"]
    assert _span(plate, 1) == mm((0.082275, 0.083275))
    assert _span(plate, 0) == mm((-0.018, 0.016))
    assert _span(plate, 2) == mm((-0.017, 0.017))
    assert plate.mass_kg == 0.0 and plate.group == parts[1, "servo"].group == 1
    assert _span(parts[2, "brick"], 1) == mm((0.081775, 0.122775))
    (joint,) = lay.joints
    assert joint.axis == (-1, 0, 0)
    assert joint.anchor_m == mm((0.0, 0.06015, 0.0))
    # evomorph's earlier hinge: two boxes, axis +x at 0.0445 + 0.0175
    earlier, old = _parts(HINGE_BRICK, catalogue_for(()))
    assert (1, "servo2") not in old
    assert earlier.joints[0].axis == (1, 0, 0)
    assert earlier.joints[0].anchor_m == mm((0.0, 0.062, 0.0))


def test_the_plate_turns_with_the_hinge_and_is_the_lowest_part_of_a_hinge_chain() -> None:
    # orientation 90: the axis is +z (up) and the plate's 1 mm offset points up with it
    lay, parts = _parts(
        {"type": "core", "children": {"front": {"type": "hinge", "orientation": 90}}}
    )
    assert lay.joints[0].axis == (0, 0, 1)
    assert _span(parts[1, "servo2"], 2) == pytest.approx((-0.016, 0.018))
    # on a hinge chain the plate reaches 17 mm below the axis, the servo only 7.5 mm
    _, parts = _parts(chain(3))
    assert _span(parts[3, "servo2"], 2)[0] == pytest.approx(-0.017)
    assert _span(parts[3, "servo"], 2)[0] == pytest.approx(-0.0075)


def test_the_linear_actuator_where_the_reference_builder_puts_it() -> None:
    # b4988940: frame 0–45 mm from the parent face, rod 24–59 (9 g), a massless 1 × 5 × 5 mm
    # end plate 61–62, the child face at 59 and a brick overhanging it by 1.5 mm.
    _, parts = _parts(LA_BRICK)
    face = 0.0445
    assert _span(parts[1, "frame"], 1) == pytest.approx((face, face + 0.045))
    assert _span(parts[1, "rod"], 1) == pytest.approx((face + 0.024, face + 0.059))
    plate = parts[1, "plate"]
    assert _span(plate, 1) == pytest.approx((face + 0.061, face + 0.062))
    assert plate.half_size_m == pytest.approx((0.0025, 0.0005, 0.0025))
    assert (plate.mass_kg, parts[1, "rod"].mass_kg) == (0.0, pytest.approx(0.009))
    assert _span(parts[2, "brick"], 1)[0] == pytest.approx(face + 0.0575)


def _robot_pairs(model: mujoco.MjModel) -> set[tuple[str, str]]:
    names = {
        tuple(sorted((model.geom(int(a)).name, model.geom(int(b)).name)))
        for a, b in zip(model.pair_geom1, model.pair_geom2, strict=True)
    }
    return {p for p in names if all(n.startswith("m") for n in p)}


def test_self_collision_pairs_exactly_the_links_no_joint_joins() -> None:
    # core + two hinges: links {core, frame 1}, {servo 1, plate 1, frame 2}, {servo 2, plate 2};
    # only the first and the last are not joined: 2 × 2 pairs
    body = place(parse_body(chain(2)))
    model, _ = build_model(body, plain_terrain(), DEFAULT_CATALOGUE, reference=ALL)
    assert _robot_pairs(model) == {
        ("m0_core", "m2_servo"),
        ("m0_core", "m2_servo2"),
        ("m1_frame", "m2_servo"),
        ("m1_frame", "m2_servo2"),
    }
    off = ReferenceSwitches(physics=ALL.physics - {"self_collision"})
    model, _ = build_model(body, plain_terrain(), DEFAULT_CATALOGUE, reference=off)
    assert _robot_pairs(model) == set()


def test_a_curled_snake_touches_itself_only_with_self_collision() -> None:
    # nine hinges held at their upper stop curl the chain back over the core
    settings = {
        name: SimulationSettings(seconds=3.0, steering=False, reference=ref)
        for name, ref in (
            ("on", ALL),
            ("off", ReferenceSwitches(physics=ALL.physics - {"self_collision"})),
        )
    }
    from evomorph.brain.weights import CpgWeights
    from evomorph.robot import Robot

    body = parse_body(chain(9))
    brain = CpgWeights.random(place(body), np.random.default_rng(0))
    touched = {}
    for name, s in settings.items():
        prepared = prepare(Robot(body=body, brain=brain), plain_terrain(), s)
        assert not isinstance(prepared, str)
        data = mujoco.MjData(prepared.model)
        hold = np.full((24, 9), 1.0)
        self_contacts = []

        def watch(model, data, t, out=self_contacts):
            out.extend(
                c
                for c in data.contact[: data.ncon]
                if model.geom_bodyid[c.geom[0]] > 0 and model.geom_bodyid[c.geom[1]] > 0
            )

        from evomorph.sim.evaluator import make_schedule

        run_episode(
            prepared,
            s,
            controls=hold,
            data=data,
            schedule=make_schedule(s, frame_hz=50.0),
            on_frame=watch,
        )
        touched[name] = len(self_contacts)
    assert touched["on"] > 0 and touched["off"] == 0


def _one_hinge(reference: ReferenceSwitches, *, load_nm: float, target_rad: float) -> list[float]:
    """The joint velocity (rad/s) of a single front hinge in zero gravity, servo commanded
    toward ``target_rad`` once at t = 0 and an opposing torque ``load_nm`` on the joint, after
    each of 10 steps of 5 ms."""
    body = place(parse_body({"type": "core", "children": {"front": {"type": "hinge"}}}))
    catalogue = catalogue_for(reference.physics)
    model, info = build_model(body, plain_terrain(), catalogue, reference=reference)
    model.opt.gravity[:] = 0.0
    data = mujoco.MjData(model)
    settings = SimulationSettings(catalogue=catalogue, reference=reference)
    from evomorph.sim.evaluator import VelocityServo

    dof = int(model.jnt_dofadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "j1")])
    if reference.on("velocity_servo"):
        VelocityServo(info, settings).command(np.array([target_rad]), data.qpos, data.qvel)
    else:
        data.ctrl[0] = target_rad
    speeds = []
    for _ in range(10):
        data.qfrc_applied[dof] = -load_nm * np.sign(target_rad)
        mujoco.mj_step(model, data)
        speeds.append(float(data.qvel[dof]))
    return speeds


def test_the_velocity_servo_commands_the_references_law() -> None:
    # v = clamp(clamp(0.9·(target − q), ±1) / Δt, ±5.236) with Δt = 1/8 s: 0.9 · 0.5 / 0.125 =
    # 3.6 rad/s for a 0.5 rad error; 0.9 · 0.7 / 0.125 = 5.04; 0.9 · 0.75 / 0.125 = 5.4 → 5.236
    body = place(parse_body({"type": "core", "children": {"front": {"type": "hinge"}}}))
    model, info = build_model(body, plain_terrain(), reference=ALL)
    data = mujoco.MjData(model)
    from evomorph.sim.evaluator import VelocityServo

    servo = VelocityServo(info, SimulationSettings(reference=ALL))
    motor = int(info.motor_dof_adr[0])
    for target, expected in ((0.5, 3.6), (0.7, 5.04), (0.75, 5.236), (-0.75, -5.236)):
        servo.command(np.array([target]), data.qpos, data.qvel)
        assert data.qvel[motor] == pytest.approx(expected)
    assert model.nu == 0 and model.ntendon == 1
    assert model.tendon_frictionloss[0] == pytest.approx(0.17658)
    assert model.dof_damping[int(model.jnt_dofadr[1])] == 0.0


def test_the_velocity_servo_gives_its_full_effort_at_speed() -> None:
    # commanded 3.6 rad/s against 0.15 N·m (85 % of the 0.17658 N·m limit): the reference's
    # motor reaches and holds the speed; evomorph's earlier position servo, whose damping
    # takes 0.0337 N·m·s/rad, stays far below it
    speeds = _one_hinge(ALL, load_nm=0.15, target_rad=0.5)
    assert speeds == pytest.approx([3.6] * 10, rel=0.02)  # a 9 g servo: at speed in one step
    assert _one_hinge(ALL, load_nm=0.0, target_rad=0.5)[0] == pytest.approx(3.6, rel=0.02)
    earlier = _one_hinge(NONE, load_nm=0.15, target_rad=0.5)
    assert max(earlier) < 0.5 * 3.6
    # above the effort limit the load turns the joint backwards (into its stop)
    assert min(_one_hinge(ALL, load_nm=0.3, target_rad=0.5)) < -10.0


def _lowest_box_z(model: mujoco.MjModel) -> float:
    """The world z (m) of the lowest point of the robot's boxes at spawn."""
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    boxes = [
        g
        for g in range(model.ngeom)
        if model.geom_bodyid[g] > 0 and model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX
    ]
    return min(
        float(
            data.geom_xpos[g, 2] - (np.abs(data.geom_xmat[g].reshape(3, 3)) @ model.geom_size[g])[2]
        )
        for g in boxes
    )


def test_the_spawn_clearance_and_the_bug_that_ignores_the_hills() -> None:
    body = place(parse_body(chain(9)))
    hills = reference_terrain()
    x0, x1, y0, y1 = layout(body, DEFAULT_CATALOGUE).footprint_m()
    ground = float(hills.max_height_m(x0, x1, y0, y1))
    assert ground > 0.0  # so the bug starts this chain inside the hill under it
    for reference, lowest in (
        (ALL, ground + 0.03),
        (ReferenceSwitches(physics=ALL.physics - {"spawn_clearance"}), ground + 0.02),
        (ReferenceSwitches(bugs=frozenset({"spawn_ignores_terrain"})), 0.03),
    ):
        model, _ = build_model(body, hills, DEFAULT_CATALOGUE, reference=reference)
        assert _lowest_box_z(model) == pytest.approx(lowest, abs=1e-9)


def test_only_links_that_no_joint_joins_reject_a_body() -> None:
    # the core and three bricks, one in the core's place: all four in the core's link, which
    # the reference never checks against itself; evomorph's earlier rule rejects it
    body = place(parse_body(OVERLAPPING))
    assert body_problem(body, reference=ALL) is None
    earlier = catalogue_for(())
    assert "overlap" in body_problem(body, earlier, reference=NONE)
    across = body_problem(place(parse_body(OVERLAP_ACROSS_LINKS)), reference=ALL)
    assert across is not None and "module 0 (core) and module 4" in across


def test_the_switch_lists_and_the_config_schema_agree() -> None:
    from evomorph.config import config_schema

    schema = config_schema()["properties"]["reference"]["properties"]
    assert schema["physics"]["items"]["enum"] == list(PHYSICS)
    assert schema["physics"]["default"] == list(PHYSICS)
    assert schema["bugs"]["items"]["enum"] == list(BUGS)
    assert schema["bugs"]["default"] == []
    assert ReferenceSwitches() == ReferenceSwitches(physics=frozenset(PHYSICS))


def test_an_unknown_switch_names_itself_and_the_allowed_ones() -> None:
    from evomorph.errors import InputError

    with pytest.raises(InputError, match=r"unknown name\(s\) \['hinge_plates'\]; allowed: hinge"):
        ReferenceSwitches(physics=frozenset({"hinge_plates"}))


def test_the_mjcf_of_every_switch_off_is_evomorphs_earlier_model() -> None:
    body = place(parse_body(chain(3)))
    earlier = catalogue_for(())
    text, _, _ = mjcf_xml(body, plain_terrain(), earlier, reference=NONE)
    assert "<position" in text and "servo2" not in text and "<tendon>" not in text
