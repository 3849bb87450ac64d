"""What is simulated: bodies, contacts, effects and solver options as frozen dataclasses.

A scene says *what* is simulated; `fem_impact.simulation` decides *how*. Scenes are read
from TOML (built-in names or files) by `load_scene`, which validates every field.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional, Union

EFFECTS = ("rotation_dependent_inertia", "quadratic_velocity",
           "deformation_dependent_inertia", "gravity", "modal_damping")


@dataclass(frozen=True)
class ModeSpec:
    """`bodies.NAME.modes`: which elastic modes describe the body's deformation."""
    family: str
    count: int
    source: str = "analytic"          # "analytic" | "fe"
    damping_ratio: float = 0.0        # modal damping ζ, dimensionless
    element: Optional[str] = None     # FE only: "P1", "P2", "hermite", ...
    elements: Optional[int] = None    # FE only: uniform mesh with this many elements ([nx, ny] in plane stress)
    mesh: Optional[str] = None        # FE only: a mesh file (under meshes/ or a path; 2D in plane stress)
    mass: Optional[str] = None        # FE only: "consistent" (default) | "blended"
    symmetric: bool = False           # plane stress: only the modes symmetric about the mid-line


@dataclass(frozen=True)
class RigidBody:
    """A rigid body; its reference point is its centre of mass (m, kg, rad, s)."""
    name: str
    mass: float
    moment_of_inertia: float          # about the centre of mass, kg·m²; 0 for a point
    position: tuple                   # centre of mass at t=0, m
    angle: float
    velocity: tuple                   # m/s
    angular_velocity: float           # rad/s
    held: tuple                       # held reference coordinates among "x","y","theta"
    youngs_modulus: Optional[float] = None
    poisson_ratio: float = 0.3


@dataclass(frozen=True)
class FlexibleBody:
    """A uniform slender body; its frame origin is the material end x = 0.

    `velocity` is that of the frame origin and `angular_velocity` the rigid rotation at
    t = 0 (the body starts undeformed and at rest relative to its frame).
    """
    name: str
    length: float                     # m
    area: float                       # m²
    density: float                    # kg/m³
    youngs_modulus: float             # Pa
    second_moment_of_area: Optional[float]   # m⁴, bending only
    modes: ModeSpec
    axial_modes: Optional[ModeSpec]   # extra axial set on a beam (optional)
    position: tuple                   # frame origin at t=0, m
    angle: float                      # frame angle at t=0, rad
    velocity: tuple
    angular_velocity: float
    held: tuple
    moment_of_inertia: Optional[float] = None   # override of ρA L³/3 about x=0, kg·m²
    poisson_ratio: float = 0.3
    # fem_impact.scene.theories: "bar" | "euler-bernoulli" | "timoshenko" | "plane-stress" (docs/plane-stress.md)
    theory: str = "euler-bernoulli"
    shear_modulus: Optional[float] = None        # G, Pa; default E/(2(1 + ν))
    shear_coefficient: Optional[float] = None    # κ; default from the section (Cowper)
    section: str = "rectangle"                   # "rectangle" | "circle", for the default κ
    height: Optional[float] = None    # plane stress: in-plane depth h (m); thickness = area / h
    contact_width: Optional[float] = None   # plane stress: face patch a contact spreads over (m); None: h

    @property
    def radius_of_gyration(self) -> Optional[float]:
        """r = √(I/A) (m), for beams."""
        if self.second_moment_of_area is None:
            return None
        return (self.second_moment_of_area / self.area) ** 0.5

    @property
    def shear_ratio(self) -> float:
        """E/(κG) (dimensionless) of the Timoshenko beam, with the defaults above."""
        from fem_impact.modal.timoshenko import shear_coefficient
        g = self.shear_modulus or self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))
        kappa = self.shear_coefficient or shear_coefficient(self.section, self.poisson_ratio)
        return self.youngs_modulus / (kappa * g)

    @property
    def mass_per_length(self) -> float:
        return self.density * self.area

    @property
    def mass(self) -> float:
        return self.density * self.area * self.length

    @property
    def mode_specs(self) -> tuple:
        return (self.modes,) + ((self.axial_modes,) if self.axial_modes else ())


Body = Union[RigidBody, FlexibleBody]


@dataclass(frozen=True)
class Contact:
    """A point of body A meets a point (or flat) of body B along normal n (A → B)."""
    name: str
    bodies: tuple                     # (A, B); "ground" for a fixed stop
    normal: tuple                     # unit vector from A into B, global at t=0
    stiffness: float                  # K_h, N/m^1.5
    position: Optional[float]         # material coordinate on the flexible body, m ((x, y) of a plane-stress boundary point)
    surface: str = "point"            # "point": n fixed in space; "flat": n turns with B
    ground_point: Optional[tuple] = None
    # Contact law (fem_impact.contact.laws): "hertz" | "hunt-crossley" | "lankarani-nikravesh" | "thornton"
    law: str = "hertz"
    damping: Optional[float] = None          # viscous laws: D in F = K γ^1.5 (1 + D γ̇), s/m
    restitution: Optional[float] = None      # viscous laws: target e that sets D at impact
    yield_pressure: Optional[float] = None   # thornton: limiting contact pressure p_y, Pa
    radius: Optional[float] = None           # relative radius R when given, m
    effective_modulus: Optional[float] = None   # E* from both sides when radius given, Pa


MODAL_METHOD = "modal-collocation"
SCIPY_METHODS = ("DOP853", "RK45", "Radau", "BDF", "LSODA")
DEFAULT_RTOL = {MODAL_METHOD: 1e-6}       # SciPy's methods: 1e-9


@dataclass(frozen=True)
class SolverSpec:
    """How a scene is integrated. The default method propagates the modes exactly
    (`fem_impact.solvers.kernel`); SciPy's methods stay, by name, as its reference."""
    method: str = MODAL_METHOD
    rtol: float = 1e-6                    # local tolerance (the method's default if not given)
    time_limit: Optional[float] = None    # s; default from the contact time scale
    max_step: Optional[float] = None      # s, SciPy's methods only
    jit: object = "auto"                  # modal kernel: numba-compiled (True), interpreted (False)
    max_steps: int = 50_000               # refuse (up front, from an estimate) or stop beyond this


@dataclass(frozen=True)
class Scene:
    name: str
    description: str
    bodies: dict
    contacts: dict
    gravity: tuple = (0.0, 0.0)
    effects: dict = field(default_factory=lambda: {k: "auto" for k in EFFECTS})
    solver: SolverSpec = SolverSpec()
    source: str = ""
