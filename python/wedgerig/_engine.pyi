"""Type stubs of the compiled engine (crates/wedgerig-py). SI units throughout."""

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

__version__: str

class SimulationError(RuntimeError):
    """A run that could not go on; the message says when (simulated time) and why."""

Vec3 = Sequence[float]
Vec6 = Sequence[float]

class ModelBuilder:
    def __init__(self, gravity: Vec3 = ...) -> None: ...
    def add_free_body(
        self,
        name: str,
        mass: float,
        inertia: Vec3,
        position: Vec3,
        rotation_vector: Vec3 = ...,
        velocity: Vec3 = ...,
        angular_velocity: Vec3 = ...,
    ) -> int: ...
    def add_fixed_body(
        self, name: str, mass: float, inertia: Vec3, position: Vec3, rotation_vector: Vec3 = ...
    ) -> int: ...
    def add_driven_body(
        self,
        name: str,
        mass: float,
        inertia: Vec3,
        position: Vec3,
        rotation_vector: Vec3 = ...,
        offset: Vec6 = ...,
        ramp_time: float = ...,
        amplitude: Vec6 = ...,
        frequency_hz: float = ...,
        start_time: float = ...,
    ) -> int: ...
    def add_spring(
        self,
        name: str,
        body_a: int,
        body_b: int,
        stiffness: npt.NDArray[np.float64],
        frame_a_position: Vec3,
        frame_b_position: Vec3,
        frame_a_rotation: Vec3 = ...,
        frame_b_rotation: Vec3 = ...,
        damping: npt.NDArray[np.float64] | None = None,
        free_spin_b: bool = False,
    ) -> int: ...
    def add_contact(
        self,
        name: str,
        point_body: int,
        point: Vec3,
        plane_body: int,
        plane_point: Vec3,
        plane_normal: Vec3,
        stiffness: float,
        damping: float,
        mu_static: float,
        mu_sliding: float,
        stribeck_velocity: float,
        stribeck_exponent: float,
        tangential_stiffness: float,
        tangential_damping: float,
        friction_law: str = "stick-spring",
        regularization_velocity: float = 1e-4,
    ) -> int: ...
    def add_suspension(
        self,
        keys: dict[str, float],
        layout: str,
        bolster: int,
        side_frame_l: int,
        side_frame_r: int,
        drop: float = 0.0,
        friction: bool = True,
        friction_law: str = "stick-spring",
        origin: Vec3 = ...,
        prefix: str = "",
    ) -> list[tuple[str, tuple[float, float, float], list[list[str]]]]:
        """The suspension template (crates/wedgerig-suspension) between the bolster and the
        two side frames, at the bogie centre ``origin`` (m), names prefixed with ``prefix``:
        per wedge its name, reference c.g. and contact names per interface."""
    def add_wheelrail(
        self,
        name: str,
        wheelset: int,
        rail: int,
        y_start: float,
        y_step: float,
        roll: list[float],
        axle_height: list[float],
        points: list[dict[str, list[float]]],
        *,
        e_star: float = ...,
        shear_modulus: float = 82e9,
        poisson: float = 0.28,
        damping: float = 0.5,
        creep_law: str = "polach",
        mu: float = 0.3,
        polach_a: float = 1.0,
        polach_b: float = 0.0,
        polach_ka: float = 1.0,
        polach_ks: float = 1.0,
        min_rolling_speed: float = 0.1,
        min_curvature: float = 1.0,
        max_curvature: float = 200.0,
    ) -> int:
        """A wheelset on the rails of a rail body through a rigid contact table (SI)."""
    def set_track_speed(
        self,
        initial: float,
        acceleration: float = 0.0,
        ramp_start: float = 0.0,
        ramp_end: float = 0.0,
    ) -> None:
        """Forward speed V(t) of the track frame (m/s; ramp in m/s² between the times, s)."""
    def set_track_irregularity(
        self,
        s_start: float,
        s_step: float,
        vertical: list[float],
        alignment: list[float],
        cross_level: list[float],
        gauge: list[float],
    ) -> None:
        """Track irregularities along the distance s (m, uniform grid; m), zero outside."""
    def set_track_layout(self, s: list[float], curvature: list[float], roll: list[float]) -> None:
        """Curved track: curvature (1/m, + left) and track-plane roll (rad, + lifting the left
        rail) at the knots s (m), linear between, constant beyond."""
    def body_names(self) -> list[str]: ...
    def free_body_inertias(self) -> list[tuple[str, float, tuple[float, float, float]]]: ...
    def counts(self) -> tuple[int, int, int]: ...
    def to_json(self) -> str:
        """The model as JSON text, every number exactly (the FMU's resources/model.json)."""

class Simulator:
    def __init__(
        self,
        builder: ModelBuilder,
        *,
        rtol: float = 1e-4,
        atol: float = 1e-8,
        max_step: float = 1e-3,
        min_step: float = 1e-12,
        initial_step: float = 1e-5,
        output_rate_hz: float = 1000.0,
        stall_steps: int = 500,
        stall_min_rate: float = 1e-3,
        stall_window_s: float = 2.0,
        channels: list[str] | None = None,
    ) -> None: ...
    def select_channels(self, names: list[str]) -> None:
        """Records only these channels (in this order); before the first advance_to."""
    def all_channel_names(self) -> list[str]: ...
    def linearize(self) -> tuple[npt.NDArray[np.float64], list[str]]:
        """(A, names): ż = A·z about the current state, 12 minimal coordinates per free body
        (x, y, z, rx, ry, rz, vx, vy, vz, wx, wy, wz)."""
    def linearize_world(self) -> tuple[npt.NDArray[np.float64], list[str]]:
        """linearize() with world-axis rotations rx, ry, rz and ω′ = δω + ω₀ × φ (for
        spinning bodies)."""
    def advance_to(self, t_end: float, wall_limit_s: float | None = None) -> bool:
        """Integrates towards t_end (s): True when reached, False when wall_limit_s of wall
        time passed first. Python signal handlers run every ~20 ms meanwhile (KeyboardInterrupt
        propagates promptly). Raises SimulationError on a numerical failure or a stall
        (steps stuck at 10 × min_step for stall_steps steps, or fewer than stall_min_rate
        simulated seconds per wall second over stall_window_s)."""
    def record_final_sample(self) -> None: ...
    @property
    def time(self) -> float: ...
    def stats(self) -> dict[str, int]: ...
    def channel_names(self) -> list[str]: ...
    def sample_times(self) -> npt.NDArray[np.float64]: ...
    def samples(self) -> npt.NDArray[np.float64]: ...
    def take_samples(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """(times, samples) moved out without a copy; none are kept afterwards."""
    @property
    def work(self) -> tuple[float, float]:
        """(work done by driven bodies, energy dissipated) so far (J)."""
    @property
    def quadratures(self) -> tuple[float, float, float, float]:
        """(work done by driven bodies, energy dissipated, work of the rails' material on the
        wheelsets, −V times the wheel–rail forces along the track frame's x) so far (J): the
        quadratures the channels work.drive, work.dissipated, work.rails and
        work.rails_along_x sample."""
    @property
    def failure(self) -> str | None: ...

def fmu_io_variables(
    model_json: str,
) -> list[tuple[str, int, str, str, str, float | None]]:
    """The FMU's inputs and outputs for a model file with its "fmu" section: (name, value
    reference, causality, unit, description, start)."""

def fmu_binary() -> bytes | None:
    """The FMU binary (fmi2 shared library) built with the engine, or None without it."""

def wedge_geometry(
    alpha_deg: float, toe_deg: float, height_m: float
) -> tuple[tuple[float, float], ...]:
    """The front wedge's triangle (suspension template): apex, column-bottom and slope-bottom
    corners, column and slope normals (x, z)."""

def wedge_fit_problem(
    angle_deg: float,
    toe_deg: float,
    column_face_height_m: float,
    cg_longitudinal_m: float,
    cg_height_m: float,
    width_m: float,
    side_frame_cg_lateral_m: float,
    spring_height_m: float,
) -> str | None:
    """Why a wedge cannot fit a bogie, or None (suspension template)."""

def preload_problem(
    layout: str, preload_kn: float, kzz_kn_per_m: float, height_m: float
) -> str | None:
    """Why a wedge spring cannot take its preload in this layout, or None (suspension
    template)."""

def hertz_kalker(
    curvature_x: float, curvature_y: float, e_star: float, normal: float, poisson: float
) -> dict[str, float]:
    """Hertz patch (a, b, approach, m) and Kalker's c11, c22, c23, c33 of one contact."""
