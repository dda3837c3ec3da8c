"""bhadyn beside Exudyn on the same rod: wall time and the trajectory at 1.0 m from the bit.

Both codes simulate bhadyn's built-in ``lab-rig`` (2 m PMMA rod, 5 mm, in an 8 mm horizontal
tube; top clamped on the axis and driven clockwise seen from the surface, bit pinned on the
axis; weight in -y; a penalty wall with regularised Coulomb friction at every node) at the same
rpm, friction coefficient, mesh and time step, each in turn in the same single-worker process
pool, and print a Markdown table: wall seconds, simulated seconds per wall second, and mean
position and peak-to-peak range of the centre at ``--position`` m from the bit over the same
window. Both start from rest at bhadyn's static sag on the wall (bhadyn's static solve, mapped
onto Exudyn's nodes as initial coordinates), the drive spinning up over ``--ramp`` s.

    pip install ".[bench]"
    python benchmarks/peers/run_peers.py            # 0.2 s start-up + 0.3 s window

The Exudyn model (see README.md beside this file): ObjectBeamGeometricallyExact (3D,
Simo-Reissner, two-node) between NodeRigidBodyEP nodes at bhadyn's node positions; the rod's
EA, GJ, EI, shear stiffness, ρA and section inertia; βK as the sectional damping matrix (it acts
on strain rates in the section frame, i.e. turning with the rod, as bhadyn's internal damping);
the wall, the friction, αM damping and the weight as per-node Python user-function loads with
the same law as ``bhadyn.physics.contact``; generalised-α (ρ∞ 0.8) at fixed dt.

Exudyn's axes: X along the rod from the bit (bhadyn z), Y = bhadyn x, Z = bhadyn y (a cyclic
permutation, so both frames are right-handed and the drive turns about -X).
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import datetime
import math
import os
import platform
import sys
import time
from typing import Any

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

MODEL = "lab-rig"


def overrides(cfg: dict[str, Any]) -> list[str]:
    """bhadyn model overrides shared by both codes."""
    return [
        f"operation.rpm={cfg['rpm']}",
        f"wellbore.friction={cfg['mu']}",
        f"solver.dt={cfg['dt']}",
        "solver.error_tolerance=off",  # fixed steps, as Exudyn's
        f"operation.ramp_time={cfg['ramp']}",
        f"numerics.elements={cfg['elements']}",
        f"solver.output_interval={cfg['output']}",
    ]


# --------------------------------------------------------------------------------------- bhadyn
def run_bhadyn(cfg: dict[str, Any]) -> dict[str, Any]:
    """Simulate with bhadyn; returns wall times and the trajectory at cfg['position']."""
    import bhadyn

    t0 = time.perf_counter()
    model = bhadyn.load_model(MODEL, overrides(cfg))
    sol = bhadyn.simulate(model, duration=cfg["startup"] + cfg["duration"])
    wall = time.perf_counter() - t0
    t, x, y = sol.trajectory(cfg["position"])
    st = sol.stats
    return {
        "code": "bhadyn",
        "version": bhadyn.__version__,
        "wall_s": wall,
        "wall_dynamic_s": st.wall_time_s,
        "status": sol.status.name,
        "t": np.asarray(t),
        "x": np.asarray(x),
        "y": np.asarray(y),
        "note": f"{st.steps} steps, {st.newton_iterations} Newton it., "
        f"{st.factorisations} LU, {st.rejected_steps} rejected",
        "n_node": int(sol.s.size),
    }


# --------------------------------------------------------------------------------------- Exudyn
def build_exudyn(cfg: dict[str, Any]) -> dict[str, Any]:
    """The lab rig as an Exudyn multibody system; returns the pieces the run needs."""
    import exudyn as exu
    from exudyn.itemInterface import (
        CoordinateConstraint,
        GenericJoint,
        LoadForceVector,
        LoadTorqueVector,
        MarkerNodeCoordinate,
        MarkerNodeRigid,
        NodePointGround,
        NodeRigidBodyEP,
        NodeRigidBodyRxyz,
        ObjectBeamGeometricallyExact,
        ObjectRigidBody,
        SensorNode,
    )
    from exudyn.rigidBodyUtilities import (
        RotationMatrix2EulerParameters,
        RotationVector2RotationMatrix,
    )

    import bhadyn
    from bhadyn.model.mesh import build_mesh
    from bhadyn.solve.transient.drive import Drive

    model = bhadyn.load_model(MODEL, overrides(cfg))
    mesh = build_mesh(model)
    s = np.asarray(mesh.s, dtype=float)
    n = s.size
    wb = model.wellbore
    dmp = model.damping
    drive = Drive(speed=model.operation.rpm * 2.0 * math.pi / 60.0, ramp=model.operation.ramp_time)

    # section (the rig's rod is uniform: bit and collar share the 5 mm PMMA section)
    E = float(mesh.youngs_modulus[0])
    G = float(mesh.shear_modulus[0])
    nu = float(mesh.poisson_ratio[0])
    rho = float(mesh.density[0])
    A = float(mesh.area[0])
    I = float(mesh.second_moment[0])
    J = float(mesh.polar_moment[0])
    kappa = 6.0 * (1.0 + nu) / (7.0 + 6.0 * nu)  # Cowper, solid circle
    stiff = np.diag([E * A, kappa * G * A, kappa * G * A, G * J, E * I, E * I])
    sec = exu.BeamSection()
    sec.stiffnessMatrix = stiff
    sec.dampingMatrix = dmp.beta * stiff if dmp.internal else 0.0 * stiff
    sec.massPerLength = rho * A
    sec.inertia = rho * np.diag([J, I, I])

    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ep0 = [1.0, 0.0, 0.0, 0.0]
    # initial state: bhadyn's static sag (node-major [ux, uy, uz, θx, θy, θz]), in Exudyn axes
    q_st = np.asarray(bhadyn.solve_static(model).q, dtype=float).reshape(n, 6)
    nodes = []
    for si, qi in zip(s, q_st, strict=True):
        rotvec = np.array([qi[5], qi[3], qi[4]])
        ep = RotationMatrix2EulerParameters(RotationVector2RotationMatrix(rotvec))
        init = [qi[2], qi[0], qi[1]] + list(np.asarray(ep) - np.asarray(ep0))
        nodes.append(
            mbs.AddNode(
                NodeRigidBodyEP(
                    referenceCoordinates=[float(si), 0.0, 0.0] + ep0, initialCoordinates=init
                )
            )
        )
    for e in range(n - 1):
        mbs.AddObject(
            ObjectBeamGeometricallyExact(
                nodeNumbers=[nodes[e], nodes[e + 1]], length=float(s[e + 1] - s[e]), sectionData=sec
            )
        )

    nGround = mbs.AddNode(NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    mGc = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=nGround, coordinate=0))

    # bit: pinned on the tube axis (Y, Z held), axially and in rotation free
    for c in (1, 2):
        mb = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=nodes[0], coordinate=c))
        mbs.AddObject(CoordinateConstraint(markerNumbers=[mGc, mb]))

    # top: clamped to a driver whose rotation about X is prescribed, phi(t) = bhadyn's Drive
    nDrv = mbs.AddNode(
        NodeRigidBodyRxyz(referenceCoordinates=[float(s[-1]), 0.0, 0.0, 0.0, 0.0, 0.0])
    )
    mbs.AddObject(
        ObjectRigidBody(mass=1e-6, inertia=[1e-12, 1e-12, 1e-12, 0.0, 0.0, 0.0], nodeNumber=nDrv)
    )
    for c in range(6):
        md = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=nDrv, coordinate=c))
        if c == 3:
            mbs.AddObject(
                CoordinateConstraint(
                    markerNumbers=[mGc, md],
                    offsetUserFunction=lambda mbs_, t, itemNumber, lOffset: drive.angle(t),
                )
            )
        else:
            mbs.AddObject(CoordinateConstraint(markerNumbers=[mGc, md]))
    mDrvR = mbs.AddMarker(MarkerNodeRigid(nodeNumber=nDrv))
    mTopR = mbs.AddMarker(MarkerNodeRigid(nodeNumber=nodes[-1]))
    mbs.AddObject(GenericJoint(markerNumbers=[mDrvR, mTopR], constrainedAxes=[1] * 6))

    # per-node loads: weight, alpha*M (lumped, relative to the drive), wall contact + friction
    trib = np.asarray(mesh.tributary_length, dtype=float)
    w_b = float(mesh.buoyed_weight[0])  # N/m, lateral (horizontal well)
    m_node = rho * A * trib
    jx_node = rho * J * trib
    jy_node = rho * I * trib
    alpha = float(dmp.alpha)
    k_c = wb.contact_stiffness * trib
    c_c = wb.contact_damping * trib
    clearance = (wb.diameter - np.asarray(mesh.contact_diameter)) / 2.0
    radius = np.asarray(mesh.contact_diameter) / 2.0
    mu = float(wb.friction)
    v_eps = float(wb.friction_velocity)
    POS = exu.OutputVariableType.Position
    VEL = exu.OutputVariableType.Velocity
    ANG = exu.OutputVariableType.AngularVelocity
    counter = {"calls": 0}

    def wall(i: int) -> tuple[list[float], list[float]]:
        """(force, torque) of wall, friction and alpha-damping on node i, Exudyn axes."""
        counter["calls"] += 1
        nd = nodes[i]
        p = mbs.GetNodeOutput(nd, POS)
        v = mbs.GetNodeOutput(nd, VEL)
        w = mbs.GetNodeOutput(nd, ANG)
        # bhadyn axes: x = Y, y = Z, z = X
        ux, uy = p[1], p[2]
        vx, vy, vz = v[1], v[2], v[0]
        wz = w[0]
        fx = -alpha * m_node[i] * vx
        fy = -alpha * m_node[i] * vy - w_b * trib[i]
        fz = -alpha * m_node[i] * vz
        mz = -alpha * jx_node[i] * (wz - drive.rate(mbs.systemData.GetTime()))
        mx = -alpha * jy_node[i] * w[1]
        my = -alpha * jy_node[i] * w[2]
        if 0 < i < n - 1:
            r = math.hypot(ux, uy)
            delta = r - clearance[i]
            if delta > 0.0:
                nx, ny = ux / r, uy / r
                rdot = vx * nx + vy * ny
                fn = k_c[i] * delta + c_c[i] * rdot
                if fn > 0.0:
                    tx, ty = -ny, nx
                    vt = vx * tx + vy * ty + radius[i] * wz
                    va = vz
                    S = math.sqrt(vt * vt + va * va + v_eps * v_eps)
                    ft = -mu * fn * vt / S
                    fa = -mu * fn * va / S
                    fx += -fn * nx + ft * tx
                    fy += -fn * ny + ft * ty
                    fz += fa
                    mz += radius[i] * ft
        return [fz, fx, fy], [mz, mx, my]

    for i in range(n):
        mr = mbs.AddMarker(MarkerNodeRigid(nodeNumber=nodes[i]))
        mbs.AddLoad(
            LoadForceVector(
                markerNumber=mr,
                loadVector=[0.0, 0.0, 0.0],
                loadVectorUserFunction=lambda mbs_, t, lv, i=i: wall(i)[0],
            )
        )
        mbs.AddLoad(
            LoadTorqueVector(
                markerNumber=mr,
                loadVector=[0.0, 0.0, 0.0],
                loadVectorUserFunction=lambda mbs_, t, lv, i=i: wall(i)[1],
            )
        )

    i_meas = int(np.argmin(np.abs(s - cfg["position"])))
    sens = mbs.AddSensor(
        SensorNode(
            nodeNumber=nodes[i_meas], outputVariableType=POS, storeInternal=True, writeToFile=False
        )
    )
    sensRot = mbs.AddSensor(
        SensorNode(
            nodeNumber=nodes[-1],
            outputVariableType=exu.OutputVariableType.Rotation,
            storeInternal=True,
            writeToFile=False,
        )
    )
    mbs.Assemble()
    return {
        "exu": exu,
        "sc": sc,
        "mbs": mbs,
        "sens": sens,
        "sensRot": sensRot,
        "s_meas": float(s[i_meas]),
        "n_node": n,
        "counter": counter,
        "drive": drive,
    }


def exudyn_settings(exu: Any, cfg: dict[str, Any], t_end: float) -> Any:
    ss = exu.SimulationSettings()
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    ss.parallel.numberOfThreads = 1
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = cfg["output"]
    ss.timeIntegration.verboseMode = 0
    ti = ss.timeIntegration
    ti.endTime = t_end
    ti.numberOfSteps = int(round(t_end / cfg["dt"]))
    ti.adaptiveStep = False
    ti.generalizedAlpha.spectralRadius = 0.8
    ti.generalizedAlpha.computeInitialAccelerations = True
    ti.computeLoadsJacobian = 2  # numerical d(loads)/dq and d(loads)/dq_t
    ti.newton.useModifiedNewton = True
    ti.newton.relativeTolerance = 1e-6
    ti.newton.absoluteTolerance = 1e-8
    return ss


def run_exudyn(cfg: dict[str, Any]) -> dict[str, Any]:
    """Simulate with Exudyn; returns wall times and the trajectory at cfg['position']."""
    t0 = time.perf_counter()
    b = build_exudyn(cfg)
    exu, mbs = b["exu"], b["mbs"]
    t_end = cfg["startup"] + cfg["duration"]
    ss = exudyn_settings(exu, cfg, t_end)
    # Start from bhadyn's static sag on the wall (set as the nodes' initial coordinates in
    # build_exudyn), at rest, phi(0) = 0. Exudyn's own static solver does not converge on
    # this penalty wall (see README.md), so both codes start from the same state.
    t1 = time.perf_counter()
    ok = mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    t2 = time.perf_counter()
    data = mbs.GetSensorStoredData(b["sens"])
    rot = mbs.GetSensorStoredData(b["sensRot"])
    t = data[:, 0]
    # bhadyn axes: x = Y, y = Z
    x, y = data[:, 2], data[:, 3]
    try:
        it = mbs.sys["dynamicSolver"].it
    except Exception:  # noqa: BLE001 - solver statistics are optional
        it = None
    note = f"{int(ss.timeIntegration.numberOfSteps)} steps, {b['counter']['calls']} load calls"
    if it is not None:
        note += f", {it.newtonStepsCount} Newton it., {it.newtonJacobiCount} Jacobians"
    return {
        "code": "Exudyn",
        "version": exu.__version__,
        "wall_s": time.perf_counter() - t0,
        "wall_dynamic_s": t2 - t1,
        "status": "SUCCESS" if ok in (True, None) else str(ok),
        "t": t,
        "x": x,
        "y": y,
        "note": note,
        "n_node": b["n_node"],
        "top_rot_end": rot[-1, 1:].tolist(),
        "drive_end": math.remainder(b["drive"].angle(t_end), 2.0 * math.pi),
    }


# --------------------------------------------------------------------------------------- table
def window_metrics(res: dict[str, Any], cfg: dict[str, Any]) -> dict[str, float]:
    from bhadyn.analysis import trajectory_metrics

    t, x, y = res["t"], res["x"], res["y"]
    keep = t >= cfg["startup"] - 1e-9
    m = trajectory_metrics(t[keep], x[keep], y[keep], clearance=0.0015, rpm=cfg["rpm"])
    return {
        "x_mean": m.x_mean_mm,
        "y_mean": m.y_mean_mm,
        "x_range": m.x_range_mm,
        "y_range": m.y_range_mm,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--duration", type=float, default=0.3, help="measured window, s (default 0.3)")
    ap.add_argument(
        "--startup", type=float, default=0.2, help="start-up before the window, s (0.2)"
    )
    ap.add_argument("--ramp", type=float, default=0.1, help="drive spin-up ramp, s (0.1)")
    ap.add_argument("--rpm", type=float, default=300.0)
    ap.add_argument("--mu", type=float, default=0.2)
    ap.add_argument("--elements", type=int, default=100)
    ap.add_argument("--dt", type=float, default=1e-4)
    ap.add_argument("--output", type=float, default=0.002, help="output interval, s")
    ap.add_argument("--position", type=float, default=1.0, help="m from the bit")
    ap.add_argument("--only", choices=["bhadyn", "exudyn"], default=None)
    args = ap.parse_args(argv)
    cfg = vars(args)

    runners = {"bhadyn": run_bhadyn, "exudyn": run_exudyn}
    names = [args.only] if args.only else ["bhadyn", "exudyn"]
    results = []
    with cf.ProcessPoolExecutor(max_workers=1) as pool:
        for name in names:  # each in turn, in the same kind of worker process
            results.append(pool.submit(runners[name], cfg).result())

    T = args.startup + args.duration
    print(
        f"lab-rig, {args.rpm:g} r/min, mu {args.mu:g}, {args.elements} elements "
        f"({results[0]['n_node']} nodes), dt {args.dt:g} s, ramp {args.ramp:g} s; "
        f"{T:g} s simulated from bhadyn's static sag, window {args.startup:g}-{T:g} s, "
        f"position {args.position:g} m from the bit"
    )
    print(
        f"Python {platform.python_version()}, NumPy {np.__version__}, {platform.machine()}, "
        f"{os.cpu_count()} CPUs, {datetime.date.today().isoformat()}\n"
    )
    print(
        "| code | version | wall s | of which time stepping s | simulated s / wall s | "
        "mean x mm | mean y mm | x range mm | y range mm | status |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    mets = []
    for r in results:
        m = window_metrics(r, cfg)
        mets.append(m)
        print(
            f"| {r['code']} | {r['version']} | {r['wall_s']:.2f} | {r['wall_dynamic_s']:.2f} | "
            f"{T / r['wall_s']:.4f} | {m['x_mean']:.4f} | {m['y_mean']:.4f} | {m['x_range']:.4f} | "
            f"{m['y_range']:.4f} | {r['status']} |"
        )
    if len(results) == 2:
        a, b = mets
        ratio = results[1]["wall_s"] / results[0]["wall_s"]
        ratio_dyn = results[1]["wall_dynamic_s"] / results[0]["wall_dynamic_s"]
        print(
            f"| difference (Exudyn − bhadyn) | | {ratio:.1f}× | {ratio_dyn:.1f}× | | "
            f"{b['x_mean'] - a['x_mean']:+.4f} | {b['y_mean'] - a['y_mean']:+.4f} | "
            f"{b['x_range'] - a['x_range']:+.4f} | {b['y_range'] - a['y_range']:+.4f} | |"
        )
    print()
    for r in results:
        print(f"- {r['code']}: {r['note']}")
        if "top_rot_end" in r:
            print(
                f"  check of the drive: top rotation about X at the end "
                f"{r['top_rot_end'][0]:.4f} rad, prescribed {r['drive_end']:.4f} rad (mod 2π)"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
