"""Peers in the same run, on the same frames, measured like for like in two ways.

(a) **Registration alone**: every method registers the same points (brickfit's segmentation,
    500-point sub-sample) from the same guess (the truth moved 2 cm and turned 5 degrees, a
    seeded random direction per frame) to the same model (brickfit.generate_model at the
    guess); only the registration is timed:
    - brickfit ICP (PCL's, face-grid correspondences: the thesis's registration),
    - brickfit ICP + refinement (against the box and the colour outline: brickfit's default),
    - Open3D registration_icp point-to-point, small_gicp ICP and GICP, numpy + scipy cKDTree ICP.
(b) **The whole tracker**: every method starts from the same initialisation (brickfit's init
    on the first frame) and searches the same kind of region (its own last estimate's
    projected box grown by 30 % + 12 px, brickfit's rule), segmenting it with pip's cv2 (HSV,
    largest component, erosion, the same sub-sampling) and registering from its last estimate;
    brickfit kf runs as it is (its filter's prediction, region and refinement). Timed per
    frame, numpy in, pose out.

Sequences: a static brick 1 m ahead (yaw 30 deg), the thesis's approach (2 m to 0.6 m), and a
swaying broadside approach (sway_sequence, yaw 90 deg, 2.4 m to 1.2 m), 640x480, one thread.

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
from brickfit.sim.protocols import approach_sequence, detection_sequence, sway_sequence  # noqa: E402

CAM = brickfit.CameraIntrinsics()
BRICK = brickfit.Brick.mbzirc("red")
MAX_POINTS, EROSION, MAX_DIST, MAX_ITER = 500, 2, 0.05, 50


def segment_cv2(rgb: np.ndarray, depth: np.ndarray) -> np.ndarray:
    """What a user would write: HSV, the two red ranges, the largest component, eroded,
    back-projected on a pixel grid of about MAX_POINTS points."""
    return segment_cv2_offset(rgb, depth, 0, 0)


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


def segment_cv2_roi(rgb: np.ndarray, depth: np.ndarray, roi: tuple[int, int, int, int] | None) -> np.ndarray:
    """segment_cv2 within a region (x, y, w, h); the whole frame if None or empty of the brick."""
    if roi is not None:
        x, y, w, h = roi
        pts = segment_cv2_offset(rgb[y:y + h, x:x + w], depth[y:y + h, x:x + w], x, y)
        if len(pts):
            return pts
    return segment_cv2(rgb, depth)


def segment_cv2_offset(rgb: np.ndarray, depth: np.ndarray, x0: int, y0: int) -> np.ndarray:
    """segment_cv2 on a crop whose top-left pixel is (x0, y0) of the full image."""
    h = BRICK.hsv
    hsv = cv2.cvtColor(np.ascontiguousarray(rgb), cv2.COLOR_RGB2HSV)
    mask = cv2.inRange(hsv, (h.hue_min, h.sat_min, h.val_min), (179, h.sat_max, h.val_max))
    mask |= cv2.inRange(hsv, (0, h.sat_min, h.val_min), (h.hue_max, h.sat_max, h.val_max))
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    if n < 2 or stats[1:, cv2.CC_STAT_AREA].max() < 50:
        return np.zeros((0, 3))
    best = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    comp = cv2.erode((labels == best).astype(np.uint8), None, iterations=EROSION)
    stride = max(1, int(np.ceil(np.sqrt(stats[best, cv2.CC_STAT_AREA] / MAX_POINTS))))
    v, u = np.nonzero(comp[::stride, ::stride])
    v, u = v * stride, u * stride
    z = depth[v, u].astype(np.float64)
    ok = np.isfinite(z) & (z >= 0.2) & (z <= 10.0)
    u, v, z = u[ok] + x0, v[ok] + y0, z[ok]
    return np.stack([(u - CAM.cx) * z / CAM.fx, (v - CAM.cy) * z / CAM.fy, z], axis=1)


def predicted_roi(T_camera_brick: np.ndarray) -> tuple[int, int, int, int] | None:
    """brickfit's region rule (TrackerConfig.roi_margin, roi_margin_pixels) for a pose."""
    cfg = brickfit.TrackerConfig()
    u, v, z = common.box_corners_px(CAM, BRICK, T_camera_brick)
    if np.any(z < cfg.min_corner_depth):
        return None
    mu = cfg.roi_margin * (u.max() - u.min()) + cfg.roi_margin_pixels
    mv = cfg.roi_margin * (v.max() - v.min()) + cfg.roi_margin_pixels
    x0, y0 = max(0, int(np.floor(u.min() - mu))), max(0, int(np.floor(v.min() - mv)))
    x1, y1 = min(CAM.width, int(np.ceil(u.max() + mu))), min(CAM.height, int(np.ceil(v.max() + mv)))
    return (x0, y0, x1 - x0, y1 - y0) if x1 > x0 and y1 > y0 else None


def perturbed(T_true: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """The truth moved 2 cm and turned 5 degrees, in random directions."""
    d = rng.standard_normal(3)
    axis = rng.standard_normal(3)
    T = T_true.copy()
    T[:3, :3] = common.rotation(axis, np.radians(5.0)) @ T_true[:3, :3]
    T[:3, 3] += 0.02 * d / np.linalg.norm(d)
    return T


def errors(T_est: np.ndarray, T_true: np.ndarray) -> dict[str, float]:
    d = T_true[:3, :3].T @ (T_est[:3, 3] - T_true[:3, 3])
    return {"centre_error_m": float(np.linalg.norm(d)), "along_length_m": float(abs(d[0])),
            "long_axis_error_rad": brickfit.long_axis_error(T_est, T_true)}


def brickfit_icp(scene, model, T_guess, outline):
    # The tracker's own step: its model (generated at the guess, timed here too) and face grids.
    return brickfit.icp_to_brick(scene.astype(np.float32), BRICK, T_guess).T_camera_brick


def brickfit_icp_refined(scene, model, T_guess, outline):
    T = brickfit_icp(scene, model, T_guess, outline)
    r = brickfit.refine_pose(scene.astype(np.float32), outline, BRICK, CAM, T)
    return r.T_camera_brick if r.ok else T


def peer_registration(register: Callable) -> Callable:
    def run(scene, model, T_guess, outline):
        return np.linalg.inv(register(scene.astype(np.float64), model.astype(np.float64), np.linalg.inv(T_guess)))
    return run


REGISTRATIONS: dict[str, Callable] = {
    "brickfit_icp (thesis)": brickfit_icp,
    "brickfit_icp+refine": brickfit_icp_refined,
    **{name: peer_registration(f) for name, f in PEERS.items()},
}


def summarise(recs: list[dict]) -> dict:
    wall = np.array([r["wall_s"] for r in recs])
    c = np.array([r["centre_error_m"] for r in recs])
    return {"frames": len(recs), "median_wall_s": float(np.median(wall)), "estimates_per_s": float(1 / np.median(wall)),
            "median_centre_error_m": float(np.median(c)), "p95_centre_error_m": float(np.percentile(c, 95)),
            "max_centre_error_m": float(c.max()),
            "max_along_length_m": float(max(r["along_length_m"] for r in recs)),
            "median_long_axis_error_rad": float(np.median([r["long_axis_error_rad"] for r in recs]))}


def registration_alone(rendered: common.Rendered, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    cases = []
    for f, T_true in zip(rendered.frames, rendered.truths):
        seg = brickfit.segment(f.rgb, BRICK, f.depth, CAM)
        if not seg.found or len(seg.points) < 30:
            continue
        T_guess = perturbed(T_true, rng)
        model, _ = brickfit.generate_model(BRICK, T_guess)
        cases.append((seg.points, seg.outline, model, T_guess, T_true))
    rows = {}
    for name, register in REGISTRATIONS.items():
        recs = []
        for scene, outline, model, T_guess, T_true in cases:
            t0 = time.perf_counter()
            T = register(scene, model, T_guess, outline)
            recs.append({"wall_s": time.perf_counter() - t0, **errors(T, T_true)})
        rows[name] = summarise(recs)
    return rows


def whole_tracker_peer(name: str, rendered: common.Rendered, T_init: np.ndarray) -> list[dict]:
    register = PEERS[name]
    T_est = T_init
    out = []
    for k, (f, T_true) in enumerate(zip(rendered.frames, rendered.truths)):
        t0 = time.perf_counter()
        scene = segment_cv2_roi(f.rgb, f.depth, predicted_roi(T_est) if k else None)
        if len(scene) >= 30:
            model, _ = brickfit.generate_model(BRICK, T_est)
            T_est = np.linalg.inv(register(scene, model.astype(np.float64), np.linalg.inv(T_est)))
        out.append({"wall_s": time.perf_counter() - t0, **errors(T_est, T_true)})
    return out


def whole_tracker(rendered: common.Rendered) -> dict:
    init = brickfit.Tracker(CAM, BRICK, mode="init")
    f0 = rendered.frames[0]
    est = init.update(f0.rgb, f0.depth, f0.T_world_camera, f0.stamp)
    if not est.valid:
        raise RuntimeError(f"the initialisation failed on the first frame: {est.status}")
    rows = {}
    tracker = brickfit.Tracker(CAM, BRICK, mode="kf")
    recs = []
    for f, T_true in zip(rendered.frames, rendered.truths):
        t0 = time.perf_counter()
        e = tracker.update(f.rgb, f.depth, f.T_world_camera, f.stamp)
        wall = time.perf_counter() - t0
        if e.valid:
            recs.append({"wall_s": wall, **errors(e.pose, T_true)})
    rows["brickfit_kf"] = summarise(recs[1:])
    rows["brickfit_kf"]["valid_frames"] = len(recs)
    for name in PEERS:
        rows[name] = summarise(whole_tracker_peer(name, rendered, est.pose)[1:])
    return rows


def main() -> None:
    sequences = {
        "static_1m_yaw30": common.render(detection_sequence(np.radians(30.0), frames=40, seed=31), "static"),
        "approach_2m_to_0.6m": common.render(approach_sequence(seed=32), "approach"),
        "sway_broadside_2.4m_to_1.2m": common.render(sway_sequence(np.radians(90.0), start=2.4, end=1.2, seed=33),
                                                     "sway"),
    }
    results: dict = {"registration_alone": {}, "whole_tracker": {}}
    for part, fn in (("registration_alone", lambda r, i: registration_alone(r, 40 + i)),
                     ("whole_tracker", lambda r, i: whole_tracker(r))):
        for i, (seq_name, rendered) in enumerate(sequences.items()):
            rows = fn(rendered, i)
            base = rows["brickfit_icp+refine" if part == "registration_alone" else "brickfit_kf"]["median_wall_s"]
            print(f"\n{part}: {seq_name} ({len(rendered.frames)} frames)")
            print(f"{'method':>24} {'ms':>7} {'est/s':>7} {'x brickfit':>10} {'centre mm':>10} {'p95 mm':>7} "
                  f"{'max mm':>7} {'along-length max mm':>20} {'axis deg':>9}")
            for name, r in rows.items():
                r["ratio_to_brickfit"] = r["median_wall_s"] / base
                print(f"{name:>24} {r['median_wall_s'] * 1e3:7.2f} {r['estimates_per_s']:7.0f} {r['ratio_to_brickfit']:10.2f} "
                      f"{r['median_centre_error_m'] * 1e3:10.2f} {r['p95_centre_error_m'] * 1e3:7.2f} "
                      f"{r['max_centre_error_m'] * 1e3:7.2f} {r['max_along_length_m'] * 1e3:20.2f} "
                      f"{np.degrees(r['median_long_axis_error_rad']):9.2f}", flush=True)
            results[part][seq_name] = rows
    common.write_json("peers.json", results)


if __name__ == "__main__":
    main()
