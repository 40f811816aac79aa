"""The side-frame template: a bogie's two side frames on the journals of its two wheelsets,
through the bearing adapters (the primary suspension of a three-piece bogie), built from the
engine's point–plane contacts.

Per journal (a wheelset's bearing under a side frame) three interfaces, each a contact
between the journal centre — a point of the wheelset on its axle's axis, so the wheelset's
spin does not move it — and a plane of the side frame's pedestal:

- **roof**: the pedestal roof rests on the adapter crown (plane normal −z through the journal
  centre at the reference: the adapter's height is in the reference geometry), with friction:
  the side frame slides on it fore–aft and sideways, and rocks about the crown (one point per
  adapter, so the side frame's roll is held by the springs above, as on the real bogie);
- **jaws**: two pedestal jaws a longitudinal clearance ahead of and behind the adapter
  (normals towards it): the adapter's fore–aft free travel, then stops;
- **lugs**: two lateral stops a lateral clearance to either side (normals towards it).

Or, with ``adapter_model = "pad"``, per journal an elastomeric **adapter pad** instead of the
three interfaces: a 6×6 spring-damper between the pedestal (seat, side-frame axes) and the
journal (top), whose top frame rides on the bearing housing — the wheelset's pose without its
spin (the engine's ``free_spin_b``: no moment about the axle is passed). Stiff along x, y, z
(``adapter_pad_*_mn_per_m``), slack in its three rotations (the side frame rocks on the pad
as on the crown; the wheelset's yaw against the side frame comes from the two pads' shear at
±``cg_lateral_m``: 2·k_x·b²), damping k·``ADAPTER_PAD_LOSS_S`` per axis. No clearance, no
friction: the pad shears.

The side frames are free bodies at the bogie centre's ±``cg_lateral_m``; the template returns
them in the form the suspension template takes (`SuspensionPorts.side_frames`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .interface import InterfaceLaw
from .suspension import SIDE_FRAMES


@dataclass(frozen=True)
class SideFrameParams:
    """Side frames and bearing adapters (SI unless the name says otherwise). Mass, inertia and
    c.g. are the paper's (T2); the rest is typical of three-piece bogies, with its source or
    **assumed** (docs/model.md)."""

    mass_kg: float = 526.3  # T2
    inertia_kg_m2: tuple[float, float, float] = (13.6, 175.0, 161.8)  # T2
    cg_height_m: float = 0.480  # T2
    cg_lateral_m: float = 0.978  # T2 (the rig's side-frame position)
    wheelbase_m: float = 1.725  # mbsim-wagons (lafer-unicamp), barbertruck.cpp
    adapter_longitudinal_clearance_mm: float = 3.0  # assumed: adapter–jaw free travel
    adapter_lateral_clearance_mm: float = 6.0  # assumed: adapter–lug free travel
    adapter_law: InterfaceLaw = field(
        default_factory=lambda: InterfaceLaw(200e6, 20e3, 0.30, 0.25)  # assumed
    )
    #: "contacts" (roof, jaws, lugs) or "pad" (an elastomeric pad: a 6×6 spring-damper)
    adapter_model: str = "contacts"
    adapter_pad_longitudinal_n_per_m: float = 5e6  # assumed
    adapter_pad_lateral_n_per_m: float = 5e6  # assumed
    adapter_pad_vertical_n_per_m: float = 200e6  # assumed (the roof contact's)

    def __post_init__(self) -> None:
        long_mm = self.adapter_longitudinal_clearance_mm
        checks = [
            ("mass_kg", self.mass_kg > 0),
            ("cg_lateral_m", 0.3 <= self.cg_lateral_m <= 1.5),
            ("wheelbase_m", 1.0 <= self.wheelbase_m <= 3.5),
            ("adapter_longitudinal_clearance_mm", 0 <= long_mm <= 50),
            ("adapter_lateral_clearance_mm", 0 <= self.adapter_lateral_clearance_mm <= 50),
            ("adapter_pad_longitudinal_n_per_m", self.adapter_pad_longitudinal_n_per_m > 0),
            ("adapter_pad_lateral_n_per_m", self.adapter_pad_lateral_n_per_m > 0),
            ("adapter_pad_vertical_n_per_m", self.adapter_pad_vertical_n_per_m > 0),
        ]
        if self.adapter_model not in ("contacts", "pad"):
            raise ValueError(
                f"side frame: adapter_model = {self.adapter_model!r}: one of 'contacts', 'pad'"
            )
        for name, ok in checks:
            v = getattr(self, name)
            if not (math.isfinite(v) and ok):
                raise ValueError(f"side frame: {name} = {v!r} is out of range")

    @classmethod
    def from_scenario(cls, data: dict, **overrides) -> SideFrameParams:
        """The side frame's mass, inertia and c.g. from a scenario's ``side_frame`` table."""
        sf = data["side_frame"]
        return cls(
            mass_kg=sf["mass_kg"],
            inertia_kg_m2=tuple(sf["inertia_kg_m2"]),
            cg_height_m=sf["cg_height_m"],
            cg_lateral_m=sf["cg_lateral_m"],
            **overrides,
        )


@dataclass
class SideFrames:
    """What the template added: per side (+1 left, −1 right) the side frame's engine index and
    reference c.g., and the adapter contacts by journal and interface."""

    side_frames: dict[float, tuple[int, tuple[float, float, float]]] = field(default_factory=dict)
    contacts: dict[str, dict[str, list[str]]] = field(default_factory=dict)
    #: the adapter pads' spring names by journal (``adapter_model = "pad"``)
    pads: dict[str, str] = field(default_factory=dict)


#: an adapter pad's damping per unit stiffness (s): about 6 % of critical for a 1.5 t wheelset
#: on 5 MN/m (9 Hz); assumed
ADAPTER_PAD_LOSS_S = 2e-3
#: the pad's rotational rates (N·m/rad): slack; the engine wants a positive definite stiffness
ADAPTER_PAD_SLACK = 1.0


def add_side_frames(
    b,
    params: SideFrameParams,
    wheelsets: list[tuple[int, tuple[float, float, float]]],
    *,
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0),
    prefix: str = "",
    friction: bool = True,
) -> SideFrames:
    """Adds the two side frames of a bogie at ``origin`` on its leading and trailing wheelsets
    (engine index and reference axle centre in world m, leading first)."""
    p = params
    if len(wheelsets) != 2:
        raise ValueError(f"a side frame sits on 2 wheelsets, got {len(wheelsets)}")
    o = np.asarray(origin, dtype=float)
    law = p.adapter_law.contact_kwargs(friction)
    cx = p.adapter_longitudinal_clearance_mm * 1e-3
    cy = p.adapter_lateral_clearance_mm * 1e-3
    out = SideFrames()
    for name, sy in SIDE_FRAMES.items():
        cg = o + np.array([0.0, sy * p.cg_lateral_m, p.cg_height_m])
        i_sf = b.add_free_body(prefix + name, p.mass_kg, list(p.inertia_kg_m2), cg.tolist())
        out.side_frames[sy] = (i_sf, tuple(cg))
        for k, (i_ws, axle) in enumerate(wheelsets, start=1):
            axle = np.asarray(axle, dtype=float)
            # the journal under this side frame: on the axle's axis, in wheelset coordinates
            on_axle = np.array([0.0, sy * p.cg_lateral_m, 0.0])
            journal = axle + on_axle
            tag = f"{prefix}{name}.adapter{k}"
            if p.adapter_model == "pad":
                kd = [
                    p.adapter_pad_longitudinal_n_per_m,
                    p.adapter_pad_lateral_n_per_m,
                    p.adapter_pad_vertical_n_per_m,
                ]
                stiffness = np.diag([*kd, ADAPTER_PAD_SLACK, ADAPTER_PAD_SLACK, ADAPTER_PAD_SLACK])
                damping = np.diag([ADAPTER_PAD_LOSS_S * rate for rate in kd] + [0.0, 0.0, 0.0])
                b.add_spring(
                    f"{tag}.pad",
                    i_sf,
                    i_ws,
                    stiffness,
                    (journal - cg).tolist(),
                    on_axle.tolist(),
                    damping=damping,
                    free_spin_b=True,
                )
                out.pads[tag] = f"{tag}.pad"
                continue
            names: dict[str, list[str]] = {"roof": [], "jaw": [], "lug": []}
            planes = [
                ("roof", journal, (0.0, 0.0, -1.0)),
                ("jaw", journal + np.array([cx, 0.0, 0.0]), (-1.0, 0.0, 0.0)),
                ("jaw", journal - np.array([cx, 0.0, 0.0]), (1.0, 0.0, 0.0)),
                ("lug", journal + np.array([0.0, cy, 0.0]), (0.0, -1.0, 0.0)),
                ("lug", journal - np.array([0.0, cy, 0.0]), (0.0, 1.0, 0.0)),
            ]
            for j, (kind, plane_point, normal) in enumerate(planes):
                suffix = {0: "roof", 1: "jaw_front", 2: "jaw_rear", 3: "lug_left", 4: "lug_right"}
                cname = f"{tag}.{suffix[j]}"
                b.add_contact(
                    cname,
                    i_ws,
                    on_axle.tolist(),
                    i_sf,
                    (plane_point - cg).tolist(),
                    list(normal),
                    **law,
                )
                names[kind].append(cname)
            out.contacts[tag] = names
    return out
