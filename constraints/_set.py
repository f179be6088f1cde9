"""`ConstraintSet`: a scene's plausibility constraints by name, toggled and built together.

A set holds `ConstraintSpec`s (name, type, params; as scenes declare them) and which are
enabled. `build(scene, reference_qpos)` turns the enabled ones into constraint objects bound
to a shared `Workspace` at that reference configuration (where planted feet are planted,
what a lock holds): a `BoundConstraints`.
"""

from __future__ import annotations

import weakref
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np
import numpy.typing as npt

from constraints._balance import StaticBalance
from constraints._base import EqualityConstraint, InequalityConstraint, PlausibilityConstraint
from constraints._equality import MjcfEquality, carried_free_dofs, equality_bodies
from constraints._joint_limits import JointLimits
from constraints._locks import JointLock, RotationLock, TranslationLock
from constraints._non_penetration import NonPenetration
from constraints._planted import PlantedContact
from constraints._rows import Constraint, EqualityRows
from constraints._workspace import Workspace, workspace_for
from constraints.errors import ConstraintValueError, UnknownConstraintError
from scenes import CONSTRAINT_TYPES, ConstraintSpec, Scene

PARAMS: Mapping[str, tuple[str, ...]] = {
    "joint_limits": ("joints",),
    "equality": ("equalities",),
    "planted_contact": ("bodies", "surface"),
    "non_penetration": ("geoms", "obstacles", "clearance", "activation"),
    "static_balance": ("support", "margin"),
    "joint_lock": ("joints",),
    "translation_lock": ("body", "point", "axis", "normal"),
    "rotation_lock": ("body", "axes"),
}
REQUIRED: Mapping[str, tuple[str, ...]] = {
    "equality": ("equalities",),
    "planted_contact": ("bodies", "surface"),
    "non_penetration": ("geoms", "obstacles"),
    "static_balance": ("support",),
    "joint_lock": ("joints",),
    "translation_lock": ("body",),
    "rotation_lock": ("body",),
}


def validate_spec(spec: ConstraintSpec) -> None:
    if spec.type not in CONSTRAINT_TYPES:
        raise ConstraintValueError(
            f"constraint {spec.name!r}: unknown type {spec.type!r}; "
            f"known: {', '.join(CONSTRAINT_TYPES)}"
        )
    known = PARAMS[spec.type]
    for key in spec.params:
        if key not in known:
            raise ConstraintValueError(
                f"constraint {spec.name!r} ({spec.type}): unknown parameter {key!r}; "
                f"known: {', '.join(known)}"
            )
    for key in REQUIRED.get(spec.type, ()):
        if key not in spec.params:
            raise ConstraintValueError(f"constraint {spec.name!r} ({spec.type}): missing {key!r}")


class ConstraintSet:
    """Named constraint specs, each enabled or not. Order is insertion order."""

    def __init__(self, specs: Iterable[ConstraintSpec] = (), disabled: Iterable[str] = ()) -> None:
        self._specs: dict[str, ConstraintSpec] = {}
        self._enabled: dict[str, bool] = {}
        for spec in specs:
            self.add(spec)
        for name in disabled:
            self.disable(name)

    @classmethod
    def from_scene(cls, scene: Scene) -> ConstraintSet:
        """The scene's declared `default_constraints`, enabled as declared (`enabled`)."""
        specs = scene.definition.default_constraints
        return cls(specs, disabled=[spec.name for spec in specs if not spec.enabled])

    def copy(self) -> ConstraintSet:
        out = ConstraintSet(self._specs.values())
        out._enabled = dict(self._enabled)
        return out

    # -- names ----------------------------------------------------------------------------
    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self._specs)

    @property
    def enabled(self) -> tuple[str, ...]:
        return tuple(n for n, on in self._enabled.items() if on)

    def __contains__(self, name: object) -> bool:
        return name in self._specs

    def __len__(self) -> int:
        return len(self._specs)

    def __iter__(self) -> Iterator[ConstraintSpec]:
        return iter(self._specs.values())

    def spec(self, name: str) -> ConstraintSpec:
        self._check(name)
        return self._specs[name]

    def _check(self, name: str) -> None:
        if name not in self._specs:
            known = ", ".join(self._specs) or "none"
            raise UnknownConstraintError(f"unknown constraint {name!r}; known: {known}")

    # -- editing --------------------------------------------------------------------------
    def add(
        self,
        spec: ConstraintSpec | str,
        type: str | None = None,
        enabled: bool = True,
        **params: Any,
    ) -> ConstraintSet:
        """Add a spec (or `add(name, type, **params)`); a name already present is an error."""
        if not isinstance(spec, ConstraintSpec):
            if type is None:
                raise ConstraintValueError(f"constraint {spec!r}: give its type")
            spec = ConstraintSpec(spec, type, dict(params))
        validate_spec(spec)
        if spec.name in self._specs:
            raise ConstraintValueError(f"constraint {spec.name!r} already in the set")
        self._specs[spec.name] = spec
        self._enabled[spec.name] = enabled
        return self

    def remove(self, name: str) -> ConstraintSet:
        self._check(name)
        del self._specs[name], self._enabled[name]
        return self

    def enable(self, name: str) -> ConstraintSet:
        self._check(name)
        self._enabled[name] = True
        return self

    def disable(self, name: str) -> ConstraintSet:
        self._check(name)
        self._enabled[name] = False
        return self

    def toggle(self, name: str) -> bool:
        """Flip a constraint on or off; returns whether it is now enabled."""
        self._check(name)
        self._enabled[name] = not self._enabled[name]
        return self._enabled[name]

    def is_enabled(self, name: str) -> bool:
        self._check(name)
        return self._enabled[name]

    # -- building -------------------------------------------------------------------------
    def build(self, scene: Scene, reference_qpos: npt.ArrayLike | None = None) -> BoundConstraints:
        """Bind the enabled constraints at `reference_qpos` (default: the scene's pose)."""
        return build_constraints(
            scene, [self._specs[n] for n in self.enabled], reference_qpos, self
        )

    def __repr__(self) -> str:
        items = ", ".join(f"{n}{'' if on else ' (off)'}" for n, on in self._enabled.items())
        return f"ConstraintSet({items})"


@dataclass(frozen=True)
class BoundConstraints:
    """Constraint objects sharing one workspace, bound at `reference` (nq,)."""

    workspace: Workspace
    constraints: tuple[PlausibilityConstraint, ...]
    reference: np.ndarray
    carried_dofs: tuple[int, ...]  # free dofs the enabled MJCF equalities tie to the character

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.constraints)

    def __getitem__(self, name: str) -> PlausibilityConstraint:
        for c in self.constraints:
            if c.name == name:
                return c
        raise UnknownConstraintError(f"unknown constraint {name!r}; known: {', '.join(self.names)}")

    @property
    def equalities(self) -> tuple[EqualityConstraint, ...]:
        return tuple(c for c in self.constraints if isinstance(c, EqualityConstraint))

    @property
    def inequalities(self) -> tuple[InequalityConstraint, ...]:
        return tuple(c for c in self.constraints if isinstance(c, InequalityConstraint))

    def update(self, qpos: npt.ArrayLike) -> None:
        self.workspace.update(qpos)

    def equality_rows(self) -> EqualityRows:
        """All equality rows stacked (at the workspace's current pose)."""
        rows = [c.compute_equality(self.workspace) for c in self.equalities]
        nv = self.workspace.nv
        if not rows:
            return EqualityRows(np.zeros(0), np.zeros((0, nv)))
        return EqualityRows(
            np.concatenate([r.residual for r in rows]), np.concatenate([r.jacobian for r in rows])
        )

    def inequality_rows(self) -> Constraint:
        rows = [c.compute_qp_inequalities(self.workspace) for c in self.inequalities]
        nv = self.workspace.nv
        if not rows:
            return Constraint(np.zeros((0, nv)), np.zeros(0))
        return Constraint(np.concatenate([r.G for r in rows]), np.concatenate([r.h for r in rows]))

    def violations(self) -> dict[str, float]:
        """Per constraint name, its violation [m or rad] at the workspace's current pose."""
        return {c.name: c.compute_violation(self.workspace) for c in self.constraints}

    def feasible(self) -> bool:
        return all(c.satisfied(self.workspace) for c in self.constraints)


@dataclass(frozen=True)
class _Build:
    model: mujoco.MjModel
    ws: Workspace
    reference: np.ndarray
    character_root: int
    specs: ConstraintSet | None
    carried_bodies: tuple[int, ...]


def _planted_for_support(ctx: _Build, spec: ConstraintSpec) -> PlantedContact:
    support = spec.params["support"]
    if ctx.specs is None or support not in ctx.specs:
        raise ConstraintValueError(
            f"constraint {spec.name!r}: support {support!r} is not a constraint of the set"
        )
    planted = ctx.specs.spec(support)
    if planted.type != "planted_contact":
        raise ConstraintValueError(
            f"constraint {spec.name!r}: support {support!r} is a {planted.type}, "
            "not a planted_contact"
        )
    return PlantedContact(ctx.model, ctx.ws.data, support, **planted.params)


_BUILDERS: Mapping[str, Callable[[_Build, ConstraintSpec], PlausibilityConstraint]] = {
    "joint_limits": lambda c, s: JointLimits(c.model, s.name, s.params.get("joints")),
    "equality": lambda c, s: MjcfEquality(c.model, s.name, s.params["equalities"]),
    "planted_contact": lambda c, s: PlantedContact(c.model, c.ws.data, s.name, **s.params),
    "non_penetration": lambda c, s: NonPenetration(c.model, s.name, **s.params),
    "static_balance": lambda c, s: StaticBalance(
        c.model,
        s.name,
        _planted_for_support(c, s).support_points(),
        c.character_root,
        c.carried_bodies,
        float(s.params.get("margin", 0.02)),
    ),
    "joint_lock": lambda c, s: JointLock(c.model, c.reference, s.name, s.params["joints"]),
    "translation_lock": lambda c, s: TranslationLock(c.model, c.ws.data, s.name, **s.params),
    "rotation_lock": lambda c, s: RotationLock(c.model, c.ws.data, s.name, **s.params),
}


# Constraints that do not depend on the reference pose, and what the carried bodies are,
# are built once per model and shared (they are immutable): binding a set at a new pose
# then only builds the pose-dependent ones.
_SHARED_TYPES = frozenset({"joint_limits", "equality"})
_SHARED: weakref.WeakKeyDictionary[mujoco.MjModel, dict[Any, Any]]
_SHARED = weakref.WeakKeyDictionary()


def _shared_key(spec: ConstraintSpec) -> tuple[Any, ...]:
    params = tuple(
        (k, tuple(v) if isinstance(v, list | tuple) else v) for k, v in sorted(spec.params.items())
    )
    return (spec.type, spec.name, params)


def _carried(
    model: mujoco.MjModel, held: list[int], character_root: int, cache: dict[Any, Any]
) -> tuple[list[int], list[int]]:
    key = ("carried", tuple(held), character_root)
    out = cache.get(key)
    if out is None:
        carried = carried_free_dofs(model, held, character_root)
        carried_bodies = sorted(
            {b for eq in held for b in equality_bodies(model, eq) if b > 0}
            - {int(b) for b in np.flatnonzero(model.body_rootid == character_root)}
        )
        out = cache[key] = (carried, carried_bodies)
    return out


def build_constraints(
    scene: Scene,
    specs: Iterable[ConstraintSpec],
    reference_qpos: npt.ArrayLike | None = None,
    context: ConstraintSet | None = None,
) -> BoundConstraints:
    """Constraint objects for `specs`, bound at `reference_qpos` (nq,) (default: scene pose)."""
    model = scene.model
    specs = list(specs)
    for spec in specs:
        validate_spec(spec)
    reference = scene.qpos if reference_qpos is None else np.array(reference_qpos, dtype=float)
    if reference.shape != (model.nq,) or not np.all(np.isfinite(reference)):
        raise ConstraintValueError(
            f"reference qpos: expected finite ({model.nq},), got {reference.shape}"
        )
    ws = workspace_for(model)
    ws.update(reference)
    # What the character carries: free bodies tied to it by the *enabled* MJCF equalities.
    held = sorted(
        {
            int(model.equality(n).id)
            for spec in specs
            if spec.type == "equality"
            for n in spec.params["equalities"]
            if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_EQUALITY, n) >= 0
        }
    )
    shared = _SHARED.setdefault(model, {})
    carried, carried_bodies = _carried(model, held, scene.character_root, shared)
    ctx = _Build(model, ws, reference, scene.character_root, context, tuple(carried_bodies))
    built = []
    names: set[str] = set()
    for spec in specs:
        if spec.name in names:
            raise ConstraintValueError(f"constraint {spec.name!r} given twice")
        names.add(spec.name)
        key = _shared_key(spec) if spec.type in _SHARED_TYPES else None
        if key is not None and key in shared:
            built.append(shared[key])
            continue
        try:
            built.append(_BUILDERS[spec.type](ctx, spec))
            if key is not None:
                shared[key] = built[-1]
        except TypeError as exc:  # malformed params caught by the constructors' signatures
            raise ConstraintValueError(f"constraint {spec.name!r} ({spec.type}): {exc}") from exc
    return BoundConstraints(ws, tuple(built), reference, tuple(carried))
