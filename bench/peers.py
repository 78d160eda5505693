"""Peers in the same run, on the same frames: the pipeline a user would build instead of
brickfit, with the same segmentation (pip's cv2), the same 500-point sub-sampling, the same
model (brickfit.generate_model) and the same first guess (the true pose 2 cm / 10 degrees
off), each then starting from its own previous estimate:

- Open3D registration_icp, point-to-point;
- small_gicp ICP and GICP;
- numpy + scipy cKDTree ICP (Kabsch);

against brickfit's kf mode (its own prediction, region of interest and filter). One thread
for all. Per method: time per frame (numpy in, pose out) and ground-truth error, and the
ratio to brickfit kf.

    python bench/peers.py
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # before Open3D loads: one thread for every peer

import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Callable  # noqa: E402

import cv2  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
import brickfit  # noqa: E402
import common  # noqa: E402
from brickfit.sim.protocols import approach_sequence, detection_sequence  # noqa: E402

CAM = brickfit.CameraIntrinsics()
BRICK = brickfit.Brick.mbzirc("red")
MAX_POINTS, EROSION, MAX_DIST, MAX_ITER = 500, 2, 0.05, 50


def segment_cv2(rgb: np.ndarray, depth: np.ndarray) -> np.ndarray:
    """What a user would write: HSV, the two red ranges, the largest component, eroded,
    back-projected on a pixel grid of about MAX_POINTS points."""
    h = BRICK.hsv
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)
    mask = cv2.inRange(hsv, (h.hue_min, h.sat_min, h.val_min), (179, h.sat_max, h.val_max))
    mask |= cv2.inRange(hsv, (0, h.sat_min, h.val_min), (h.hue_max, h.sat_max, h.val_max))
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    if n < 2:
        return np.zeros((0, 3))
    best = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    comp = cv2.erode((labels == best).astype(np.uint8), None, iterations=EROSION)
    stride = max(1, int(np.ceil(np.sqrt(stats[best, cv2.CC_STAT_AREA] / MAX_POINTS))))
    v, u = np.nonzero(comp[::stride, ::stride])
    v, u = v * stride, u * stride
    z = depth[v, u].astype(np.float64)
    ok = np.isfinite(z) & (z >= 0.2) & (z <= 10.0)
    u, v, z = u[ok], v[ok], z[ok]
    return np.stack([(u - CAM.cx) * z / CAM.fx, (v - CAM.cy) * z / CAM.fy, z], axis=1)


def kabsch(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    mp, mq = p.mean(0), q.mean(0)
    U, _, Vt = np.linalg.svd((p - mp).T @ (q - mq))
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(Vt.T @ U.T))])
    R = Vt.T @ D @ U.T
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, mq - R @ mp
    return T


def icp_scipy(scene: np.ndarray, model: np.ndarray, T_bc: np.ndarray) -> np.ndarray:
    from scipy.spatial import cKDTree

    tree = cKDTree(model)
    T = T_bc.copy()
    for _ in range(MAX_ITER):
        p = scene @ T[:3, :3].T + T[:3, 3]
        d, idx = tree.query(p, distance_upper_bound=MAX_DIST)
        ok = np.isfinite(d)
        if ok.sum() < 3:
            break
        dT = kabsch(p[ok], model[idx[ok]])
        T = dT @ T
        if np.linalg.norm(dT[:3, 3]) < 1e-5 and np.arccos(np.clip((np.trace(dT[:3, :3]) - 1) / 2, -1, 1)) < 1e-5:
            break
    return T


def icp_open3d(scene, model, T_bc):
    import open3d as o3d

    reg = o3d.pipelines.registration
    src = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(scene))
    tgt = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(model))
    res = reg.registration_icp(src, tgt, MAX_DIST, T_bc, reg.TransformationEstimationPointToPoint(),
                               reg.ICPConvergenceCriteria(relative_fitness=1e-6, relative_rmse=1e-6,
                                                          max_iteration=MAX_ITER))
    return np.asarray(res.transformation)


def small_gicp_align(kind: str) -> Callable:
    def run(scene, model, T_bc):
        import small_gicp

        tgt = small_gicp.PointCloud(model)
        src = small_gicp.PointCloud(scene)
        tree = small_gicp.KdTree(tgt)
        if kind == "GICP":
            small_gicp.estimate_covariances(tgt, tree, num_neighbors=20)
            small_gicp.estimate_covariances(src, small_gicp.KdTree(src), num_neighbors=20)
        res = small_gicp.align(tgt, src, tree, T_bc, registration_type=kind, max_correspondence_distance=MAX_DIST,
                               num_threads=1, max_iterations=MAX_ITER)
        return np.asarray(res.T_target_source)
    return run


PEERS: dict[str, Callable] = {
    "open3d_icp": icp_open3d,
    "small_gicp_icp": small_gicp_align("ICP"),
    "small_gicp_gicp": small_gicp_align("GICP"),
    "scipy_ckdtree_icp": icp_scipy,
}


def first_guess(T_true: np.ndarray) -> np.ndarray:
    pose = brickfit.transform_to_pose(T_true)
    return brickfit.pose_to_transform(pose + [0.02, 0.0, 0.0, 0.0, np.radians(10.0), 0.0])


def run_peer(name: str, rendered: common.Rendered) -> list[dict]:
    register = PEERS[name]
    T_guess = first_guess(rendered.truths[0])
    out = []
    for k, (f, T_true) in enumerate(zip(rendered.frames, rendered.truths)):
        t0 = time.perf_counter()
        scene = segment_cv2(f.rgb, f.depth)
        t1 = time.perf_counter()
        model, _ = brickfit.generate_model(BRICK, T_guess)
        model = model.astype(np.float64)
        t2 = time.perf_counter()
        T_bc = register(scene, model, np.linalg.inv(T_guess))
        T_cb = np.linalg.inv(T_bc)
        t3 = time.perf_counter()
        c, a = common.pose_errors(T_cb, T_true)
        out.append({"frame": k, "valid": True, "reinitialized": k == 0, "wall_s": t3 - t0,
                    "segmentation_s": t1 - t0, "model_s": t2 - t1, "registration_s": t3 - t2,
                    "centre_error_m": c, "long_axis_error_rad": a, "rms_m": float("nan")})
        T_guess = T_cb  # a constant-position prediction: the last estimate
    return out


def main() -> None:
    sequences = {
        "static_1m_yaw30": common.render(detection_sequence(np.radians(30.0), frames=40, seed=31), "static"),
        "approach_2m_to_0.6m": common.render(approach_sequence(seed=32), "approach"),
    }
    results = {}
    for seq_name, rendered in sequences.items():
        rows = {}
        kf = common.track(rendered, "kf")
        rows["brickfit_kf"] = {**common.summarise(kf), "stage_median_s": {
            s: float(np.median([r["times_s"][s] for r in kf if not r["reinitialized"]]))
            for s in ("segmentation", "model", "icp", "filter")}}
        for name in PEERS:
            recs = run_peer(name, rendered)
            rows[name] = {**common.summarise(recs), "stage_median_s": {
                s: float(np.median([r[s + "_s"] for r in recs[1:]])) for s in ("segmentation", "model", "registration")}}
        base = rows["brickfit_kf"]["median_wall_s"]
        print(f"\n{seq_name} ({len(rendered.frames)} frames): median per frame, first frame excluded")
        print(f"{'method':>20} {'ms/frame':>9} {'est/s':>7} {'x slower than kf':>17} {'centre mm':>10} {'p90 mm':>7} {'axis deg':>9}")
        for name, r in rows.items():
            r["ratio_to_brickfit_kf"] = r["median_wall_s"] / base
            print(f"{name:>20} {r['median_wall_s'] * 1e3:9.2f} {r['estimates_per_s']:7.0f} {r['ratio_to_brickfit_kf']:17.2f} "
                  f"{r['median_centre_error_m'] * 1e3:10.2f} {r['p90_centre_error_m'] * 1e3:7.2f} "
                  f"{np.degrees(r['median_long_axis_error_rad']):9.2f}", flush=True)
        results[seq_name] = rows
    common.write_json("peers.json", {"sequences": results})


if __name__ == "__main__":
    main()
