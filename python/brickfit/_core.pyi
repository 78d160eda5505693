"""
brickfit C++ core (private; import brickfit instead)
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['Brick', 'COLOURS', 'CameraIntrinsics', 'ColourComponent', 'ColourLabeller', 'Estimate', 'HsvRange', 'INFEASIBLE', 'IcpConfig', 'IcpResult', 'KalmanConfig', 'KalmanFilter', 'MAX_COORDINATE', 'MODES', 'ModelConfig', 'MultiTargetConfig', 'MultiTargetTracker', 'PartFitConfig', 'RefineConfig', 'RefineResult', 'SegmentationResult', 'Segmenter', 'Tracker', 'TrackerConfig', 'apply_depth_noise', 'boxes_overlap', 'brick_count', 'default_T_world_camera', 'face_support', 'fit_parts', 'generate_model', 'icp', 'icp_to_brick', 'incidence_angle', 'initial_pose', 'initial_yaw', 'linear_sum_assignment', 'long_axis_angle', 'mahalanobis3', 'pose_to_transform', 'refine_pose', 'silhouette', 'split_footprint', 'thin_by_area', 'transform_to_pose', 'view_angle']
class CameraIntrinsics:
    def __init__(self, fx: typing.SupportsFloat | typing.SupportsIndex = 525.0, fy: typing.SupportsFloat | typing.SupportsIndex = 525.0, cx: typing.SupportsFloat | typing.SupportsIndex = 319.5, cy: typing.SupportsFloat | typing.SupportsIndex = 239.5, width: typing.SupportsInt | typing.SupportsIndex = 640, height: typing.SupportsInt | typing.SupportsIndex = 480) -> None:
        """
        A pinhole camera in OpenCV's optical frame (x right, y down, z forward), pixels.
        """
    def __repr__(self) -> str:
        ...
    @property
    def cx(self) -> float:
        ...
    @property
    def cy(self) -> float:
        ...
    @property
    def fx(self) -> float:
        ...
    @property
    def fy(self) -> float:
        ...
    @property
    def height(self) -> int:
        ...
    @property
    def width(self) -> int:
        ...
class HsvRange:
    def __init__(self, hue_min: typing.SupportsInt | typing.SupportsIndex, hue_max: typing.SupportsInt | typing.SupportsIndex, sat_min: typing.SupportsInt | typing.SupportsIndex = 120, sat_max: typing.SupportsInt | typing.SupportsIndex = 255, val_min: typing.SupportsInt | typing.SupportsIndex = 50, val_max: typing.SupportsInt | typing.SupportsIndex = 255) -> None:
        """
        A window in OpenCV's 8-bit HSV (H in [0, 180), S, V in [0, 255]); hue_min > hue_max wraps around 0.
        """
    def __repr__(self) -> str:
        ...
    @property
    def hue_max(self) -> int:
        ...
    @property
    def hue_min(self) -> int:
        ...
    @property
    def sat_max(self) -> int:
        ...
    @property
    def sat_min(self) -> int:
        ...
    @property
    def val_max(self) -> int:
        ...
    @property
    def val_min(self) -> int:
        ...
    @property
    def wraps(self) -> bool:
        ...
class Brick:
    @staticmethod
    def mbzirc(colour: str) -> Brick:
        """
        The MBZIRC 2020 brick of that colour: 'red', 'green', 'blue' or 'orange'.
        """
    def __init__(self, name: str, length: typing.SupportsFloat | typing.SupportsIndex, width: typing.SupportsFloat | typing.SupportsIndex, height: typing.SupportsFloat | typing.SupportsIndex, mass: typing.SupportsFloat | typing.SupportsIndex, hsv: HsvRange) -> None:
        """
        A brick: sizes in metres (brick frame: x length, y width, z height), kg.
        """
    def __repr__(self) -> str:
        ...
    @property
    def height(self) -> float:
        ...
    @property
    def hsv(self) -> HsvRange:
        ...
    @property
    def length(self) -> float:
        ...
    @property
    def mass(self) -> float:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def width(self) -> float:
        ...
class ModelConfig:
    """
    Model generation options (eq. 1-2)
    """
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def base_interval(self) -> float:
        ...
    @base_interval.setter
    def base_interval(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def grazing_angle(self) -> float:
        ...
    @grazing_angle.setter
    def grazing_angle(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_points(self) -> int:
        ...
    @max_points.setter
    def max_points(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class IcpConfig:
    """
    PCL ICP options
    """
    use_face_grids: bool
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def euclidean_fitness_epsilon(self) -> float:
        ...
    @euclidean_fitness_epsilon.setter
    def euclidean_fitness_epsilon(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def fused(self) -> bool:
        """
        With the face grids: brickfit's own loop of PCL's point-to-point ICP (the same steps, so the same poses, without its per-iteration copies); False: PCL's IterativeClosestPoint
        """
    @fused.setter
    def fused(self, arg0: bool) -> None:
        ...
    @property
    def max_correspondence_distance(self) -> float:
        ...
    @max_correspondence_distance.setter
    def max_correspondence_distance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_iterations(self) -> int:
        ...
    @max_iterations.setter
    def max_iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def transformation_epsilon(self) -> float:
        ...
    @transformation_epsilon.setter
    def transformation_epsilon(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class RefineConfig:
    """
    Refinement against the box and the silhouette (refine.hpp)
    """
    enabled: bool
    use_silhouette: bool
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def cost_tolerance(self) -> float:
        ...
    @cost_tolerance.setter
    def cost_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def depth_sigma_a(self) -> float:
        ...
    @depth_sigma_a.setter
    def depth_sigma_a(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def depth_sigma_b(self) -> float:
        ...
    @depth_sigma_b.setter
    def depth_sigma_b(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def huber(self) -> float:
        ...
    @huber.setter
    def huber(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def inlier_distance(self) -> float:
        ...
    @inlier_distance.setter
    def inlier_distance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_distance(self) -> float:
        ...
    @max_distance.setter
    def max_distance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_edge_points(self) -> int:
        ...
    @max_edge_points.setter
    def max_edge_points(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_iterations(self) -> int:
        ...
    @max_iterations.setter
    def max_iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def pixel_sigma(self) -> float:
        ...
    @pixel_sigma.setter
    def pixel_sigma(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def step_tolerance(self) -> float:
        ...
    @step_tolerance.setter
    def step_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class KalmanConfig:
    """
    Kalman filter options (eq. 5-6)
    """
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def outlier_angle(self) -> float:
        ...
    @outlier_angle.setter
    def outlier_angle(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def p0(self) -> typing.Annotated[list[float], "FixedSize(12)"]:
        ...
    @p0.setter
    def p0(self, arg0: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(12)"]) -> None:
        ...
    @property
    def q(self) -> typing.Annotated[list[float], "FixedSize(12)"]:
        ...
    @q.setter
    def q(self, arg0: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(12)"]) -> None:
        ...
    @property
    def r(self) -> typing.Annotated[list[float], "FixedSize(6)"]:
        ...
    @r.setter
    def r(self, arg0: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(6)"]) -> None:
        ...
    @property
    def reference_interval(self) -> float:
        ...
    @reference_interval.setter
    def reference_interval(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class TrackerConfig:
    """
    Tracker options
    """
    icp: IcpConfig
    kalman: KalmanConfig
    measurement_noise_from_fit: bool
    mode: str
    model: ModelConfig
    refine: RefineConfig
    reject_truncated: bool
    single_guess: typing.Any
    world_frame_filter: bool
    yaw_hypotheses: bool
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def colour_table(self) -> bool:
        """
        True (default): classify colours by a lookup table over all RGB colours (built once); False: convert the region to HSV each frame. The same pixels either way.
        """
    @colour_table.setter
    def colour_table(self, arg0: bool) -> None:
        ...
    @property
    def frame_interval(self) -> float:
        ...
    @frame_interval.setter
    def frame_interval(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def mask_erosion(self) -> int:
        ...
    @mask_erosion.setter
    def mask_erosion(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_depth(self) -> float:
        ...
    @max_depth.setter
    def max_depth(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_points(self) -> int:
        ...
    @max_points.setter
    def max_points(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_rms(self) -> float:
        ...
    @max_rms.setter
    def max_rms(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_silhouette_offset(self) -> float:
        ...
    @max_silhouette_offset.setter
    def max_silhouette_offset(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def measurement_noise_floor(self) -> typing.Annotated[list[float], "FixedSize(6)"]:
        ...
    @measurement_noise_floor.setter
    def measurement_noise_floor(self, arg0: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(6)"]) -> None:
        ...
    @property
    def min_corner_depth(self) -> float:
        ...
    @min_corner_depth.setter
    def min_corner_depth(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_depth(self) -> float:
        ...
    @min_depth.setter
    def min_depth(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_inlier_ratio(self) -> float:
        ...
    @min_inlier_ratio.setter
    def min_inlier_ratio(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_pixels(self) -> int:
        ...
    @min_pixels.setter
    def min_pixels(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def min_points(self) -> int:
        ...
    @min_points.setter
    def min_points(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def min_silhouette_iou(self) -> float:
        ...
    @min_silhouette_iou.setter
    def min_silhouette_iou(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_silhouette_offset_pixels(self) -> int:
        ...
    @min_silhouette_offset_pixels.setter
    def min_silhouette_offset_pixels(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def model_reuse_angle(self) -> float:
        ...
    @model_reuse_angle.setter
    def model_reuse_angle(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def roi_margin(self) -> float:
        ...
    @roi_margin.setter
    def roi_margin(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def roi_margin_pixels(self) -> int:
        ...
    @roi_margin_pixels.setter
    def roi_margin_pixels(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def segmentation_budget(self) -> int:
        """
        Pixels classified per searched region (default 4096): a grid whose step grows with the region, edges refined at full resolution; 0: every pixel (the thesis's way)
        """
    @segmentation_budget.setter
    def segmentation_budget(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def thesis_thresholds(self) -> bool:
        """
        True: segment with the brick's HSV window as it is (value >= its val_min); False (default): its hue and saturation window with value >= value_floor only
        """
    @thesis_thresholds.setter
    def thesis_thresholds(self, arg0: bool) -> None:
        ...
    @property
    def value_floor(self) -> int:
        """
        0-255: the sensor's noise floor (default 20)
        """
    @value_floor.setter
    def value_floor(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class SegmentationResult:
    def __repr__(self) -> str:
        ...
    @property
    def bbox(self) -> tuple[int, int, int, int]:
        ...
    @property
    def found(self) -> bool:
        ...
    @property
    def pixel_count(self) -> int:
        ...
class Segmenter:
    def __init__(self, budget: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
        """
        budget: pixels classified per searched region (TrackerConfig.segmentation_budget); 0 (default): every pixel
        """
    def back_project(self, depth: typing.Any, camera: CameraIntrinsics, max_points: typing.SupportsInt | typing.SupportsIndex = 320, min_depth: typing.SupportsFloat | typing.SupportsIndex = 0.20000000298023224, max_depth: typing.SupportsFloat | typing.SupportsIndex = 10.0) -> numpy.typing.NDArray[numpy.float32]:
        """
        The last component's pixels with depth, as (N, 3) float32 points in the camera frame (metres).
        """
    def clipped_by_region(self) -> bool:
        """
        True when the last component touches a border of the searched region that is not the image's.
        """
    def mask(self, height: typing.SupportsInt | typing.SupportsIndex, width: typing.SupportsInt | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.bool]:
        ...
    def outline(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        The last component's outline pixels (filled, before erosion) as (N, 2) float32 (u, v), without those on the image's or the searched region's border.
        """
    def segment(self, rgb: typing.Any, hsv: HsvRange, roi: typing.Any = None, min_pixels: typing.SupportsInt | typing.SupportsIndex = 50, erosion: typing.SupportsInt | typing.SupportsIndex = 2) -> SegmentationResult:
        """
        HSV threshold, largest connected component (holes filled), then `erosion` pixels off its border.
        """
    @property
    def budget(self) -> int:
        ...
class IcpResult:
    def __repr__(self) -> str:
        ...
    @property
    def T_camera_brick(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def converged(self) -> bool:
        ...
    @property
    def inlier_ratio(self) -> float:
        ...
    @property
    def iterations(self) -> int:
        ...
    @property
    def rms(self) -> float:
        ...
class RefineResult:
    def __repr__(self) -> str:
        ...
    @property
    def T_camera_brick(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def converged(self) -> bool:
        ...
    @property
    def covariance(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (6, 6), brick frame, [x y z rx ry rz] (m, rad)
        """
    @property
    def depth_only_sigma(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def depth_points(self) -> int:
        ...
    @property
    def depth_rms(self) -> float:
        ...
    @property
    def edge_points(self) -> int:
        ...
    @property
    def edge_rms(self) -> float:
        ...
    @property
    def inlier_ratio(self) -> float:
        ...
    @property
    def inlier_rms(self) -> float:
        ...
    @property
    def iterations(self) -> int:
        ...
    @property
    def ok(self) -> bool:
        ...
class KalmanFilter:
    def __init__(self, config: KalmanConfig = ...) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def innovation(self, measured: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def predict(self, dt: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def reset(self, pose: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    def update(self, measured: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> bool:
        ...
    @property
    def covariance(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def initialized(self) -> bool:
        ...
    @property
    def pose(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def state(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class Estimate:
    def __repr__(self) -> str:
        ...
    @property
    def bbox(self) -> tuple:
        ...
    @property
    def classified_pixels(self) -> int:
        ...
    @property
    def covariance(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def depth_only_sigma(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (6,) standard deviations depth alone would give (brick frame): its weak axes
        """
    @property
    def edge_rms(self) -> float:
        ...
    @property
    def icp_converged(self) -> bool:
        ...
    @property
    def inlier_ratio(self) -> float:
        ...
    @property
    def iterations(self) -> int:
        ...
    @property
    def observation_rejected(self) -> bool:
        ...
    @property
    def outline_points(self) -> int:
        ...
    @property
    def pixel_count(self) -> int:
        ...
    @property
    def point_count(self) -> int:
        ...
    @property
    def pose(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def pose_covariance(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (6, 6) covariance of the fit in the brick frame, [x y z rx ry rz] (m, rad); zeros without the refinement
        """
    @property
    def pose_fit(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        T_camera_brick of this frame's fit (ICP, then the refinement), before the filter
        """
    @property
    def pose_icp(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def pose_world(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        T_world_brick, when update() was given T_world_camera (else the identity)
        """
    @property
    def refine_iterations(self) -> int:
        ...
    @property
    def refined(self) -> bool:
        ...
    @property
    def region_clipped(self) -> bool:
        ...
    @property
    def reinitialized(self) -> bool:
        ...
    @property
    def rms(self) -> float:
        ...
    @property
    def roi(self) -> tuple:
        ...
    @property
    def silhouette_iou(self) -> float:
        ...
    @property
    def silhouette_offset(self) -> int:
        ...
    @property
    def state(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def status(self) -> str:
        """
        ok, no_brick, truncated, too_few_points, fit_rejected or not_converged
        """
    @property
    def times(self) -> dict:
        ...
    @property
    def truncated(self) -> bool:
        ...
    @property
    def used_roi(self) -> bool:
        ...
    @property
    def valid(self) -> bool:
        ...
    @property
    def view_angle(self) -> float:
        ...
    @property
    def world_filter(self) -> bool:
        ...
class Tracker:
    def __init__(self, camera: CameraIntrinsics, brick: Brick, config: TrackerConfig = ...) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def mask(self) -> numpy.typing.NDArray[numpy.bool]:
        ...
    def model_points(self) -> numpy.typing.NDArray[numpy.float32]:
        ...
    def reset(self) -> None:
        ...
    def scene_points(self) -> numpy.typing.NDArray[numpy.float32]:
        ...
    def thesis_rms(self, depth: typing.Any) -> float:
        """
        eq. (12) in the thesis's direction for the last valid fit (metres, NaN without one): every point of the model generated at the fitted pose to its closest point among all the (eroded) component's pixels back-projected from depth (the last frame's). On demand, a few ms.
        """
    def update(self, rgb: typing.Any, depth: typing.Any, T_world_camera: typing.Any = None, stamp: typing.Any = None) -> Estimate:
        ...
    @property
    def brick(self) -> Brick:
        ...
    @property
    def camera(self) -> CameraIntrinsics:
        ...
    @property
    def config(self) -> TrackerConfig:
        """
        A copy of the configuration in use (changing it changes nothing).
        """
class PartFitConfig:
    """
    The parts' fits' settings (part_fit.hpp; MultiConfig's)
    """
    refine: RefineConfig
    def __init__(self) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def max_fit_points(self) -> int:
        ...
    @max_fit_points.setter
    def max_fit_points(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_position_sigma(self) -> float:
        ...
    @max_position_sigma.setter
    def max_position_sigma(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_yaw_sigma(self) -> float:
        ...
    @max_yaw_sigma.setter
    def max_yaw_sigma(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_inlier_ratio(self) -> float:
        ...
    @min_inlier_ratio.setter
    def min_inlier_ratio(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_points(self) -> int:
        ...
    @min_points.setter
    def min_points(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def step(self) -> int:
        ...
    @step.setter
    def step(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class ColourComponent:
    def __repr__(self) -> str:
        ...
    @property
    def bbox(self) -> tuple[int, int, int, int]:
        """
        (x, y, width, height) in full-image pixels
        """
    @property
    def colour(self) -> int:
        """
        index of its colour in the labeller's windows
        """
    @property
    def samples(self) -> int:
        """
        grid samples in the component
        """
class ColourLabeller:
    def __init__(self, windows: collections.abc.Sequence[HsvRange]) -> None:
        """
        One HSV window per colour (at most 8); where they overlap the first wins.
        """
    def codes(self) -> numpy.typing.NDArray[numpy.uint8]:
        """
        The last label()'s grid of colour codes: (rows, cols) uint8, 0 none, c + 1 colour c.
        """
    def label(self, rgb: typing.Any, step: typing.SupportsInt | typing.SupportsIndex = 2, min_samples: typing.SupportsInt | typing.SupportsIndex = 20) -> list[ColourComponent]:
        """
        Classifies the pixels of a grid of pitch `step` into the colours, labels every colour's connected components (8-connected on the grid) and returns those of at least `min_samples` samples, largest first.
        """
    def points(self, component: typing.SupportsInt | typing.SupportsIndex, depth: typing.Any, camera: CameraIntrinsics, min_depth: typing.SupportsFloat | typing.SupportsIndex = 0.30000001192092896, max_depth: typing.SupportsFloat | typing.SupportsIndex = 6.0, depth_jump: typing.SupportsFloat | typing.SupportsIndex = 0.05000000074505806, depth_jump_per_m2: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> tuple[numpy.typing.NDArray[numpy.float32], numpy.typing.NDArray[numpy.bool], numpy.typing.NDArray[numpy.int32], numpy.typing.NDArray[numpy.float32]]:
        """
        The component's samples with a valid depth: (N, 3) float32 points (camera frame, metres), (N,) bool interior (its four grid neighbours in the component, the depth's second differences across it within depth_jump + depth_jump_per_m2 z^2), (N,) int32 pixel index v * W + u, (N, 3) float32 normals (camera frame, towards the camera; zero where none was taken: border samples, and interior ones within 3 samples of the component's edge or across a depth edge).
        """
    @property
    def colours(self) -> int:
        ...
    @property
    def step(self) -> int:
        ...
class MultiTargetConfig:
    """
    The multi-target tracker's settings (multi_target.hpp; MultiConfig's)
    """
    static_motion: bool
    def __init__(self) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def birth_frames(self) -> int:
        ...
    @birth_frames.setter
    def birth_frames(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def coast_s(self) -> float:
        ...
    @coast_s.setter
    def coast_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def fuse_gate(self) -> float:
        ...
    @fuse_gate.setter
    def fuse_gate(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gate(self) -> float:
        ...
    @gate.setter
    def gate(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gate_floor(self) -> float:
        ...
    @gate_floor.setter
    def gate_floor(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_position_sigma(self) -> float:
        ...
    @max_position_sigma.setter
    def max_position_sigma(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_yaw_sigma(self) -> float:
        ...
    @max_yaw_sigma.setter
    def max_yaw_sigma(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def occluded_below(self) -> float:
        ...
    @occluded_below.setter
    def occluded_below(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def process_noise(self) -> float:
        ...
    @process_noise.setter
    def process_noise(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def reinit_after(self) -> int:
        ...
    @reinit_after.setter
    def reinit_after(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def yaw_gate(self) -> float:
        ...
    @yaw_gate.setter
    def yaw_gate(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class MultiTargetTracker:
    """
    The association, filters, births and coasting of brickfit.MultiTracker (multi_target.hpp)
    """
    def __init__(self, sizes: collections.abc.Sequence[typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(3)"]], config: MultiTargetConfig) -> None:
        ...
    def __len__(self) -> int:
        ...
    def associate(self, colours: typing.Any, T_world_brick: typing.Any, covariance: typing.Any, constrained: typing.Any, in_image_fraction: typing.Any, visible_fraction: typing.Any, stamp: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        This frame's detections (K of them: colour indices, (K, 4, 4) poses, (K, 6, 6) brick-frame covariances, flags and fractions) associated, fused, born and merged.
        """
    def predict(self, dt: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def prior_yaws(self) -> list[list[float]]:
        ...
    def report(self, T_world_camera: typing.Any) -> list:
        """
        The confirmed tracks, sorted by id: (id, colour, valid, T_camera_brick, T_world_brick, covariance, status, visible_fraction, age, detection index or -1).
        """
    def reset(self) -> None:
        ...
def apply_depth_noise(depth: typing.Any, fx: typing.SupportsFloat | typing.SupportsIndex, fy: typing.SupportsFloat | typing.SupportsIndex, cx: typing.SupportsFloat | typing.SupportsIndex, cy: typing.SupportsFloat | typing.SupportsIndex, shift_u: typing.Any, shift_v: typing.Any, axial_draws: typing.Any, baseline: typing.SupportsFloat | typing.SupportsIndex, disparity_step: typing.SupportsFloat | typing.SupportsIndex, min_range: typing.SupportsFloat | typing.SupportsIndex, max_range: typing.SupportsFloat | typing.SupportsIndex, max_incidence: typing.SupportsFloat | typing.SupportsIndex, lateral: bool, axial: bool, quantise: bool) -> numpy.typing.NDArray[numpy.float32]:
    """
    The Kinect-like noisy depth (float32, 0 = no data) of a float64 depth image; the draws (standard normal, the depth's shape) for the parts the model uses, None for the others.
    """
def boxes_overlap(T_a: typing.Any, T_b: typing.Any, brick: Brick, share: typing.SupportsFloat | typing.SupportsIndex = 0.25) -> bool:
    """
    Whether two boxes of the brick's size overlap by more than `share` of a footprint (each measured in the other's frame, the larger taken).
    """
def brick_count(extent: typing.SupportsFloat | typing.SupportsIndex, size: typing.SupportsFloat | typing.SupportsIndex, cut: bool = False) -> int:
    """
    Bricks of `size` along a side `extent` long: the nearest whole number; along a side cut by the image's border, every brick it shows more than 0.15 of.
    """
def default_T_world_camera(pitch: typing.SupportsFloat | typing.SupportsIndex = 0.7853981633974483) -> numpy.typing.NDArray[numpy.float64]:
    ...
def face_support(T_world_box: typing.Any, size: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(3)"], points_world: typing.Any, normals_world: typing.Any, eye_world: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(3)"]) -> tuple[bool, bool]:
    """
    Whether the box's vertical face that looks at the eye, along its x and along its y, was seen (part_fit.hpp).
    """
def fit_parts(points_camera: typing.Any, weights: typing.Any, scale: typing.SupportsFloat | typing.SupportsIndex, inner: typing.Any, points_world: typing.Any, normals_world: typing.Any, parts: collections.abc.Sequence, brick: Brick, camera: CameraIntrinsics, T_world_camera: typing.Any, config: PartFitConfig) -> list:
    """
    Each part of one colour's points fitted as bricks (part_fit.hpp, docs/multi_tracking.md). points_camera (N, 3) and weights (N,): every sample kept and the grid samples each stands for; scale: every sample's weight over the interior ones'; inner (M,): the interior samples; points_world, normals_world (M, 3): theirs in the world; parts: (part, long_u1 or None, covered), part the fields (indices into inner, layer, yaw90, origin, extents, long_u1, m, n, cut). Per part a list of (T_world_brick, T_camera_brick, covariance (6, 6), points, visible_fraction, in_image_fraction, inlier_ratio, constrained).
    """
def generate_model(brick: Brick, T_camera_brick: typing.Any, config: ModelConfig = ...) -> tuple[numpy.typing.NDArray[numpy.float32], dict]:
    ...
def icp(scene_camera: typing.Any, model_brick: typing.Any, T_camera_brick_guess: typing.Any, config: IcpConfig = ...) -> IcpResult:
    ...
def icp_to_brick(scene_camera: typing.Any, brick: Brick, T_camera_brick_guess: typing.Any, model_config: ModelConfig = ..., config: IcpConfig = ...) -> IcpResult:
    """
    The tracker's registration step: the model generated at the guess (eq. 1-2), with its face grids for the correspondences, and ICP from the guess.
    """
def incidence_angle(depth: typing.Any, fx: typing.SupportsFloat | typing.SupportsIndex, fy: typing.SupportsFloat | typing.SupportsIndex, cx: typing.SupportsFloat | typing.SupportsIndex, cy: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    """
    Each pixel's angle (rad) between its ray and the surface normal (float64 depth, 0 = none).
    """
def initial_pose(points_camera: typing.Any, R_world_camera: typing.Any, yaw: typing.SupportsFloat | typing.SupportsIndex, brick: Brick, model: ModelConfig = ...) -> numpy.typing.NDArray[numpy.float64]:
    ...
def initial_yaw(points_camera: typing.Any, R_world_camera: typing.Any) -> float:
    ...
def linear_sum_assignment(cost: typing.Any) -> list[tuple[int, int]]:
    """
    The pairs (row, column) of least total cost, each row and column used at most once; pairs whose cost is INFEASIBLE or more are left out. Sorted by row.
    """
def long_axis_angle(R_a: typing.Any, R_b: typing.Any) -> float:
    ...
def mahalanobis3(S: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"], r: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> float:
    """
    r' S^-1 r for a symmetric positive definite 3x3 S; inf when S is not positive definite.
    """
def pose_to_transform(pose: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> numpy.typing.NDArray[numpy.float64]:
    ...
def refine_pose(scene_camera: typing.Any, outline_px: typing.Any, brick: Brick, camera: CameraIntrinsics, T_camera_brick_guess: typing.Any, config: RefineConfig = ...) -> RefineResult:
    """
    The registered pose refined against the exact box (the points) and the colour outline (pixels).
    """
def silhouette(camera: CameraIntrinsics, brick: Brick, T_camera_brick: typing.Any) -> tuple[float, float]:
    """
    The brick's projected area in pixels (the convex hull of its corners) and the share of it inside the image; (0, 0) when a corner is within 5 cm of the camera's plane or behind it.
    """
def split_footprint(points_world: typing.Any, normals_world: typing.Any, brick: Brick, eroded: typing.SupportsFloat | typing.SupportsIndex = 0.0, gap: typing.SupportsFloat | typing.SupportsIndex = 0.02, at_border: typing.Any = None, eye_world: typing.Any = None, row_step: typing.SupportsFloat | typing.SupportsIndex = 0.0, cut_steps: bool = True) -> list:
    """
    One colour's points (world frame, z up) split by layer, by gaps on the ground, by cuts where a part that is no rectangle steps (cut_steps) and by the brick's footprint (docs/multi_tracking.md): per part (indices, layer, yaw90, origin (2), extents (2), long_u1, m, n, ambiguous, cost_u1_less_u2, cut (4)). row_step is used only with eye_world.
    """
def thin_by_area(z: typing.Any, count: typing.SupportsInt | typing.SupportsIndex) -> tuple[numpy.typing.NDArray[numpy.int64], numpy.typing.NDArray[numpy.float64]]:
    """
    About `count` of a component's samples, each kept in proportion to the area it stands for (z^2), and how many samples each stands for (step / z^2, at least 1): (indices, weights).
    """
def transform_to_pose(T_camera_brick: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
    ...
def view_angle(T_camera_brick: typing.Any) -> float:
    ...
COLOURS: tuple = ('red', 'green', 'blue', 'orange')
INFEASIBLE: float = 1000000000.0
MAX_COORDINATE: float = 100000.0
MODES: tuple = ('single', 'init', 'kf')
__version__: str = '0.1.0'
