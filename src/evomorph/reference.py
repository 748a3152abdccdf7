"""The reference study's computation, as switches: the one list of what its code does that
evomorph can reproduce (docs/reproduction.md has each one's source lines and evidence).

Two kinds, one config section (``reference``):

* **physics** (`PHYSICS`): how the reference's robots are built and driven, where evomorph
  had modelled them otherwise. All on by default: the study simulated them. Turning one off
  gives evomorph's earlier model for that item, so an ablation can take the items apart.
* **bugs** (`BUGS`): mistakes in the reference code, in the genome, the controller and the
  simulation. All off by default: evomorph does the corrected thing unless a name is listed.

With ``physics: []`` and ``bugs: []`` the model is exactly evomorph's earlier one.
"""

from __future__ import annotations

from collections.abc import Collection, Mapping
from dataclasses import dataclass, field

from evomorph.errors import InputError


@dataclass(frozen=True, kw_only=True)
class Switch:
    """One reference behaviour: its ``name`` in the config, the ``layer`` it changes (body,
    simulation, controller, genome, evolution), what the reference ``does`` and what evomorph
    does ``otherwise`` (with the switch off)."""

    name: str
    layer: str
    does: str
    otherwise: str


PHYSICS: Mapping[str, Switch] = {
    s.name: s
    for s in (
        Switch(
            name="hinge_plate",
            layer="body",
            does="the hinge has a third collision box, a massless 1 × 34 × 34 mm plate at its "
            "child-side face (the reference's servo2)",
            otherwise="the hinge's frame and servo boxes only",
        ),
        Switch(
            name="self_collision",
            layer="simulation",
            does="links that no joint joins collide with each other (self_collide on every link)",
            otherwise="robot geoms collide with the terrain only",
        ),
        Switch(
            name="velocity_servo",
            layer="simulation",
            does="at each control update the servo commands the joint velocity "
            "clamp(clamp(0.9·(target − q), ±1) / Δt, ±max speed) and holds it with at most "
            "the effort limit; no joint damping or armature",
            otherwise="a position servo (kp 3 N·m/rad, damping = max torque / max speed, "
            "armature 2e-4)",
        ),
        Switch(
            name="spawn_clearance",
            layer="simulation",
            does="the robot's lowest point starts 3 cm above the ground",
            otherwise="2 cm above the ground",
        ),
        Switch(
            name="joined_links_overlap",
            layer="simulation",
            does="a body is rejected only when boxes of links that no joint joins overlap at rest",
            otherwise="any two modules that overlap at rest reject the body",
        ),
        Switch(
            name="module_geometry",
            layer="body",
            does="the modules' parts where the reference places them: the hinge axis 15.65 mm "
            "from the parent face and turning about −R, the hinge 38.775 mm long; brick slots "
            "19 mm from the centre, so bricks overhang them by 1.5 mm; the linear actuator's "
            "rod ending at its child face 59 mm out, its end plate 2 mm beyond",
            otherwise="the hinge axis 17.5 mm from the parent face about R, the hinge 38 mm "
            "long; brick slots on the box's faces; the actuator 58 mm long, its end plate at "
            "the child face",
        ),
        Switch(
            name="la_plate",
            layer="body",
            does="the linear actuator's end plate is 1 × 5 × 5 mm and massless",
            otherwise="2 × 20 × 20 mm, carrying 20 % of the rod's mass",
        ),
    )
}

BUGS: Mapping[str, Switch] = {
    s.name: s
    for s in (
        Switch(
            name="copy_parent_1",
            layer="evolution",
            does="no crossover: every genome has the ID 0, and MultiNEAT's Mate returns the "
            "mother for equal IDs, so the child is a copy of parent 1",
            otherwise="NEAT crossover of the two parents",
        ),
        Switch(
            name="one_activation_step",
            layer="genome",
            does="each CPPN query is one MultiNEAT Activate() step from the state the previous "
            "query left (hidden values lag one query); add-link may then close loops",
            otherwise="a full feed-forward evaluation per query",
        ),
        Switch(
            name="discarded_severe_weights",
            layer="genome",
            does="a severe weight mutation draws a new weight for every link and stores none",
            otherwise="the severe weight mutation stores its weights",
        ),
        Switch(
            name="bias_is_last_input",
            layer="genome",
            does="MultiNEAT's bias neuron, whose links add-neuron never splits, is the last "
            "input (d, z2) rather than the constant 1",
            otherwise="the bias is the constant 1, the first input",
        ),
        Switch(
            name="la_target_metres",
            layer="controller",
            does="the linear actuator's target is the CPG output o in metres, as the "
            "reference's position motor does for every joint",
            otherwise="the target is (o + 1)/2 of the stroke",
        ),
        Switch(
            name="spawn_ignores_terrain",
            layer="simulation",
            does="the robot is inserted with its lowest point at the clearance above z = 0 "
            "whatever the terrain, so on the hills it can start inside a hill",
            otherwise="the lowest point at the clearance above the highest terrain point under "
            "the robot's footprint",
        ),
    )
}


def _names(kind: str, given: object, known: Mapping[str, Switch]) -> frozenset[str]:
    if isinstance(given, str) or not isinstance(given, Collection):
        raise InputError(f"reference {kind} must be a list of names, got {given!r}")
    unknown = sorted({str(n) for n in given} - known.keys())
    if unknown:
        raise InputError(
            f"reference {kind}: unknown name(s) {unknown}; allowed: {', '.join(known)}"
        )
    return frozenset(given)


@dataclass(frozen=True, kw_only=True)
class ReferenceSwitches:
    """Which reference behaviours a study reproduces: ``physics`` (names of `PHYSICS`, all by
    default) and ``bugs`` (names of `BUGS`, none by default). `InputError` for an unknown
    name."""

    physics: frozenset[str] = field(default_factory=lambda: frozenset(PHYSICS))
    bugs: frozenset[str] = frozenset()

    def __post_init__(self) -> None:
        object.__setattr__(self, "physics", _names("physics", self.physics, PHYSICS))
        object.__setattr__(self, "bugs", _names("bugs", self.bugs, BUGS))

    def on(self, name: str) -> bool:
        """Whether the physics item or bug ``name`` is reproduced."""
        if name not in PHYSICS and name not in BUGS:
            raise KeyError(name)
        return name in self.physics or name in self.bugs

    def to_dict(self) -> dict[str, list[str]]:
        """As the config's ``reference`` section: names in the catalogue's order."""
        return {
            "physics": [n for n in PHYSICS if n in self.physics],
            "bugs": [n for n in BUGS if n in self.bugs],
        }


#: Evomorph's model before the reference's physics were added: every switch off.
NONE = ReferenceSwitches(physics=frozenset(), bugs=frozenset())
