"""The fields a config's ``fields:`` section names: built-in ones, declared once, and user fields.

Each built-in field has one :class:`FieldEntry`: its key under ``fields:``, its pydantic spec (the
keys, their defaults, units and meanings, written once: the field class's constructor takes its
defaults from the spec, ``docs/config.md`` is generated from it) and its builder, a function of its
field module ``from_spec(spec, ctx) -> list[Field]`` that makes the field from the validated spec
and a :class:`~pmp_pin.scenario.BuildContext` (the robot, the config, the support, the feet...).
:data:`FieldsSpec`, the ``fields:`` section, is assembled from :data:`BUILTIN`, and
:func:`pmp_pin.scenario.build_scenario` calls the builders in :attr:`FieldEntry.rank` order (the
composer's order, which fixes the floating-point sum of the torques).

Any other key under ``fields:`` is a user field when it gives ``type: "module:Class"``: the class
must be a :class:`pmp_pin.Field`, it is constructed as ``Class(robot, **params)`` (``params``: the
entry's other keys) and its ``name`` is the key. Without ``type`` an unknown key is an error, with
close names suggested.

Adding a built-in field: its module (the class, and ``from_spec``), and its spec and entry here.

This module imports no engine code (only pydantic), so the config schema stays light.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from pydantic import ConfigDict, Field, create_model, field_validator, model_validator

from ..errors import suggestion
from ..schema_types import AtKey, Lookahead, PositiveFloat, Spec, option


class FocalSpec(Spec):
    """``fields.focal``: the focal attractor of the end-effector (of each effector)."""

    stiffness: PositiveFloat = option(
        2000.0,
        "`K_e` of the focal attractor `F_e = K_e (p_mt - p_e)` (not in the paper; lag well under "
        "1 mm).",
        unit="N/m",
    )
    max_force: PositiveFloat | None = option(
        100.0,
        "Saturation of the pull (only an unreachable target meets it); `null`: a linear spring.",
        unit="N",
    )


class ComSpec(Spec):
    """``fields.com``: the balance walls of the CoM (with a ``support:``)."""

    gain: PositiveFloat = option(400.0, "`K_com` of the balance wall (paper).", unit="N")
    sharpness: PositiveFloat = option(
        50.0, "`k` of the balance wall: its length is the support's width / k (paper).", unit="-"
    )
    lookahead: Lookahead = option(
        None,
        "`T`: the balance walls act on the CoM extrapolated at its velocity, `c + T ċ`; `auto` is "
        "`sqrt(h / g)` (the capture point, `h` the start CoM height above the feet or the world "
        "origin); unset: `auto` for a floating base held by `support.feet`, `0` (the paper's "
        'wall, on the CoM) otherwise. See docs/method.md, "Walls that look ahead".',
        unit="s",
        kind="number >= 0, `auto` or unset",
        shown="unset",
    )


class RomSpec(Spec):
    """``fields.rom``: the range-of-motion walls of the joints."""

    enabled: bool = option(True, "The range-of-motion walls at every limited actuated joint.")
    gain: PositiveFloat = option(
        300.0, "`K_rom` of the joint-limit walls (paper).", unit="N m (N for prismatic joints)"
    )
    sharpness: PositiveFloat = option(
        50.0,
        "`k` of the joint-limit walls: their length is the joint's range / k (paper).",
        unit="-",
    )
    lookahead: Lookahead = option(
        None,
        "`T` of the joint-limit walls, which then act on `q + T q̇`; `auto` and unset as for "
        "`com.lookahead`.",
        unit="s",
        kind="number >= 0, `auto` or unset",
        shown="unset",
    )


class FeetSpec(Spec):
    """``fields.feet``: the foot anchors (a floating base with ``support.feet``)."""

    stiffness: PositiveFloat = option(
        3.0e5,
        "Translational stiffness of the foot anchors (floating base with `support.feet`).",
        unit="N/m",
    )
    rotational_stiffness: PositiveFloat = option(
        3.0e4, "Rotational stiffness of the foot anchors.", unit="N m/rad"
    )


class SelfCollisionSpec(Spec):
    """``fields.self_collision``: repulsion between the robot's own links (off unless given)."""

    distance: PositiveFloat = option(
        0.05,
        "Activation distance: a pair repels below it (below half its distance in the start "
        "posture for a pair that starts closer).",
        unit="m",
    )
    gain: PositiveFloat = option(
        400.0,
        "Force at contact `G`; the barrier is `G (1 - d/distance)^3`. Keep it above "
        "`focal.max_force`, or the target can pull the robot into contact (a note says so).",
        unit="N",
    )
    enabled: bool = option(
        True,
        "`false`: no force, the distance is only measured (`self_collision_min_distance_m`): the "
        "same reach without the field.",
    )


class ObstacleFieldSpec(Spec):
    """``fields.obstacles``: repulsion from the ``obstacles:`` (on when there are obstacles)."""

    distance: PositiveFloat = option(
        0.05,
        "Activation distance of the obstacle field (on when `obstacles:` lists any), as for "
        "`self_collision`.",
        unit="m",
    )
    gain: PositiveFloat = option(400.0, "Force at contact of the obstacle field.", unit="N")


@dataclass(frozen=True)
class FieldEntry:
    """One built-in field of ``fields:``.

    Attributes:
        key: Its key under ``fields:``.
        spec: Its section's model.
        builder: ``"module:function"`` making its fields, ``function(spec, ctx) -> list[Field]``
            (imported when a scenario is built, so the schema loads no engine code).
        rank: Its place among the built-in fields in the composer (the sum's order).
        optional: The section is off unless given (its default is null, as ``self_collision``).
        meaning: What the section is, for ``docs/config.md`` (only for an optional section).
    """

    key: str
    spec: type[Spec]
    builder: str
    rank: int
    optional: bool = False
    meaning: str = ""

    def build(self, spec: Any, ctx: Any) -> list:
        """The fields of this entry for the validated ``spec`` (see :attr:`builder`)."""
        module, name = self.builder.split(":")
        return getattr(importlib.import_module(module), name)(spec, ctx)


BUILTIN: dict[str, FieldEntry] = {
    e.key: e
    for e in (
        FieldEntry("focal", FocalSpec, "pmp_pin.fields.focal:from_spec", rank=0),
        FieldEntry("com", ComSpec, "pmp_pin.fields.com:from_spec", rank=2),
        FieldEntry("rom", RomSpec, "pmp_pin.fields.rom:from_spec", rank=1),
        FieldEntry("feet", FeetSpec, "pmp_pin.fields.feet:from_spec", rank=3),
        FieldEntry(
            "self_collision",
            SelfCollisionSpec,
            "pmp_pin.fields.self_collision:from_spec",
            rank=4,
            optional=True,
            meaning=(
                "The self-collision field: `{}` turns it on with the defaults below. Pairs: every "
                "two collision geometries of the robot (meshes as their convex hulls) on "
                "different bodies, minus parent/child links and the SRDF's disabled pairs. Needs "
                "a model with collision geometry. See docs/collision.md."
            ),
        ),
        FieldEntry("obstacles", ObstacleFieldSpec, "pmp_pin.fields.obstacles:from_spec", rank=5),
    )
}
"""The built-in fields, by key, in the order of the ``fields:`` section."""


def build_order() -> list[FieldEntry]:
    """The built-in entries in the composer's order (the user fields come after them)."""
    return sorted(BUILTIN.values(), key=lambda e: e.rank)


def default(spec: type[Spec], name: str) -> Any:
    """The default of key ``name`` of a spec (what a field's constructor defaults to)."""
    return spec.model_fields[name].default


class UserFieldSpec(Spec):
    """``fields.<name>`` with a ``type``: a :class:`pmp_pin.Field` subclass of the user's."""

    model_config = ConfigDict(extra="allow", frozen=True)
    type: str = option(
        ...,
        "`module:Class`: the field class, importable from Python's path; it is built as "
        "`Class(robot, **params)` with the entry's other keys as `params`, named by its key.",
    )

    @field_validator("type")
    @classmethod
    def _importable(cls, value: str) -> str:
        field_class(value)
        return value

    @property
    def params(self) -> dict[str, Any]:
        """The keyword arguments of the class (the entry's keys but ``type``)."""
        return dict(self.model_extra or {})


def field_class(path: str) -> type:
    """The class ``module:Class`` names, checked to be a :class:`pmp_pin.Field`.

    Raises:
        ValueError: naming what is wrong (the message of ``fields.<name>.type``).
    """
    module_name, sep, name = path.partition(":")
    if not sep or not module_name or not name:
        raise ValueError(f"must be 'module:Class' (a Field subclass), got {path!r}")
    try:
        module = importlib.import_module(module_name)
    except Exception as exc:  # any failure of the user's import is the config's
        raise ValueError(
            f"cannot import module {module_name!r} of {path!r}: {type(exc).__name__}: {exc}"
        ) from None
    found = getattr(module, name, None)
    if found is None:
        names = [n for n in vars(module) if not n.startswith("_")]
        raise ValueError(
            f"module {module_name!r} has no {name!r}{suggestion(name, names)}"
        ) from None
    from .base import Field as PmpField

    if not (isinstance(found, type) and issubclass(found, PmpField)):
        raise ValueError(f"{path!r} is not a pmp_pin.Field subclass (it is {found!r})")
    return found


class _FieldsBase(Spec):
    """``fields:`` the gains of each field (the paper's defaults where it has them)."""

    model_config = ConfigDict(extra="allow", frozen=True, allow_inf_nan=False)
    __pydantic_extra__: dict[str, UserFieldSpec] = Field(init=False)

    @model_validator(mode="before")
    @classmethod
    def _user_fields(cls, data: Any) -> Any:
        if isinstance(data, dict):
            known = list(cls.model_fields)
            for name, value in data.items():
                if name in known or (isinstance(value, dict) and "type" in value):
                    continue
                hint = suggestion(str(name), known)
                listing = "" if hint else f"; known keys: {', '.join(known)}"
                raise AtKey(
                    str(name),
                    f"unknown key {name!r}{hint}{listing} (a field of your own needs "
                    "'type: module:Class')",
                )
        return data

    def user_fields(self) -> dict[str, UserFieldSpec]:
        """The user fields, by name, in the file's order."""
        return dict(self.model_extra or {})

    if TYPE_CHECKING:

        def __getattr__(self, name: str) -> Any: ...


def _assemble() -> type[_FieldsBase]:
    sections: dict[str, Any] = {}
    for e in BUILTIN.values():
        if e.optional:
            sections[e.key] = (e.spec | None, option(None, e.meaning))
        else:
            sections[e.key] = (e.spec, e.spec())
    return create_model("FieldsSpec", __base__=_FieldsBase, __module__=__name__, **sections)


if TYPE_CHECKING:
    FieldsSpec = _FieldsBase
else:
    FieldsSpec = _assemble()
"""``fields:``, assembled from :data:`BUILTIN` (and the user fields of :class:`UserFieldSpec`)."""
