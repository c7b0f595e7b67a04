"""``pmp.Scene``: a gesture composed in Python.

A scene is a scenario (the format of ``scenarios/README.md``) built by method calls instead of
TOML: the same keys, the same checks and the same messages (a key path such as
``tasks[1].frame``), and :meth:`Scene.to_toml` writes the file that runs the same gesture with
``pmp run``. Angles follow the file format (degrees, in keys ending in ``_deg``) except where a
method says radians (``q0``, ``goal_posture``, ``rest``). Fields defined in Python
(:meth:`Scene.field`) are the one thing a file cannot hold.
"""

from __future__ import annotations

import functools
import json
import math
import os
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

from . import _pmp

ArrayLike = Any
Robotish = Union[str, "os.PathLike[str]", "_pmp.Robot"]


def _plain(value: Any) -> Any:
    """numpy arrays and scalars as JSON values; None entries dropped from dicts."""
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items() if v is not None}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    return value


def _degrees(values: Optional[ArrayLike]) -> Optional[List[float]]:
    if values is None:
        return None
    return [math.degrees(float(v)) for v in _plain(values)]


def _renamed_model(new: str, what: str) -> Callable[[Callable[..., str]], Callable[..., str]]:
    """Refuses the keyword ``model=`` of older releases with a ``TypeError`` that names its
    replacement ``new=`` (the file format's ``model`` key split the same way)."""

    def wrap(method: Callable[..., str]) -> Callable[..., str]:
        @functools.wraps(method)
        def call(self: "Scene", *args: Any, **keys: Any) -> str:
            if "model" in keys:
                raise TypeError(f"Scene.{method.__name__}(): `model=` is renamed: use `{new}=` ({what})")
            return method(self, *args, **keys)

        return call

    return wrap


class Scene:
    """A gesture to compose: bodies, gates, tasks, obstacles, changes of goal and Python fields.

    >>> scene = pmp.Scene("reach forward")
    >>> scene.body("arm", pmp.Robot.paper_arm())
    >>> scene.gate("reach", 1.0)
    >>> scene.position("arm", "hand_tip", "reach", goal_offset=[0.1, 0.0, 0.0])
    >>> scene.range_of_motion("arm", "reach")
    >>> report, record = scene.run()
    """

    def __init__(
        self,
        description: str = "",
        *,
        duration: Optional[float] = None,
        record_interval: Optional[float] = None,
        tolerance: Optional[float] = None,
        euler_dt: Optional[float] = None,
        position_tolerance: Optional[float] = None,
        pose_tolerance_deg: Optional[float] = None,
        measure_clearance: bool = False,
    ) -> None:
        """``duration``: when to stop (s; default the last deadline). ``record_interval``:
        seconds between records (default 0.005). ``tolerance``: the adaptive integrator's;
        ``euler_dt``: the paper's Euler scheme with this step instead. ``position_tolerance``
        (m) and ``pose_tolerance_deg``: when the report calls a task reached."""
        self._top: Dict[str, Any] = {
            "description": description,
            "duration": duration,
            "record_interval": record_interval,
            "measure_clearance": measure_clearance or None,
        }
        if euler_dt is not None and tolerance is not None:
            raise _pmp.InputError("give tolerance (adaptive integrator) or euler_dt, not both")
        if euler_dt is not None:
            self._top["integrator"] = {"kind": "euler", "dt": euler_dt}
        elif tolerance is not None:
            self._top["integrator"] = {"kind": "adaptive", "tolerance": tolerance}
        if position_tolerance is not None or pose_tolerance_deg is not None:
            self._top["tolerances"] = {"position": position_tolerance, "pose_deg": pose_tolerance_deg}
        self._bodies: List[Dict[str, Any]] = []
        self._gates: List[Dict[str, Any]] = []
        self._tasks: List[Dict[str, Any]] = []
        self._obstacles: List[Dict[str, Any]] = []
        self._tools: List[Dict[str, Any]] = []
        self._events: List[Dict[str, Any]] = []
        self._fields: List[Tuple[Any, ...]] = []

    # Bodies and gates.

    def body(
        self,
        name: str,
        robot: Robotish,
        *,
        tip: Optional[str] = None,
        tips: Optional[Sequence[str]] = None,
        base: Optional[str] = None,
        q0: Optional[ArrayLike] = None,
        translation: Optional[ArrayLike] = None,
        compliance: Optional[ArrayLike] = None,
        limits: Optional[Dict[str, Any]] = None,
    ) -> str:
        """A body: a robot (a :class:`Robot`, a URDF path or ``builtin:paper-arm``) cut from
        ``base`` to ``tip`` (or ``tips``, for a tree), at ``q0`` (rad; default mid-range),
        placed at ``translation`` (m), with a diagonal ``compliance`` and the rate ``limits``
        of ``[bodies.limits]`` (``{"urdf": False, "velocity": [...], "acceleration": 20}``).
        Returns its name."""
        if isinstance(robot, _pmp.Robot):
            source = robot.source
            if source is None:
                raise _pmp.InputError(
                    f"body `{name}`: a robot parsed from URDF text has no file a scene can name; "
                    "load it with Robot.from_urdf(path)"
                )
            robot = source
        self._bodies.append(
            {
                "name": name,
                "robot": os.fspath(robot),
                "tip": tip,
                "tips": tips,
                "base": base,
                "q0_deg": _degrees(q0),
                "translation": translation,
                "compliance": compliance,
                "limits": limits,
            }
        )
        return name

    def gate(
        self,
        name: str,
        duration: Optional[float] = None,
        *,
        t0: float = 0.0,
        rate: Optional[float] = None,
        count: Optional[int] = None,
        overlap: Optional[float] = None,
    ) -> str:
        """A terminal gate Γ from ``t0`` to ``t0 + duration`` (s); with ``count``, a sequence of
        strokes overlapping by ``overlap`` (0.5 by default); with ``rate`` instead, a constant
        gate. Returns its name."""
        self._gates.append(
            {"name": name, "t0": t0, "duration": duration, "rate": rate, "count": count, "overlap": overlap}
        )
        return name

    # Tasks: every kind of the format.

    def task(self, kind: str, body: str, gate: str, **keys: Any) -> str:
        """Any task of the format, with its keys as written in a file
        (``scene.task("position", "arm", "reach", frame="hand_tip", goal=[…], k2=50)``).
        Returns its name."""
        entry = {"kind": kind, "body": body, "gate": gate, **keys}
        self._tasks.append(entry)
        return str(keys.get("name") or kind)

    @_renamed_model("network", "a network file written by `pmp learn`")
    def position(
        self,
        body: str,
        frame: str,
        gate: str,
        goal: Optional[ArrayLike] = None,
        *,
        goal_offset: Optional[ArrayLike] = None,
        goal_posture: Optional[ArrayLike] = None,
        waypoints: Optional[ArrayLike] = None,
        interpolation: Optional[str] = None,
        via: Optional[ArrayLike] = None,
        strokes: Optional[str] = None,
        k1: Optional[float] = None,
        k2: Optional[float] = None,
        alpha_deg: Optional[float] = None,
        network: Optional[str] = None,
        name: Optional[str] = None,
    ) -> str:
        """A frame's position toward a goal (Eq. 7): ``goal`` (m, world), ``goal_offset`` (from
        where the frame starts), ``goal_posture`` (rad: where the frame is at that posture),
        ``waypoints`` ([t, x, y, z] rows: a moving goal, ``interpolation`` "linear" or
        "cubic"), or ``via`` points timed by the stroke sequence ``strokes``. With ``network`` (a
        file written by ``pmp learn``), the field pulls on that learned model."""
        return self.task(
            "position",
            body,
            gate,
            frame=frame,
            goal=goal,
            goal_offset=goal_offset,
            goal_posture_deg=_degrees(goal_posture),
            goal_waypoints=waypoints,
            goal_interpolation=interpolation,
            via=via,
            strokes=strokes,
            k1=k1,
            k2=k2,
            alpha_deg=alpha_deg,
            network=network,
            name=name,
        )

    @_renamed_model("network", "a network file written by `pmp learn`")
    def pose(
        self,
        body: str,
        frame: str,
        gate: str,
        rotation: Optional[ArrayLike] = None,
        *,
        axis: Optional[ArrayLike] = None,
        angle_deg: Optional[float] = None,
        goal_posture: Optional[ArrayLike] = None,
        k1: Optional[float] = None,
        k2: Optional[float] = None,
        network: Optional[str] = None,
        name: Optional[str] = None,
        reference: Optional[str] = None,
    ) -> str:
        """A frame's rotation toward a goal (Rodrigues, Eqs. 16–17): a ``rotation`` matrix,
        ``axis`` and ``angle_deg``, or ``goal_posture`` (rad). With ``network`` (a rotation
        network written by ``pmp learn --output rotation``), the field pulls on that model.
        ``reference``: where ρ is measured from, ``"midpoint"`` (default) of the start and the
        goal, so that any goal short of a half turn from the start is reached, or ``"world"``
        (the paper's Eqs. 16–17)."""
        return self.task(
            "pose",
            body,
            gate,
            frame=frame,
            matrix=rotation,
            axis=axis,
            angle_deg=angle_deg,
            goal_posture_deg=_degrees(goal_posture),
            reference=reference,
            k1=k1,
            k2=k2,
            network=network,
            name=name,
        )

    def range_of_motion(
        self, body: str, gate: str, *, k: Optional[float] = None, gamma: Optional[float] = None,
        hard: Optional[bool] = None,
    ) -> str:
        """The range-of-motion barrier (Eq. 10), gain ``k`` (1) and ``gamma`` (50). The limits
        are hard unless ``hard=False`` (Eq. 10 alone, the paper's soft barrier)."""
        return self.task("range_of_motion", body, gate, k=k, gamma=gamma, hard=hard)

    def posture(self, body: str, gate: str, *, rest: Optional[ArrayLike] = None, k: Optional[float] = None) -> str:
        """A pull toward a ``rest`` posture (rad; default the start)."""
        return self.task("posture", body, gate, rest_deg=_degrees(rest), k=k)

    def balance(
        self,
        body: str,
        gate: str,
        *,
        feet: Optional[Sequence[str]] = None,
        support: Optional[ArrayLike] = None,
        margin: Optional[float] = None,
        influence: Optional[float] = None,
        k: Optional[float] = None,
        attract: Optional[float] = None,
        friction: Optional[float] = None,
        name: Optional[str] = None,
    ) -> str:
        """Keeps the whole body's centre of mass over its feet (the paper's §6): its ground
        projection inside the convex hull of the ``feet``'s ground contacts (links whose
        collision shapes stand on the ground at the start) or of ``support`` points ([x, y] in
        the base frame, m), by ``margin`` (m, default 0.01). Root the body at a sole, z up.
        ``attract`` (N/m) also pulls it toward the polygon's centroid (a posture of balance).
        With ``feet`` and effort limits, the ground's push is shared between the feet inside
        friction cones of coefficient ``friction`` (default 0.5) to need the least effort."""
        points = None if support is None else [[float(v) for v in p] for p in support]
        keys = {"feet": None if feet is None else list(feet), "support": points, "margin": margin, "friction": friction}
        return self.task("balance", body, gate, influence=influence, k=k, attract=attract, name=name, **keys)

    @_renamed_model("geometry", '"shapes" or "capsules"')
    def obstacles(
        self,
        body: str,
        gate: str,
        *,
        influence: Optional[float] = None,
        k: Optional[float] = None,
        links: Optional[Sequence[str]] = None,
        geometry: Optional[str] = None,
        name: Optional[str] = None,
    ) -> str:
        """Keeps the body's collision shapes (``geometry="capsules"``: one capsule per link) off
        the scene's obstacles, within ``influence`` (m)."""
        return self.task("obstacles", body, gate, influence=influence, k=k, links=links, geometry=geometry, name=name)

    @_renamed_model("geometry", '"shapes" or "capsules"')
    def self_collision(
        self,
        body: str,
        gate: str,
        *,
        influence: Optional[float] = None,
        k: Optional[float] = None,
        allow: Optional[Sequence[Sequence[str]]] = None,
        geometry: Optional[str] = None,
        name: Optional[str] = None,
    ) -> str:
        """Keeps the body's links apart (``allow``: link pairs that may touch; ``geometry``
        "shapes" or "capsules")."""
        keys = {"influence": influence, "k": k, "allow": allow, "geometry": geometry, "name": name}
        return self.task("self_collision", body, gate, **keys)

    @_renamed_model("geometry", '"shapes" or "capsules"')
    def body_collision(
        self,
        a: str,
        b: str,
        gate: str,
        *,
        influence: Optional[float] = None,
        k: Optional[float] = None,
        allow: Optional[Sequence[Sequence[str]]] = None,
        geometry: Optional[str] = None,
        name: Optional[str] = None,
    ) -> str:
        """Keeps two bodies apart (``allow``: pairs [link of ``a``, link of ``b``] that may touch,
        such as a hand and the tool the other body holds; ``geometry`` "shapes" or "capsules")."""
        entry = {"kind": "body_collision", "bodies": [a, b], "gate": gate, "influence": influence, "k": k}
        entry.update({"allow": allow, "geometry": geometry, "name": name})
        self._tasks.append(entry)
        return name or "body_collision"

    # Obstacles, changes of goal, Python fields.

    def obstacle(self, name: str, shape: str, **keys: Any) -> str:
        """An obstacle: ``shape`` sphere (``radius``), box (``size``), capsule or cylinder
        (``radius``, ``length``), plane (``normal``, ``offset``) or mesh (``file``, ``scale``),
        placed by ``translation`` and ``axis`` + ``angle_deg`` or ``matrix``, moving with
        ``velocity`` from ``t0``."""
        self._obstacles.append({"name": name, "shape": shape, **keys})
        return name

    def tool(self, name: str, body: str, link: str, **keys: Any) -> str:
        """A tool held by ``body``: a frame on ``link`` at ``translation`` (m; ``axis`` +
        ``angle_deg`` turn it), with an optional ``shape`` (capsule or cylinder: ``radius``,
        ``length``, back from the tip along its −z; box: ``size``; sphere: ``radius``) that joins
        the body's collision shapes. Or ``urdf`` (a path, relative ones from ``run``'s
        ``base_dir``): a rigid tool of its own URDF mounted
        with its root at ``translation``, its ``tip`` link the frame, its shapes and masses the
        body's. Returns its frame's name, ``tool:NAME``, which tasks take as ``frame``.

        ``from_`` and ``until`` (s) say when the body holds it (the file's ``from`` and ``until``):
        the same tool name on two bodies, one's ``until`` the other's ``from_``, is a hand-over."""
        if "from_" in keys:
            keys["from"] = keys.pop("from_")
        self._tools.append({"name": name, "body": body, "link": link, **keys})
        return f"tool:{name}"

    def event(self, t: float, task: str, *, body: Optional[str] = None, **keys: Any) -> None:
        """Changes ``task``'s goal at time ``t`` (s): the goal keys of its kind (``goal``,
        ``goal_offset``, ``goal_waypoints``, ``axis`` + ``angle_deg``, ``matrix``…), and
        ``policy`` "keep_deadline" (default) or "new_gate" with ``duration``."""
        self._events.append({"t": t, "task": task, "body": body, **keys})

    def field(
        self,
        body: str,
        gate: str,
        function: Callable[..., ArrayLike],
        *,
        frame: str,
        gating: str,
        point: ArrayLike = (0.0, 0.0, 0.0),
        stiffness: Optional[float] = None,
        name: str = "python",
    ) -> str:
        """A field defined in Python: ``function(t, q, position, rotation)`` returns a force
        (3,) (N, world axes) or a wrench (6,: force, then moment) acting at ``point`` (m, in
        ``frame``'s coordinates; ``position`` and ``rotation`` are that point's and frame's
        now). pmp maps it onto the joints by the transpose Jacobian and gates it with
        ``gate``: ``gating="shared"`` for a goal attractor (weight Γ, which diverges at the
        deadline: Eq. 11), ``"paced"`` for a constraint (weight ξ̇ = Γ·(1 − ξ), the gate's
        bell-shaped rate, which falls to 0 at the deadline, so the constraint never makes the
        posture jump there). ``stiffness`` (N/m), if the force is a spring, lets the implicit
        integrator take long steps. An exception raised by ``function`` stops the gesture and
        is re-raised (as the cause of a :class:`GestureError`)."""
        if not callable(function):
            raise _pmp.InputError(f"field `{name}`: function must be callable")
        point = [float(x) for x in _plain(point)]
        if len(point) != 3:
            raise _pmp.InputError(f"field `{name}`: point must have 3 coordinates, got {len(point)}")
        self._fields.append((body, gate, name, function, frame, point, stiffness, gating))
        return name

    # Output.

    def _description(self) -> Dict[str, Any]:
        return _plain(
            {
                **self._top,
                "bodies": self._bodies,
                "gates": self._gates,
                "tasks": self._tasks,
                "obstacles": self._obstacles,
                "tools": self._tools,
                "events": self._events,
            }
        )

    def to_toml(self) -> str:
        """The scenario file of this scene (``pmp run`` runs it). Python fields are left out."""
        text = _pmp._scene_toml(json.dumps(self._description()))
        if self._fields:
            names = ", ".join(f[2] for f in self._fields)
            text = f"# Left out: fields defined in Python ({names}).\n" + text
        return text

    def run(
        self,
        base_dir: Union[str, "os.PathLike[str]"] = ".",
        out: Optional[Union[str, "os.PathLike[str]"]] = None,
        *,
        trajectory_rate: Optional[float] = None,
        trajectory_out: Optional[Union[str, "os.PathLike[str]"]] = None,
    ) -> Tuple[Any, ...]:
        """Runs the gesture: ``(report, record)`` as :func:`run_scenario` returns them.
        Relative paths (URDFs, meshes, networks) resolve in ``base_dir``; with ``out``,
        report.json and record.csv are written there. With ``trajectory_rate`` or
        ``trajectory_out``, ``(report, record, trajectory)`` as :func:`run_scenario` returns them."""
        text = _pmp._scene_toml(json.dumps(self._description()))
        return _pmp._run_scene(
            text,
            os.fspath(base_dir),
            list(self._fields),
            None if out is None else os.fspath(out),
            trajectory_rate,
            None if trajectory_out is None else os.fspath(trajectory_out),
        )

    def __repr__(self) -> str:
        counts = (len(self._bodies), len(self._gates), len(self._tasks) + len(self._fields))
        return "Scene(%d bodies, %d gates, %d fields)" % counts
