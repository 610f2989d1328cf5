"""Reading the field's robot files: WireX/WireLib ``.wcrfx`` and CASPR single-body models.

Each reader comes in two layers. ``wirex_description`` and ``caspr_description`` turn a
file into a plain dict in cdpr's robot-file schema (keys ``name``, ``motion``,
``frame_anchors``, ``platform_anchors``, ``frame_pulleys``, ``platform_pulleys``, ``mass``,
``inertia``, ``centre_of_mass``, ``gravity``, ``tension_limits``, ``winch_radius``,
``home``); ``read_wirex`` and ``read_caspr`` turn that dict into a :class:`cdpr.Robot`.

What a format holds that cdpr cannot represent is a ``ValueError`` that names the file and
the element, or a ``UserWarning`` that says what was left out; nothing is dropped silently.
Malformed XML is a ``ValueError`` that names the file. See the conventions, section
"Reading the field's robot files (``cdpr.io``)".
"""

from __future__ import annotations

import math
import os
import warnings
import xml.etree.ElementTree as ET
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from ._core import GRAVITY
from .errors import InvalidInputError
from .robot import MOTIONS, PLANAR_MOTIONS, FixedPulleys, Motion, Robot, SwivelPulleys

__all__ = ["read_wirex", "read_caspr", "wirex_description", "caspr_description"]

PathLike = Union[str, "os.PathLike[str]"]

DOF = {m.name: m.dof for m in Motion.all()}

AXIS_TOLERANCE = 1e-3
"""A WireX pulley axis R_A[:, 2] whose length is further than this from 1 is rejected."""

INERTIA_TOLERANCE = 1e-9
"""Relative tolerance of the inertia validity checks (symmetry, eigenvalues, triangle rule)."""

WIREX_DEFAULT_PULLEY_RADIUS = 0.1
"""WireLib's pulley radius when ``base@radius`` is missing (``CRobotData::getXmlNode``)."""

WIREX_MOTIONS = ("1T", "2T", "3T", "1R2T", "2R3T", "3R3T")

CASPR_JOINTS = {"SPATIAL_EULER_XYZ": "3R3T", "T_XYZ": "3T", "PLANAR_XY": "1R2T", "P_XY": "2T"}


# -- the Robot shim (delete once Robot.from_dict and centre_of_mass exist) -------------------
def _robot_from_description(description: Dict[str, Any]) -> Robot:
    """Builds a Robot from a description dict in the robot-file schema."""
    return Robot.from_dict({"format": 1, **description})



# -- XML helpers -----------------------------------------------------------------------------
def _name(path: PathLike) -> str:
    return os.fspath(path)


def _parse(path: PathLike) -> ET.Element:
    """The root element of an XML file; malformed XML is a ValueError naming the file."""
    try:
        return ET.parse(os.fspath(path)).getroot()
    except ET.ParseError as error:
        raise InvalidInputError(f"{_name(path)}: malformed XML ({error})") from None
    except LookupError as error:  # an XML declaration naming an unknown encoding
        raise InvalidInputError(f"{_name(path)}: malformed XML ({error})") from None


def _number(text: Optional[str], file: str, where: str) -> float:
    if text is None:
        raise InvalidInputError(f"{file}: {where} is missing")
    try:
        value = float(text)
    except ValueError:
        raise InvalidInputError(f"{file}: {where} is not a number: {text!r}") from None
    if not math.isfinite(value):
        raise InvalidInputError(f"{file}: {where} is not finite: {text!r}")
    return value


def _attribute(element: ET.Element, name: str, file: str, where: str, default: Optional[float] = None,
               required: bool = True) -> Optional[float]:
    text = element.get(name)
    if text is None and not required:
        return default
    return _number(text, file, f"{where}@{name}")


def _vector_text(element: Optional[ET.Element], file: str, where: str, size: int) -> List[float]:
    if element is None or element.text is None:
        raise InvalidInputError(f"{file}: <{where}> is missing")
    parts = element.text.split()
    if len(parts) != size:
        raise InvalidInputError(f"{file}: <{where}> must hold {size} numbers, got {element.text.strip()!r}")
    return [_number(part, file, f"<{where}>") for part in parts]


def _child(element: ET.Element, tag: str, file: str, where: str) -> ET.Element:
    found = element.find(tag)
    if found is None:
        raise InvalidInputError(f"{file}: <{where}/{tag}> is missing")
    return found


def _check_inertia(inertia: np.ndarray, planar: bool) -> Optional[str]:
    """Why ``inertia`` is not a valid inertia tensor, or None when it is."""
    scale = max(float(np.abs(inertia).max()), 1e-300)
    tol = INERTIA_TOLERANCE * scale
    if planar:
        return None if inertia[2, 2] >= -tol else f"Izz = {inertia[2, 2]} is negative"
    moments = np.linalg.eigvalsh(inertia)
    if moments[0] < -tol:
        return f"not positive semi-definite (principal moments {moments.tolist()})"
    a, b, c = moments
    if c > a + b + tol:
        return f"principal moments {moments.tolist()} break the triangle inequality I3 <= I1 + I2"
    return None


def _planar_xy(points: Sequence[Sequence[float]], file: str, where: str) -> List[List[float]]:
    """Keeps x and y of points that lie in z = 0; anything else is a ValueError."""
    for i, point in enumerate(points):
        if point[2] != 0.0:
            raise InvalidInputError(f"{file}: {where.format(i + 1)} has z = {point[2]}; a planar robot lives in z = 0")
    return [[float(p[0]), float(p[1])] for p in points]


def _description(name: str, motion: str, frame: list, platform: list, frame_pulleys, mass: float,
                 inertia: np.ndarray, com: list, gravity: float, t_min: list, t_max: list,
                 winch_radius: Optional[float], home: Optional[list]) -> Dict[str, Any]:
    return {
        "name": name,
        "motion": motion,
        "frame_anchors": frame,
        "platform_anchors": platform,
        "frame_pulleys": frame_pulleys,
        "platform_pulleys": None,
        "mass": float(mass),
        "inertia": np.asarray(inertia, dtype=float).tolist(),
        "centre_of_mass": [float(c) for c in com],
        "gravity": float(gravity),
        "tension_limits": [list(map(float, t_min)), list(map(float, t_max))],
        "winch_radius": None if winch_radius is None else float(winch_radius),
        "home": None if home is None else [float(h) for h in home],
    }


def _warn(message: str) -> None:
    warnings.warn(message, UserWarning, stacklevel=4)


# -- WireX / WireLib -------------------------------------------------------------------------
_MATRIX = ("a11", "a21", "a31", "a12", "a22", "a32", "a13", "a23", "a33")


def _orientation(element: ET.Element, file: str, where: str) -> Optional[np.ndarray]:
    """R from a11…a33 (aij = row i, column j), None when none is given; partial is an error."""
    present = [key for key in _MATRIX if element.get(key) is not None]
    if not present:
        return None
    if len(present) != 9:
        missing = [key for key in _MATRIX if key not in present]
        raise InvalidInputError(f"{file}: {where} gives only part of its orientation matrix (missing {', '.join(missing)})")
    matrix = np.empty((3, 3))
    for key in _MATRIX:
        matrix[int(key[1]) - 1, int(key[2]) - 1] = _attribute(element, key, file, where)
    return matrix


def _wirex_inertia(platform: Optional[ET.Element], file: str) -> np.ndarray:
    """The inertia tensor from ``platform/inertiatensor``; a missing entry is 0."""
    inertia = np.zeros((3, 3))
    tensor = None if platform is None else platform.find("inertiatensor")
    if tensor is None:
        return inertia
    where = "robot/platform/inertiatensor"
    axes = "xyz"
    for i in range(3):
        inertia[i, i] = _attribute(tensor, f"I{axes[i]}{axes[i]}", file, where, 0.0, required=False)
        for j in range(i + 1, 3):
            upper = _attribute(tensor, f"I{axes[i]}{axes[j]}", file, where, None, required=False)
            lower = _attribute(tensor, f"I{axes[j]}{axes[i]}", file, where, None, required=False)
            if upper is not None and lower is not None and abs(upper - lower) > INERTIA_TOLERANCE * max(
                    abs(upper), abs(lower)):
                raise InvalidInputError(
                    f"{file}: {where} is not symmetric: I{axes[i]}{axes[j]} = {upper} but "
                    f"I{axes[j]}{axes[i]} = {lower}"
                )
            value = upper if upper is not None else (lower if lower is not None else 0.0)
            inertia[i, j] = inertia[j, i] = value
    return inertia


def wirex_description(path: PathLike, *, motion: Optional[str] = None, inertia=None) -> Dict[str, Any]:
    """Reads a WireX/WireLib ``.wcrfx`` robot file into cdpr's robot-file schema.

    Parameters
    ----------
    path : str or path-like
        The ``.wcrfx`` file: a ``<models>`` root holding one ``<robot>`` and, beside it, the
        ``<winch>`` and ``<cable>`` types.
    motion : {"2T", "1R2T", "3T", "1R3T", "3R3T"}, optional
        Overrides ``robot@motionpattern`` (missing: "3R3T", as in WireLib). WireLib has no
        Schönflies pattern, so a "1R3T" robot is stored as "3R3T" and read with
        ``motion="1R3T"``; a planar robot stored as "3R3T" is read with ``motion="2T"`` or
        ``"1R2T"``.
    inertia : 3×3 array or scalar (planar), optional
        Overrides ``platform/inertiatensor`` (and silences its validity warning).

    Returns
    -------
    dict
        The description; ``platform_pulleys`` and ``home`` are always None (WireX cannot
        express either).

    Notes
    -----
    - Each ``geometry/chain`` is a cable, in file order. ``base@x,y,z`` is a_i and
      ``platform@x,y,z`` is b_i. ``base@a11…a33`` is R_Ai (``aij``: row i, column j); the
      frame pulley is ``SwivelPulleys(radius=base@radius, axis=R_Ai[:, 2])``, the axis
      normalised (rejected when its length is further than ``AXIS_TOLERANCE`` from 1). A
      missing matrix is the identity and a missing radius is WireLib's 0.1 (both warned);
      radius 0 on every chain means no pulleys; some zero and some not is an error.
    - A non-identity ``chain/platform@a11…a33`` is ignored with a warning (cdpr's platform
      anchors are points).
    - ``robot/platform@mass``, ``platform/centerofgravity`` (c) and
      ``platform/inertiatensor`` (I about the centre of mass; a missing entry is 0; a
      non-symmetric tensor is an error; one that is not a valid inertia is warned about).
    - The winch of a chain is the ``<winch>`` named by ``chain@winchtype`` (or the only one):
      ``winch/cable@f_max`` is t_max and ``winch/drum@r_drum`` the winch radius (one value
      for all chains). ``cable@minimum_load`` is t_min. Missing values fall back to
      t_min = 0, t_max = inf and no winch radius, with a warning. Cable elasticity and
      weight are not modelled (warned when non-zero).
    - Gravity is cdpr's default (WireX files do not store it).
    """
    file = _name(path)
    root = _parse(path)
    if root.tag != "models":
        raise InvalidInputError(f"{file}: the root element is <{root.tag}>, expected <models>")
    robots = root.findall("robot")
    if len(robots) != 1:
        raise InvalidInputError(f"{file}: expected one <models/robot>, found {len(robots)}")
    robot = robots[0]
    notes: List[str] = []

    pattern = robot.get("motionpattern")
    if motion is None:
        if pattern is None:
            pattern = "3R3T"
            notes.append("robot@motionpattern is missing; read as '3R3T' (WireLib's default)")
        if pattern not in MOTIONS:
            raise InvalidInputError(
                f"{file}: robot@motionpattern={pattern!r} is not a cdpr motion "
                f"({', '.join(MOTIONS)}); pass motion= to read it as one"
            )
        motion = pattern
    elif motion not in MOTIONS:
        raise InvalidInputError(f"motion: expected one of {', '.join(map(repr, MOTIONS))}, got {motion!r}")
    planar = motion in PLANAR_MOTIONS

    geometry = _child(robot, "geometry", file, "robot")
    chains = geometry.findall("chain")
    if not chains:
        raise InvalidInputError(f"{file}: <robot/geometry> has no <chain>")
    n = len(chains)
    if n < DOF[motion]:
        raise InvalidInputError(f"{file}: {n} <geometry/chain> cables are fewer than the {DOF[motion]} dof of {motion}")

    frame, platform, radii, axes, winch_types = [], [], [], [], []
    for i, chain in enumerate(chains, start=1):
        where = f"geometry/chain[{i}]"
        base = _child(chain, "base", file, where)
        tip = _child(chain, "platform", file, where)
        frame.append([_attribute(base, key, file, f"{where}/base") for key in "xyz"])
        platform.append([_attribute(tip, key, file, f"{where}/platform") for key in "xyz"])
        rotation = _orientation(base, file, f"{where}/base")
        if rotation is None:
            rotation = np.eye(3)
            notes.append(f"{where}/base has no a11…a33; the identity is used (as in WireLib)")
        axis = rotation[:, 2]
        length = float(np.linalg.norm(axis))
        if abs(length - 1.0) > AXIS_TOLERANCE:
            raise InvalidInputError(
                f"{file}: {where}/base: the pulley axis (a13, a23, a33) = {axis.tolist()} has length "
                f"{length:.6g}, far from 1"
            )
        axes.append((axis / length).tolist())
        radius = _attribute(base, "radius", file, f"{where}/base", None, required=False)
        if radius is None:
            radius = WIREX_DEFAULT_PULLEY_RADIUS
            notes.append(f"{where}/base@radius is missing; WireLib's {radius} is used")
        if radius < 0.0:
            raise InvalidInputError(f"{file}: {where}/base@radius = {radius} is negative")
        radii.append(radius)
        tip_rotation = _orientation(tip, file, f"{where}/platform")
        if tip_rotation is not None and not np.allclose(tip_rotation, np.eye(3), atol=1e-6):
            _warn(f"{file}: {where}/platform@a11…a33 is not the identity; cdpr's platform anchors are points, "
                  "so this orientation is ignored")
        winch_types.append(chain.get("winchtype"))

    frame_pulleys = None
    positive = [r > 0.0 for r in radii]
    if all(positive):
        if planar:
            _warn(f"{file}: the frame pulleys (base@radius > 0) swivel about R_A e_z and cannot be represented "
                  f"for the planar motion {motion}; they are left out (model='pulley' equals 'point')")
        else:
            frame_pulleys = {"kind": "swivel", "radius": radii, "axis": axes}
    elif any(positive):
        zero = [i + 1 for i, p in enumerate(positive) if not p]
        raise InvalidInputError(
            f"{file}: geometry/chain {zero} have base@radius 0 (no pulley) but the others have pulleys; "
            "cdpr needs pulleys on every cable or on none"
        )

    # mass properties
    body = robot.find("platform")
    if body is None:
        raise InvalidInputError(f"{file}: <robot/platform> is missing (it holds the mass)")
    mass = _attribute(body, "mass", file, "robot/platform")
    if mass <= 0.0:
        raise InvalidInputError(f"{file}: robot/platform@mass = {mass} must be > 0")
    gravity_centre = body.find("centerofgravity")
    com = [0.0, 0.0, 0.0]
    if gravity_centre is not None:
        present = [key for key in "xyz" if gravity_centre.get(key) is not None]
        if present and len(present) != 3:
            raise InvalidInputError(f"{file}: robot/platform/centerofgravity gives only {', '.join(present)}")
        if present:
            com = [_attribute(gravity_centre, key, file, "robot/platform/centerofgravity") for key in "xyz"]
    file_inertia = _wirex_inertia(body, file)
    if inertia is None:
        reason = _check_inertia(file_inertia, planar)
        if reason is not None:
            _warn(f"{file}: robot/platform/inertiatensor (missing entries read as 0) is not a valid inertia: "
                  f"{reason}; pass inertia= to override")
        inertia_matrix = file_inertia
    else:
        array = np.asarray(inertia, dtype=float)
        inertia_matrix = np.diag([0.0, 0.0, float(array)]) if array.ndim == 0 else array

    # winches and cables
    winches = root.findall("winch")
    t_max: List[float] = []
    drum_radii = set()
    if not winches:
        notes.append("there is no <winch>: t_max = inf and no winch radius")
        t_max = [math.inf] * n
    for i, winch_type in enumerate(winch_types if winches else [], start=1):
        named = [w for w in winches if winch_type is not None and w.get("name") == winch_type]
        if named:
            winch = named[0]
        elif len(winches) == 1:
            winch = winches[0]
        else:
            raise InvalidInputError(f"{file}: geometry/chain[{i}]@winchtype={winch_type!r} names none of the "
                             f"{len(winches)} <winch> elements")
        where = f"winch[@name={winch.get('name')!r}]"
        cable = winch.find("cable")
        f_max = None if cable is None else _attribute(cable, "f_max", file, f"{where}/cable", None, required=False)
        if f_max is None:
            notes.append(f"{where}/cable@f_max is missing: t_max = inf")
            f_max = math.inf
        elif f_max <= 0.0:
            raise InvalidInputError(f"{file}: {where}/cable@f_max = {f_max} must be > 0")
        t_max.append(f_max)
        drum = winch.find("drum")
        r_drum = None if drum is None else _attribute(drum, "r_drum", file, f"{where}/drum", None, required=False)
        if r_drum is not None and r_drum <= 0.0:
            raise InvalidInputError(f"{file}: {where}/drum@r_drum = {r_drum} must be > 0")
        drum_radii.add(r_drum)
    if len(drum_radii) > 1:
        raise InvalidInputError(f"{file}: the chains' winches have different winch/drum@r_drum {sorted(map(str, drum_radii))}; "
                         "cdpr has one winch radius")
    winch_radius = drum_radii.pop() if drum_radii else None
    if winches and winch_radius is None:
        notes.append("winch/drum@r_drum is missing: no winch radius")

    cables = root.findall("cable")
    t_min_value = 0.0
    if not cables:
        notes.append("there is no <cable>: t_min = 0")
    else:
        loads = []
        for k, cable in enumerate(cables, start=1):
            where = f"cable[{k}]"
            load = _attribute(cable, "minimum_load", file, where, None, required=False)
            loads.append(0.0 if load is None else load)
            if load is None:
                notes.append(f"{where}@minimum_load is missing: t_min = 0")
            for key in ("elasticity", "weight"):
                value = _attribute(cable, key, file, where, 0.0, required=False)
                if value != 0.0:
                    _warn(f"{file}: {where}@{key} = {value}: cdpr models rigid, massless cables here, so the "
                          "cable's elasticity and weight are not used")
                    break
        if len(set(loads)) > 1:
            raise InvalidInputError(f"{file}: the <cable> types have different minimum_load {loads}; the file does not "
                             "say which chain uses which")
        t_min_value = loads[0]
    if t_min_value < 0.0:
        raise InvalidInputError(f"{file}: cable@minimum_load = {t_min_value} is negative")

    if notes:
        _warn(f"{file}: " + "; ".join(notes))

    if planar:
        frame = _planar_xy(frame, file, "geometry/chain[{}]/base")
        platform = _planar_xy(platform, file, "geometry/chain[{}]/platform")
        if com[2] != 0.0:
            raise InvalidInputError(f"{file}: robot/platform/centerofgravity has z = {com[2]}; a planar robot lives in z = 0")
        com = com[:2]
    return _description(robot.get("name", os.path.splitext(os.path.basename(file))[0]), motion, frame,
                        platform, frame_pulleys, mass, inertia_matrix, com, GRAVITY, [t_min_value] * n, t_max,
                        winch_radius, None)


def read_wirex(path: PathLike, *, motion: Optional[str] = None, inertia=None) -> Robot:
    """Reads a WireX/WireLib ``.wcrfx`` robot file.

    Parameters
    ----------
    path : str or path-like
        The ``.wcrfx`` file.
    motion : str, optional
        Overrides ``robot@motionpattern`` (see :func:`wirex_description`).
    inertia : 3×3 array or scalar (planar), optional
        Overrides ``platform/inertiatensor``.

    Returns
    -------
    Robot
        Built from :func:`wirex_description`.
    """
    return _robot_from_description(wirex_description(path, motion=motion, inertia=inertia))


# -- CASPR -----------------------------------------------------------------------------------
def _rotation_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _rotation_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rotation_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def caspr_angles_to_cdpr(angles: Sequence[float]) -> Tuple[float, float, float]:
    """cdpr's (φx, φy, φz) for CASPR's SPATIAL_EULER_XYZ angles (a, b, c).

    CASPR's rotation is Rx(a)·Ry(b)·Rz(c); cdpr's is Rz(φz)·Ry(φy)·Rx(φx). The matrix is
    kept and re-expressed; at gimbal lock (|φy| = π/2) φx is set to 0.
    """
    a, b, c = (float(v) for v in angles)
    matrix = _rotation_x(a) @ _rotation_y(b) @ _rotation_z(c)
    sin_y = -matrix[2, 0]
    phi_y = math.asin(max(-1.0, min(1.0, sin_y)))
    if math.hypot(matrix[2, 1], matrix[2, 2]) > 1e-12:
        phi_x = math.atan2(matrix[2, 1], matrix[2, 2])
        phi_z = math.atan2(matrix[1, 0], matrix[0, 0])
    else:
        phi_x = 0.0
        phi_z = math.atan2(-matrix[0, 1], matrix[1, 1])
    return phi_x, phi_y, phi_z


def _caspr_body(file: str, root: ET.Element):
    if root.tag != "bodies_system":
        raise InvalidInputError(f"{file}: the root element is <{root.tag}>, expected <bodies_system>")
    links = _child(root, "links", file, "bodies_system")
    children = list(links)
    if len(children) != 1 or children[0].tag != "link_rigid":
        tags = ", ".join(f"<{c.tag} num={c.get('num')!r}>" for c in children) or "nothing"
        raise InvalidInputError(f"{file}: <links> must hold exactly one <link_rigid> (cdpr has one platform), "
                         f"found {tags}")
    return children[0]


def caspr_description(bodies_xml: PathLike, cables_xml: PathLike, *,
                      cable_set: Optional[str] = None) -> Dict[str, Any]:
    """Reads a CASPR single-body model (a ``*_bodies.xml`` and a ``*_cables.xml``).

    Parameters
    ----------
    bodies_xml : str or path-like
        The bodies file: ``<bodies_system><links>`` with one ``<link_rigid>``.
    cables_xml : str or path-like
        The cables file: ``<cables default_cable_set=…>`` with ``<cable_set id=…>`` children.
    cable_set : str, optional
        The ``cable_set@id`` to read; default ``cables@default_cable_set``.

    Returns
    -------
    dict
        The description in cdpr's robot-file schema.

    Notes
    -----
    - ``joint@type``: SPATIAL_EULER_XYZ → "3R3T", T_XYZ → "3T", PLANAR_XY → "1R2T",
      P_XY → "2T"; any other type is an error that names it.
    - ``physical``: ``mass`` is m, ``com_location`` is c (platform frame, from the joint) and
      ``inertia`` is I; with ``ref="joint"`` it is carried to the centre of mass by the
      parallel-axis rule, I_G = I_O − m(|c|²E − c cᵀ), as CASPR's ``BodyModelRigid`` does.
    - ``parent/num`` must be 0 (the world); ``parent/location`` p₀ is where the joint sits
      in the world. cdpr keeps CASPR's world frame, so the pose is (p₀ + q_translation, …)
      and ``home`` is ``joint@q_initial`` shifted by p₀.
    - Each cable has two ``<attachment>``: on ``link`` 0 it is a_i (world), on ``link`` 1 it
      is b_i = location + c (``attachment_reference="com"``) or location (``"joint"``).
      ``force_min``/``force_max`` are its tension limits. Cable models other than
      ``cable_ideal`` keep their geometry and raise a warning that names the model.
    - ``joint@q_initial`` is ``home``; for SPATIAL_EULER_XYZ its angles (a, b, c) with
      R = Rx(a)·Ry(b)·Rz(c) are re-expressed as cdpr's (φx, φy, φz) with
      R = Rz(φz)·Ry(φy)·Rx(φx) (:func:`caspr_angles_to_cdpr`).
    - CASPR's gravity is always −z (``SystemModelBodies.update_dynamics``). For the planar
      joints (x–y plane) it is normal to the plane, so the description has ``gravity`` 0;
      the spatial ones keep 9.81 along −z.
    - CASPR models carry no pulleys or winch drum here: no frame pulleys, no winch radius.
    """
    bodies_file, cables_file = _name(bodies_xml), _name(cables_xml)
    link = _caspr_body(bodies_file, _parse(bodies_xml))
    link_where = f"link_rigid[@num={link.get('num')!r}]"

    joint = _child(link, "joint", bodies_file, link_where)
    joint_type = joint.get("type")
    if joint_type not in CASPR_JOINTS:
        raise InvalidInputError(f"{bodies_file}: {link_where}/joint@type={joint_type!r} cannot be represented "
                         f"(cdpr reads {', '.join(CASPR_JOINTS)})")
    motion = CASPR_JOINTS[joint_type]
    planar = motion in PLANAR_MOTIONS
    dof = DOF[motion]
    q_text = joint.get("q_initial")
    if q_text is None:
        raise InvalidInputError(f"{bodies_file}: {link_where}/joint@q_initial is missing")
    q_initial = [_number(v, bodies_file, f"{link_where}/joint@q_initial") for v in q_text.split()]
    if len(q_initial) != dof:
        raise InvalidInputError(f"{bodies_file}: {link_where}/joint@q_initial has {len(q_initial)} values; "
                         f"{joint_type} needs {dof}")

    physical = _child(link, "physical", bodies_file, link_where)
    mass = _number(_child(physical, "mass", bodies_file, f"{link_where}/physical").text, bodies_file,
                   f"{link_where}/physical/mass")
    if mass <= 0.0:
        raise InvalidInputError(f"{bodies_file}: {link_where}/physical/mass = {mass} must be > 0")
    com = np.array(_vector_text(physical.find("com_location"), bodies_file, f"{link_where}/physical/com_location", 3))
    inertia_element = _child(physical, "inertia", bodies_file, f"{link_where}/physical")
    where = f"{link_where}/physical/inertia"
    entries = {}
    for key in ("Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz"):
        entries[key] = _number(_child(inertia_element, key, bodies_file, where).text, bodies_file, f"{where}/{key}")
    inertia = np.array([[entries["Ixx"], entries["Ixy"], entries["Ixz"]],
                        [entries["Ixy"], entries["Iyy"], entries["Iyz"]],
                        [entries["Ixz"], entries["Iyz"], entries["Izz"]]])
    reference = inertia_element.get("ref")
    if reference == "joint":
        inertia = inertia - mass * (float(com @ com) * np.eye(3) - np.outer(com, com))
    elif reference != "com":
        raise InvalidInputError(f"{bodies_file}: {where}@ref={reference!r}; expected 'com' or 'joint'")
    reason = _check_inertia(inertia, planar)
    if reason is not None:
        _warn(f"{bodies_file}: {where} (about the centre of mass) is not a valid inertia: {reason}")

    parent = _child(link, "parent", bodies_file, link_where)
    parent_num = _number(_child(parent, "num", bodies_file, f"{link_where}/parent").text, bodies_file,
                         f"{link_where}/parent/num")
    if parent_num != 0:
        raise InvalidInputError(f"{bodies_file}: {link_where}/parent/num = {parent_num:g}; the platform must hang "
                         "from the world (0)")
    offset = np.array(_vector_text(parent.find("location"), bodies_file, f"{link_where}/parent/location", 3))

    # cables
    cables_root = _parse(cables_xml)
    if cables_root.tag != "cables":
        raise InvalidInputError(f"{cables_file}: the root element is <{cables_root.tag}>, expected <cables>")
    wanted = cable_set if cable_set is not None else cables_root.get("default_cable_set")
    sets = cables_root.findall("cable_set")
    chosen = [s for s in sets if s.get("id") == wanted]
    if wanted is None or not chosen:
        available = ", ".join(repr(s.get("id")) for s in sets) or "none"
        raise InvalidInputError(f"{cables_file}: no <cable_set id={wanted!r}> (the file has {available})")
    set_where = f"cable_set[@id={wanted!r}]"
    frame, platform, t_min, t_max = [], [], [], []
    for k, cable in enumerate(list(chosen[0]), start=1):
        label = f"{set_where}/{cable.tag}[{k}]"
        if not cable.tag.startswith("cable_"):
            raise InvalidInputError(f"{cables_file}: {label} (name={cable.get('name')!r}) is not a cable cdpr can represent")
        ideal = cable.tag == "cable_ideal"
        if not ideal:
            _warn(f"{cables_file}: {label} name={cable.get('name')!r} uses the cable model <{cable.tag}>; cdpr keeps "
                  "its geometry and treats it as an ideal (rigid, massless) cable")
        reference = cable.get("attachment_reference")
        if reference not in ("com", "joint"):
            raise InvalidInputError(f"{cables_file}: {label}@attachment_reference={reference!r}; expected 'com' or 'joint'")
        properties = cable.find("properties")
        limits = []
        for key, default in (("force_min", 0.0), ("force_max", math.inf)):
            element = None if properties is None else properties.find(key)
            if element is None:
                if ideal:
                    raise InvalidInputError(f"{cables_file}: {label}/properties/{key} is missing")
                _warn(f"{cables_file}: {label} has no properties/{key}; {default} is used")
                limits.append(default)
            else:
                limits.append(_number(element.text, cables_file, f"{label}/properties/{key}"))
        attachments_element = _child(cable, "attachments", cables_file, label)
        attachments = list(attachments_element)
        if len(attachments) != 2 or any(a.tag != "attachment" for a in attachments):
            tags = ", ".join(f"<{a.tag}>" for a in attachments)
            raise InvalidInputError(f"{cables_file}: {label}/attachments holds {tags}; cdpr needs exactly two <attachment> "
                             "(one on link 0, one on link 1)")
        points = {}
        for attachment in attachments:
            link_num = _number(_child(attachment, "link", cables_file, f"{label}/attachment").text, cables_file,
                               f"{label}/attachment/link")
            location = _vector_text(attachment.find("location"), cables_file, f"{label}/attachment/location", 3)
            if link_num not in (0.0, 1.0) or link_num in points:
                raise InvalidInputError(f"{cables_file}: {label} attaches to links {[a.findtext('link') for a in attachments]}; "
                                 "cdpr needs one attachment on link 0 (world) and one on link 1")
            points[link_num] = np.array(location)
        frame.append(points[0.0].tolist())
        platform.append((points[1.0] + com if reference == "com" else points[1.0]).tolist())
        t_min.append(limits[0])
        t_max.append(limits[1])
    n = len(frame)
    if n < dof:
        raise InvalidInputError(f"{cables_file}: {set_where} has {n} cables, fewer than the {dof} dof of {motion}")

    # home and the planar reduction
    if joint_type == "SPATIAL_EULER_XYZ":
        home = [*(np.array(q_initial[:3]) + offset).tolist(), *caspr_angles_to_cdpr(q_initial[3:])]
    elif joint_type == "T_XYZ":
        home = (np.array(q_initial) + offset).tolist()
    else:
        home = [q_initial[0] + offset[0], q_initial[1] + offset[1], *q_initial[2:]]
    gravity = GRAVITY
    com_out = com.tolist()
    if planar:
        gravity = 0.0
        frame = _planar_xy(frame, cables_file, set_where + "/cable[{}] link-0 attachment")
        platform = _planar_xy(platform, cables_file, set_where + "/cable[{}] link-1 attachment")
        for label, value in (("physical/com_location", com[2]), ("parent/location", offset[2])):
            if value != 0.0:
                raise InvalidInputError(f"{bodies_file}: {link_where}/{label} has z = {value}; a planar robot lives in z = 0")
        com_out = com_out[:2]
    return _description(link.get("name") or os.path.basename(bodies_file), motion, frame, platform, None, mass,
                        inertia, com_out, gravity, t_min, t_max, None, home)


def read_caspr(bodies_xml: PathLike, cables_xml: PathLike, *, cable_set: Optional[str] = None) -> Robot:
    """Reads a CASPR single-body model into a Robot.

    Parameters
    ----------
    bodies_xml, cables_xml : str or path-like
        The ``*_bodies.xml`` and ``*_cables.xml`` files.
    cable_set : str, optional
        The ``cable_set@id`` to read; default ``cables@default_cable_set``.

    Returns
    -------
    Robot
        Built from :func:`caspr_description`.
    """
    return _robot_from_description(caspr_description(bodies_xml, cables_xml, cable_set=cable_set))
