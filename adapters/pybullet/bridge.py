#!/usr/bin/env python3
"""PyBullet physics bridge for specrepair (src/adapters/pybullet.rs drives it).

The bridge only integrates rigid-body physics: Astrobee's allocation and control stay in
Rust. It runs PyBullet in DIRECT mode (no GUI) with gravity 0, loads the robot URDF with
URDF_USE_INERTIA_FROM_FILE, sets the base's linear and angular damping to 0 and disables
sleeping. Optionally it adds the station's keep-in volume as static collision walls.

Protocol (version 1): one JSON object per line on stdin, one JSON reply per line on stdout.
Every reply has "ok": true, or "ok": false with "error" (a short kind) and "message".
Anything else the process writes (PyBullet's own banner, warnings) goes to stderr: the
original stdout file descriptor is kept for the protocol and fd 1 is pointed at stderr.

  {"cmd": "hello"}
      -> {"ok": true, "protocol": 1, "pybullet": "3.2.7", "python": "3.11.7"}
  {"cmd": "configure", "urdf": PATH,
   "nozzles": {"positions_body_m": [[x, y, z] * 12], "force_dirs_body": [[x, y, z] * 12]},
   "walls": [{"min_m": [x, y, z], "max_m": [x, y, z]}, ...],      (optional, keep-in boxes)
   "wall_thickness_m": 0.05, "max_substep_s": 0.008}                (optional)
      -> {"ok": true, "mass_kg": m, "com_body_m": [...], "inertia_diag_kg_m2": [...],
          "wall_slabs": n}
      Loads (or reloads) the world; must come before reset/step/state.
  {"cmd": "reset", "state": STATE}         -> {"ok": true, "state": STATE}
  {"cmd": "step", "thrusts_n": [12 numbers], "dt_s": 0.016}
      -> {"ok": true, "state": STATE, "substeps": k, "contacts": n}
      Splits dt_s into k = ceil(dt_s / max_substep_s) equal PyBullet steps (setTimeStep).
      Before every one of them the nozzle forces thrust_i * force_dir_i (body frame), as
      the equivalent wrench (net force and net torque about the CoM, as two forces; see
      equivalent_forces), are rotated into the world frame and applied with
      applyExternalForce(..., flags=WORLD_FRAME) (PyBullet clears external forces after
      each step). "contacts" counts contact points with the walls after the last substep.
  {"cmd": "state"}                         -> {"ok": true, "state": STATE}
  {"cmd": "quit"}                          -> {"ok": true}, then the process exits 0.

STATE is {"time_s": t, "position_iss_m": [x, y, z], "attitude_xyzw": [x, y, z, w],
"velocity_iss_m_s": [x, y, z], "omega_body_rad_s": [x, y, z]}: the pose and velocity of
the *body origin* (the URDF base link frame), attitude = rotation body -> ISS, velocity in
the ISS frame, angular rate in body coordinates. PyBullet itself reports and resets the
base's *inertial* (CoM) frame; the bridge converts both ways.

If PyBullet cannot be imported the bridge writes one line
{"ok": false, "error": "import", "message": ...} without waiting for a request and exits 3.
"""

import gc
import json
import math
import os
import platform
import select
import sys
import time
import traceback

PROTOCOL_VERSION = 1
DEFAULT_MAX_SUBSTEP_S = 0.008  # Gazebo physics step of NASA's ISS world (iss.world)
DEFAULT_WALL_THICKNESS_M = 0.05
EPS = 1e-9
COMPOUND_LIMIT = 16  # PyBullet's MAX_COMPOUND_COLLISION_SHAPES


# ---------------------------------------------------------------- small vector maths


def quat_mul(a, b):
    """Hamilton product of quaternions in [x, y, z, w] order."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return [
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ]


def quat_conj(q):
    return [-q[0], -q[1], -q[2], q[3]]


def quat_rotate(q, v):
    """Rotates vector v by the unit quaternion q ([x, y, z, w])."""
    x, y, z, w = q
    # t = 2 q_vec x v ; v' = v + w t + q_vec x t
    tx = 2.0 * (y * v[2] - z * v[1])
    ty = 2.0 * (z * v[0] - x * v[2])
    tz = 2.0 * (x * v[1] - y * v[0])
    return [
        v[0] + w * tx + (y * tz - z * ty),
        v[1] + w * ty + (z * tx - x * tz),
        v[2] + w * tz + (x * ty - y * tx),
    ]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def add(a, b):
    return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]


def sub(a, b):
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def scale(a, s):
    return [a[0] * s, a[1] * s, a[2] * s]


def normalized_quat(q):
    n = math.sqrt(sum(c * c for c in q))
    if not n > 0.0 or not math.isfinite(n):
        raise ValueError("attitude quaternion has zero or non-finite norm")
    return [c / n for c in q]


def vec3(value, what):
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise ValueError(f"{what} must be a list of 3 numbers")
    out = [float(c) for c in value]
    if not all(math.isfinite(c) for c in out):
        raise ValueError(f"{what} must be finite")
    return out


# ---------------------------------------------------------------- keep-in walls


def subtract_rect(r, cut):
    """r minus cut for axis-aligned 2-D rectangles ((u0, v0), (u1, v1)); up to 4 pieces."""
    (u0, v0), (u1, v1) = r
    (c0, d0), (c1, d1) = cut
    if c0 >= u1 - EPS or c1 <= u0 + EPS or d0 >= v1 - EPS or d1 <= v0 + EPS:
        return [r]
    pieces = []
    if c0 > u0 + EPS:
        pieces.append(((u0, v0), (c0, v1)))
    if c1 < u1 - EPS:
        pieces.append(((c1, v0), (u1, v1)))
    mu0, mu1 = max(u0, c0), min(u1, c1)
    if d0 > v0 + EPS:
        pieces.append(((mu0, v0), (mu1, d0)))
    if d1 < v1 - EPS:
        pieces.append(((mu0, d1), (mu1, v1)))
    return pieces


def wall_slabs(boxes, thickness):
    """Static wall slabs that enclose the union of the keep-in (free-space) boxes.

    Each face of each box gets a slab of the given thickness just outside it, minus the
    parts where another box continues the free space (hatch passages, overlapping parts
    of a module). Returns a list of (centre, half_extents).
    """
    slabs = []
    for i, (lo, hi) in enumerate(boxes):
        for axis in range(3):
            u, v = [a for a in range(3) if a != axis]
            for side in (-1, 1):
                plane = hi[axis] if side > 0 else lo[axis]
                s_lo, s_hi = (plane, plane + thickness) if side > 0 else (plane - thickness, plane)
                rects = [((lo[u], lo[v]), (hi[u], hi[v]))]
                for j, (lo2, hi2) in enumerate(boxes):
                    if j == i or lo2[axis] >= s_hi - EPS or hi2[axis] <= s_lo + EPS:
                        continue
                    cut = ((lo2[u], lo2[v]), (hi2[u], hi2[v]))
                    rects = [piece for r in rects for piece in subtract_rect(r, cut)]
                for (a0, b0), (a1, b1) in rects:
                    if a1 - a0 <= EPS or b1 - b0 <= EPS:
                        continue
                    centre, half = [0.0] * 3, [0.0] * 3
                    centre[axis], half[axis] = 0.5 * (s_lo + s_hi), 0.5 * thickness
                    centre[u], half[u] = 0.5 * (a0 + a1), 0.5 * (a1 - a0)
                    centre[v], half[v] = 0.5 * (b0 + b1), 0.5 * (b1 - b0)
                    slabs.append((centre, half))
    return slabs


# ---------------------------------------------------------------- the bridge


class RequestError(Exception):
    """A request the bridge refuses; reported as {"ok": false, "error": kind}."""

    def __init__(self, kind, message):
        super().__init__(message)
        self.kind = kind


class Bridge:
    def __init__(self, pybullet):
        self.p = pybullet
        self.client = pybullet.connect(pybullet.DIRECT)
        self.body = None
        self.walls = []
        self.time_s = 0.0
        self.time_step = None
        self.max_substep = DEFAULT_MAX_SUBSTEP_S

    # -- requests

    def hello(self, _msg):
        try:
            from importlib.metadata import version

            pb_version = version("pybullet")
        except Exception:  # pragma: no cover - metadata missing in odd installs
            pb_version = "unknown (API %d)" % self.p.getAPIVersion()
        return {"protocol": PROTOCOL_VERSION, "pybullet": pb_version,
                "python": platform.python_version()}

    def configure(self, msg):
        p = self.p
        urdf = msg.get("urdf")
        if not isinstance(urdf, str) or not os.path.isfile(urdf):
            raise RequestError("bad_request", f"URDF file not found: {urdf!r}")
        nozzles = msg.get("nozzles") or {}
        positions = nozzles.get("positions_body_m")
        dirs = nozzles.get("force_dirs_body")
        if not isinstance(positions, list) or not isinstance(dirs, list) \
                or len(positions) != len(dirs) or not positions:
            raise RequestError("bad_request", "nozzles need equal-length positions_body_m "
                                              "and force_dirs_body lists")
        self.nozzle_pos = [vec3(r, "nozzle position") for r in positions]
        self.nozzle_dir = [vec3(d, "nozzle force direction") for d in dirs]
        self.max_substep = float(msg.get("max_substep_s", DEFAULT_MAX_SUBSTEP_S))
        if not self.max_substep > 0.0:
            raise RequestError("bad_request", "max_substep_s must be positive")

        p.resetSimulation()
        p.setGravity(0.0, 0.0, 0.0)
        self.time_step = None
        self.body = p.loadURDF(urdf, [0, 0, 0], [0, 0, 0, 1],
                               flags=p.URDF_USE_INERTIA_FROM_FILE)
        p.changeDynamics(self.body, -1, linearDamping=0.0, angularDamping=0.0,
                         activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING)
        info = p.getDynamicsInfo(self.body, -1)
        self.mass = info[0]
        self.com_local = list(info[3])  # inertial frame position in the base link frame
        self.inertial_orn = list(info[4])  # inertial frame orientation in the base frame
        self.inertial_conj = quat_conj(self.inertial_orn)
        self.nozzle_arm = [sub(r, self.com_local) for r in self.nozzle_pos]  # from the CoM

        boxes = []
        for w in msg.get("walls") or []:
            lo, hi = vec3(w["min_m"], "wall min_m"), vec3(w["max_m"], "wall max_m")
            boxes.append(([min(a, b) for a, b in zip(lo, hi)], [max(a, b) for a, b in zip(lo, hi)]))
        thickness = float(msg.get("wall_thickness_m", DEFAULT_WALL_THICKNESS_M))
        slabs = wall_slabs(boxes, thickness) if boxes else []
        self.walls = []
        # createCollisionShapeArray silently keeps only the first 16 shapes
        # (MAX_COMPOUND_COLLISION_SHAPES), so build one static body per 16 slabs.
        for k in range(0, len(slabs), COMPOUND_LIMIT):
            chunk = slabs[k:k + COMPOUND_LIMIT]
            shape = p.createCollisionShapeArray(
                shapeTypes=[p.GEOM_BOX] * len(chunk),
                halfExtents=[h for _, h in chunk],
                collisionFramePositions=[c for c, _ in chunk])
            self.walls.append(p.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=shape))
        self.time_s = 0.0
        return {"mass_kg": self.mass, "com_body_m": self.com_local,
                "inertia_diag_kg_m2": list(info[2]), "wall_slabs": len(slabs)}

    def reset(self, msg):
        self.need_body()
        s = msg.get("state")
        if not isinstance(s, dict):
            raise RequestError("bad_request", "reset needs a state object")
        t = float(s.get("time_s", 0.0))
        pos = vec3(s["position_iss_m"], "position_iss_m")
        q = s["attitude_xyzw"]
        if not isinstance(q, list) or len(q) != 4:
            raise RequestError("bad_request", "attitude_xyzw must be 4 numbers")
        q = normalized_quat([float(c) for c in q])
        vel = vec3(s["velocity_iss_m_s"], "velocity_iss_m_s")
        omega_body = vec3(s["omega_body_rad_s"], "omega_body_rad_s")

        com_world_offset = quat_rotate(q, self.com_local)
        omega_world = quat_rotate(q, omega_body)
        self.p.resetBasePositionAndOrientation(
            self.body, add(pos, com_world_offset), quat_mul(q, self.inertial_orn))
        self.p.resetBaseVelocity(self.body, add(vel, cross(omega_world, com_world_offset)),
                                 omega_world)
        self.time_s = t
        return {"state": self.state_dict()}

    def step(self, msg):
        self.need_body()
        thrusts = msg.get("thrusts_n")
        if not isinstance(thrusts, list) or len(thrusts) != len(self.nozzle_pos):
            raise RequestError("bad_request",
                               f"thrusts_n must be a list of {len(self.nozzle_pos)} numbers")
        thrusts = [float(t) for t in thrusts]
        dt = float(msg.get("dt_s", float("nan")))
        if not all(math.isfinite(t) for t in thrusts) or not (math.isfinite(dt) and dt > 0.0):
            raise RequestError("bad_request", "thrusts_n must be finite and dt_s positive")
        p = self.p
        substeps = max(1, math.ceil(dt / self.max_substep - 1e-9))
        h = dt / substeps
        if self.time_step != h:
            p.setTimeStep(h)
            self.time_step = h
        body_forces = self.equivalent_forces(thrusts)
        body, apply, world = self.body, p.applyExternalForce, p.WORLD_FRAME
        for _ in range(substeps):
            if body_forces:
                com, q = self.com_pose()
                for arm, f in body_forces:
                    apply(body, -1, quat_rotate(q, f), add(com, quat_rotate(q, arm)), world)
            p.stepSimulation()
        self.time_s += dt
        contacts = len(p.getContactPoints(bodyA=self.body)) if self.walls else 0
        return {"state": self.state_dict(), "substeps": substeps, "contacts": contacts}

    def state(self, _msg):
        self.need_body()
        return {"state": self.state_dict()}

    # -- helpers

    def equivalent_forces(self, thrusts):
        """At most two (arm, force) pairs, body frame, arms from the centre of mass, with the
        nozzles' net force and net torque about the CoM: the same wrench on the rigid body
        (Bullet sums external forces and their moments about the CoM), in 2 calls per
        substep, not 12.

        The net force F is split in halves at arms +a/2 and -a/2, with the couple f = tau x a
        added to one half and taken from the other, where a is a unit vector perpendicular
        to the net torque tau: (a/2) x (F/2 + f) + (-a/2) x (F/2 - f) = a x (tau x a) = tau.
        """
        fx = fy = fz = tx = ty = tz = 0.0
        for (ax, ay, az), (dx, dy, dz), t in zip(self.nozzle_arm, self.nozzle_dir, thrusts):
            if t == 0.0:
                continue
            gx, gy, gz = dx * t, dy * t, dz * t
            fx += gx
            fy += gy
            fz += gz
            tx += ay * gz - az * gy
            ty += az * gx - ax * gz
            tz += ax * gy - ay * gx
        force, torque = [fx, fy, fz], [tx, ty, tz]
        tau = math.sqrt(tx * tx + ty * ty + tz * tz)
        if tau == 0.0:
            return [([0.0, 0.0, 0.0], force)] if any(force) else []
        # a: the unit vector along the axis cross the torque's smallest component.
        axis = min(range(3), key=lambda i: abs(torque[i]))
        e = [0.0, 0.0, 0.0]
        e[axis] = 1.0
        a = cross(torque, e)
        n = math.sqrt(sum(x * x for x in a))
        a = scale(a, 1.0 / n)
        couple = cross(torque, a)
        half = scale(force, 0.5)
        return [(scale(a, 0.5), add(half, couple)), (scale(a, -0.5), sub(half, couple))]

    def need_body(self):
        if self.body is None:
            raise RequestError("not_configured", "send configure before reset/step/state")

    def com_pose(self):
        """CoM position and body->world quaternion (PyBullet reports the CoM frame)."""
        com, q_inertial = self.p.getBasePositionAndOrientation(self.body)
        return com, quat_mul(q_inertial, self.inertial_conj)

    def body_pose(self):
        """Body-origin position and body->world quaternion."""
        com, q = self.com_pose()
        return sub(list(com), quat_rotate(q, self.com_local)), q

    def state_dict(self):
        origin, q = self.body_pose()
        v_com, omega_world = self.p.getBaseVelocity(self.body)
        com_offset = quat_rotate(q, self.com_local)  # origin -> CoM, world frame
        vel = sub(list(v_com), cross(list(omega_world), com_offset))
        return {"time_s": self.time_s, "position_iss_m": origin, "attitude_xyzw": q,
                "velocity_iss_m_s": vel,
                "omega_body_rad_s": quat_rotate(quat_conj(q), list(omega_world))}


SPIN_S = 0.002  # how long request_lines polls for the next request before it sleeps


def request_lines(fd):
    """The request lines on fd, as str, until end of file.

    For up to SPIN_S after a reply the wait for the next request polls without sleeping;
    only then does it sleep in select(). The next step request comes some 60 microseconds
    after a reply, and on a small VM waking a sleeping process from the other core costs
    more than that (the Rust side polls the same way; see read_reply in
    src/adapters/pybullet.rs).
    """
    os.set_blocking(fd, False)
    pending = b""
    while True:
        while b"\n" in pending:
            line, pending = pending.split(b"\n", 1)
            yield line.decode("utf-8", "replace")
        spin_until = time.perf_counter() + SPIN_S
        while True:
            try:
                data = os.read(fd, 65536)
                break
            except BlockingIOError:
                if time.perf_counter() > spin_until:
                    select.select([fd], [], [])
        if not data:
            if pending:
                yield pending.decode("utf-8", "replace")
            return
        pending += data


def main():
    # Keep the real stdout for the protocol; everything else printed (PyBullet's C code
    # prints a build-time banner on import) goes to stderr.
    out = os.fdopen(os.dup(1), "w", buffering=1, encoding="utf-8")
    os.dup2(2, 1)
    sys.stdout = sys.stderr

    def send(obj):
        out.write(json.dumps(obj, allow_nan=False) + "\n")
        out.flush()

    try:
        import pybullet
    except Exception as exc:  # ImportError, or a broken binary/NumPy mismatch
        send({"ok": False, "error": "import",
              "message": f"cannot import pybullet with {sys.executable}: {exc!r}"})
        return 3

    # The bridge makes no reference cycles; the collector's passes over PyBullet's and the
    # JSON module's objects were a few per cent of every step.
    gc.disable()
    bridge = Bridge(pybullet)
    handlers = {"hello": bridge.hello, "configure": bridge.configure, "reset": bridge.reset,
                "step": bridge.step, "state": bridge.state}
    for line in request_lines(sys.stdin.fileno()):
        if not line.strip():
            continue
        try:
            msg = json.loads(line)
            if not isinstance(msg, dict):
                raise RequestError("bad_json", "a request must be a JSON object")
            cmd = msg.get("cmd")
            if cmd == "quit":
                send({"ok": True})
                return 0
            if cmd not in handlers:
                raise RequestError("unknown_command", f"unknown cmd {cmd!r}")
            reply = handlers[cmd](msg)
            reply["ok"] = True
            send(reply)
        except json.JSONDecodeError as exc:
            send({"ok": False, "error": "bad_json", "message": str(exc)})
        except RequestError as exc:
            send({"ok": False, "error": exc.kind, "message": str(exc)})
        except (KeyError, TypeError, ValueError) as exc:
            send({"ok": False, "error": "bad_request", "message": repr(exc)})
        except Exception as exc:  # a PyBullet error: report it, keep serving
            traceback.print_exc(file=sys.stderr)
            send({"ok": False, "error": "pybullet", "message": repr(exc)})
    return 0  # stdin closed: the Rust side went away


if __name__ == "__main__":
    sys.exit(main())
