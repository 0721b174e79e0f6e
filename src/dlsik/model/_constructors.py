"""The constructors of :class:`dlsik.Robot` from DH tables and robot description files.

Every constructor takes the keywords of :class:`dlsik.Robot`, among them ``wrist_offset=``: the
wrist centre (3,) [m] in the tip frame (``robot.jacobian(q, point="wrist")``). Default
``"auto"``: found from the geometry, the point where the axes of the last three revolute joints
meet (:func:`dlsik.model.wrist.spherical_wrist_offset`; None when they do not meet); ``None``:
no wrist centre; a (3,) value declares it. A tree (several tips) has none.

A mixin, so that ``robot.py`` keeps the model and its kinematics; each constructor imports its
loader lazily (``import dlsik`` stays light; xacro, MuJoCo and robot_descriptions are
optional).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Literal

from dlsik._typing import ArrayLike
from dlsik.validation import check_pose

__all__ = ["RobotConstructors"]


class RobotConstructors:
    """``Robot.from_dh``, ``from_urdf``, ``from_urdf_string``, ``from_xacro``, ``from_mjcf``,
    ``from_description``."""

    __slots__ = ()

    @classmethod
    def from_dh(
        cls,
        rows: Sequence[Sequence[float]] | ArrayLike,
        convention: Literal["standard", "modified"] = "standard",
        *,
        joint_types: Sequence[str] | None = None,
        lower: ArrayLike | None = None,
        upper: ArrayLike | None = None,
        velocity_limits: ArrayLike | None = None,
        joint_names: Sequence[str] | None = None,
        **kwargs: Any,
    ) -> Any:
        """Build a robot from Denavit-Hartenberg rows ``(a, alpha, d, offset)`` [m, rad].

        ``"standard"``: T_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i); ``"modified"`` (Craig):
        T_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i), the row holding a_{i-1} and
        alpha_{i-1}. For a revolute joint theta_i = q_i + offset_i; for a prismatic one
        d_i = q_i + d and theta_i = offset_i (fixed). Other keywords go to
        :class:`Robot` (``base``, ``tool``, ``name``, ``wrist_offset`` (default: found from
        the geometry, see this module), ...).
        """
        from dlsik.model.dh import joints_from_dh

        joints, tool = joints_from_dh(
            rows, convention, joint_types=joint_types, lower=lower, upper=upper,
            velocity_limits=velocity_limits, joint_names=joint_names,
        )
        user_tool = kwargs.pop("tool", None)
        if user_tool is not None:
            tool = tool @ check_pose(user_tool, "tool")
        return cls(joints, tool=tool, **kwargs)

    @classmethod
    def from_urdf(cls, path: str | Path, tip: str | Sequence[str], base: str | None = None, **kwargs: Any) -> Any:
        """Build the chain from link ``base`` (default: the URDF root) to link ``tip``.

        Several tips (a tuple of link names) give the tree of the paths from ``base`` to each
        (a :class:`dlsik.model.TreeRobot`; joint order and rules: docs/trees.md); a 1-tuple
        is the chain to its one tip.

        A path ending in ``.xacro`` is expanded first, untrusted unless ``trusted=True``, with
        ``mappings=`` and ``packages=`` (see :meth:`from_xacro`). Fixed joints are
        folded into the transforms; branches off the chain (grippers, fingers, mimic joints)
        are ignored; the chain's links become :attr:`frame_names`. Raises
        :class:`dlsik.UrdfError` for a missing or malformed file, URDF text given as a path,
        a file that is not a tree, an unknown link (listing the links), a tip not below the
        base, a value out of range, or a floating, planar or mimic joint inside the chain
        (the rules: :mod:`dlsik.model.urdf`).

        Collision (``robot.collision``, ``robot.distances``; docs/collision.md): ``srdf=PATH``
        leaves its ``<disable_collisions>`` pairs out of self-collision (an unknown link
        raises); ``packages={name: folder}`` locates ``package://name/...`` meshes.

        ``wrist_offset=``: the wrist centre (3,) [m] in the tip frame; default ``"auto"``, found
        where the axes of the chain's last three revolute joints meet (None when they do not:
        e.g. the UR5), so ``robot.jacobian(q, point="wrist")`` works on a KUKA or ABB URDF;
        ``None``: no wrist centre. Other keywords go to :class:`Robot` (``name``, ``tool``, ...).
        """
        from dlsik.model import loaders

        return loaders.from_urdf(cls, path, tip, base, kwargs)

    @classmethod
    def from_urdf_string(cls, xml: str | bytes, tip: str | Sequence[str], base: str | None = None, **kwargs: Any) -> Any:
        """:meth:`from_urdf` for URDF text, e.g. the ROS ``robot_description`` parameter."""
        from dlsik.model import loaders

        return loaders.from_urdf_string(cls, xml, tip, base, kwargs)

    @classmethod
    def from_xacro(cls, path: str | Path, tip: str | Sequence[str], base: str | None = None, *,
                   mappings: Mapping[str, str] | None = None, **kwargs: Any) -> Any:
        """:meth:`from_urdf` for a ``.xacro`` file, expanded by the ``xacro`` package.

        ``mappings``: xacro arguments (``name:=value``); ``packages``: ROS package name ->
        folder, for ``$(find pkg)`` (which else resolves through the ROS package index, or a
        package found above the file). A xacro file is code: with ``trusted=False`` (the
        default) its ``${...}`` may hold only plain arithmetic, comparisons and conditions on
        numbers, strings and its properties, ``$(env)``/``$(optenv)``/``$(cwd)`` are refused
        and files are read only in its own folder and its packages (anything else raises
        :class:`dlsik.errors.UnsafeXacroError`); ``trusted=True`` runs full xacro. The rules:
        :mod:`dlsik.model.xacro`. ``wrist_offset=`` and the other keywords as :meth:`from_urdf`.
        """
        from dlsik.model import xacro

        return xacro.from_xacro(cls, path, tip, base, mappings, kwargs)

    @classmethod
    def from_mjcf(cls, path: str | Path, tip: str | Sequence[str], base: str | None = None, **kwargs: Any) -> Any:
        """The chain from body ``base`` (default: the world body) to body ``tip`` of an MJCF
        file, compiled by MuJoCo (optional extra ``dlsik[mjcf]``); see :mod:`dlsik.model.mjcf`.
        ``wrist_offset=`` and the other keywords as :meth:`from_urdf`."""
        from dlsik.model import mjcf

        return mjcf.from_mjcf(cls, path, tip, base, kwargs)

    @classmethod
    def from_description(cls, name: str, tip: str | Sequence[str], base: str | None = None, **kwargs: Any) -> Any:
        """A URDF of the ``robot_descriptions`` package by module name (``"ur5_description"``);
        optional extra ``dlsik[descriptions]``; see :mod:`dlsik.model.descriptions`.
        ``wrist_offset=`` and the other keywords as :meth:`from_urdf`."""
        from dlsik.model import descriptions

        return descriptions.from_description(cls, name, tip, base, kwargs)
