"""The headless TESSE stand-in without ROS: a :class:`Simulator` to step, command and render.

The ROS node (``scripts/tesse_sim_node.py``) is a thin shell around this class; an
evaluation runner can drive it directly, deterministically::

    from visual_servoing_tesse.sim.simulator import Simulator
    sim = Simulator("big_cone_parking", seed=3)      # or a Track from sim.tracks.make_track
    k = sim.camera.k                                 # 3x3 intrinsics (what camera_info carries)
    while sim.time < 20.0:
        image = sim.render()                         # (H, W, 3) uint8, rgb8 (or bgr8)
    photo = sim.render_rgb()                     # the RGB camera (left_cam), rgb8
        speed, steer = my_controller(image)          # [m/s], [rad] positive left
        sim.set_command(speed, steer)                # stamped with sim.time
        sim.step(1.0 / 20)                           # physics in 0.01 s sub-steps
    gt = sim.ground_truth()                          # pose, cone in base_link_gt, lane error

Time is simulated seconds from ``start_time``; nothing here reads a wall clock, so
a run repeats exactly for the same track, seed and command sequence. The car brakes
to zero speed when no command came for ``VehicleSimParams.command_timeout`` (0.5 s)
of sim time, like a watchdog.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Union

import numpy as np

from visual_servoing_tesse import config
from visual_servoing_tesse.geometry.camera import CameraMount, PinholeCamera
from visual_servoing_tesse.geometry.pose import Pose2D
from visual_servoing_tesse.labels import LabelMap, load_labels
from visual_servoing_tesse.robot import ConeDims, Robot, VehicleParams, default_robot
from visual_servoing_tesse.sim.renderer import CameraParams, Renderer
from visual_servoing_tesse.sim.rgb_renderer import RgbCameraParams, RgbRenderer
from visual_servoing_tesse.sim.tracks import Track, make_track
from visual_servoing_tesse.sim.vehicle import (
    Vehicle, VehicleSimParams, VehicleState, slip_angle, yaw_rate)


@dataclass
class SimParams:
    """Timing and world settings of the simulator node (``sim:`` section of params/sim.yaml)."""
    image_rate: float = config.field(20.0, lo=0.1, hi=1000.0, unit="Hz")
    odom_rate: float = config.field(50.0, lo=0.1, hi=1000.0, unit="Hz")
    physics_rate: float = config.field(100.0, lo=10.0, hi=10000.0, unit="Hz")
    clock_rate: float = config.field(100.0, lo=1.0, hi=10000.0, unit="Hz",
                                     doc="/clock ticks per sim second (at most physics_rate)")
    rate_factor: float = config.field(1.0, lo=0.0, hi=1000.0, unit="-",
                                      doc="sim seconds per wall second; 0 = as fast as possible")
    seed: int = config.field(-1, lo=-1, hi=2**31 - 1, unit="-",
                             doc="-1: the track's named start; >= 0: a random start")
    csv_path: str = ""                 # mapping CSV; empty = labels.default_csv()
    raster_resolution: float = config.field(0.02, lo=0.005, hi=0.5, unit="m")
    start_time: float = config.field(1.0, lo=0.0, hi=1e9, unit="s")
    # The simulated cone: -1 = the robot's (params/robot.yaml, perception's prior); tests
    # draw another on purpose (sim/cone_height=0.45 ...): perception is not told.
    cone_height: float = config.field(-1.0, lo=-1.0, hi=5.0, unit="m", doc="-1: the robot's")
    cone_r_base: float = config.field(-1.0, lo=-1.0, hi=2.0, unit="m", doc="-1: the robot's")
    cone_r_top: float = config.field(-1.0, lo=-1.0, hi=2.0, unit="m", doc="-1: the robot's")

    def __post_init__(self):
        for name in ("cone_height", "cone_r_base", "cone_r_top"):
            value = getattr(self, name)
            if value != -1.0 and (value < 0.0 or value == 0.0 and name != "cone_r_top"):
                raise config.ConfigError(f"{name} = {value} m: -1 (the robot's cone) or a size "
                                         f"(> 0; cone_r_top >= 0)")

    def cone(self, robot_cone: ConeDims) -> ConeDims:
        """The simulated cone: ``robot_cone`` with the sizes these params set."""
        def pick(value: float, robot_value: float) -> float:
            return robot_value if value == -1.0 else value
        return ConeDims(pick(self.cone_height, robot_cone.height),
                        pick(self.cone_r_base, robot_cone.r_base),
                        pick(self.cone_r_top, robot_cone.r_top))


@dataclass
class RosParams:
    """Frame names and interface faults of the node (``ros:`` section of params/sim.yaml).
    Its topic names are the shared files' (params/params_tesse.yaml, params/topics.yaml:
    ``topics.Topics``); a ``ros/<topic key>=...`` node argument overrides one (fault tests)."""
    world_frame: str = "world"
    base_frame: str = "base_link_gt"
    camera_frame: str = "left_cam"
    # Faults of a real TESSE setup, for tests of the stack and of check_tesse.py:
    stamp_offset: float = config.field(0.0, lo=-1e6, hi=1e6, unit="s",
                                       doc="added to every header stamp (clock skew: -1.5 = "
                                           "stamps 1.5 s behind the nodes' clocks)")
    encoding_label: str = ""           # encoding written into Images ("" = the true one);
                                       # rgb8 data labelled bgr8 = a public bridge's bug


@dataclass(frozen=True)
class GroundTruth:
    """What scoring needs at one instant (all SI, radians)."""
    time: float                      # [s] sim time
    pose: Pose2D                     # base_link_gt in the world
    speed: float                     # [m/s]
    steer: float                     # [rad]
    cone_base: Optional[np.ndarray]  # (2,) cone centre in base_link_gt, None without a cone
    cross_track: Optional[float]     # [m] signed distance to the lane centre line (left > 0)
    along_track: Optional[float]     # [m] arc length of the nearest lane point


class Simulator:
    """A track, the car on it, the seg camera and the RGB camera. Not thread-safe: lock
    around it in a node. The RGB renderer is built on the first ``render_rgb`` call."""

    def __init__(self, track: Union[Track, str] = "big_cone_parking", *, seed: Optional[int] = None,
                 camera: Optional[CameraParams] = None, robot: Optional[Robot] = None,
                 vehicle: Optional[VehicleParams] = None, mount: Optional[CameraMount] = None,
                 vehicle_sim: Optional[VehicleSimParams] = None,
                 rgb_camera: Optional[RgbCameraParams] = None,
                 labels: Optional[LabelMap] = None, physics_rate: float = 100.0,
                 start_time: float = 0.0, raster_resolution: float = 0.02):
        """``robot`` (default params/robot.yaml) gives the car and the seg camera's mount;
        ``vehicle`` and ``mount`` replace those of the robot (another car, another mount)."""
        if isinstance(track, str):
            track = make_track(track, seed=seed, resolution=raster_resolution)
        self.track = track
        self.robot = robot or default_robot()
        self.camera_params = camera or CameraParams()
        self.vehicle_params = vehicle or self.robot.vehicle
        self.labels = labels or load_labels()
        self.renderer = Renderer(track.world, self.camera_params, self.labels,
                                 mount or self.robot.camera())
        self.camera = self.renderer.camera          # PinholeCamera: K, mount, projection
        self.rgb_camera_params = rgb_camera or RgbCameraParams()
        self.rgb_camera: PinholeCamera = \
            self.rgb_camera_params.camera_params(self.camera_params).pinhole(self.camera.mount)
        self._rgb_renderer: Optional[RgbRenderer] = None
        self.physics_dt = 1.0 / physics_rate
        self.start_time = float(start_time)
        st = track.start
        self.vehicle = Vehicle(self.vehicle_params, VehicleState(st.x, st.y, st.yaw),
                               vehicle_sim)
        self.time = self.start_time

    # --------------------------------------------------------------- state
    @property
    def state(self) -> VehicleState:
        return self.vehicle.state

    @property
    def pose(self) -> Pose2D:
        s = self.vehicle.state
        return Pose2D(s.x, s.y, s.yaw)

    @property
    def encoding(self) -> str:
        return self.camera_params.encoding

    def body_velocity(self) -> tuple:
        """(vx, vy, yaw rate) of base_link_gt in its own frame [m/s, m/s, rad/s]."""
        s, p = self.vehicle.state, self.vehicle_params
        beta = slip_angle(s.steer, p)
        return s.speed * math.cos(beta), s.speed * math.sin(beta), yaw_rate(s.speed, s.steer, p)

    def front_bumper_xy(self) -> np.ndarray:
        """World position of the front bumper's centre (``bumper_offset`` ahead of
        base_link_gt)."""
        return self.pose.to_world([[self.vehicle_params.bumper_offset, 0.0]])[0]

    # --------------------------------------------------------------- control
    def set_command(self, speed: float, steer: float, stamp: Optional[float] = None) -> None:
        """Drive command: ``speed`` [m/s] (negative = reverse), ``steer`` [rad] positive left,
        received at sim time ``stamp`` (default: now). It holds until the next command or
        until it is ``command_timeout`` old, then the car brakes to a stop."""
        self.vehicle.set_command(speed, steer, self.time if stamp is None else float(stamp))

    def step(self, dt: float) -> VehicleState:
        """Advance sim time by ``dt`` seconds (physics in sub-steps of at most 1/physics_rate)."""
        if dt < -1e-9:
            raise ValueError(f"cannot step back in time (dt = {dt})")
        dt = max(0.0, dt)   # float noise from callers' t_next - sim.time
        n = max(1, int(math.ceil(dt / self.physics_dt - 1e-9))) if dt > 0 else 0
        for _ in range(n):
            self.vehicle.step(dt / n, self.time)
            # Rounded to the nanosecond: stamps stay clean multiples of the step.
            self.time = round(self.time + dt / n, 9)
        return self.vehicle.state

    def reset(self, pose: Optional[Pose2D] = None) -> None:
        """Put the car back at rest at ``pose`` (default: the track's start); keeps the time."""
        p = pose or self.track.start
        self.vehicle.reset(VehicleState(p.x, p.y, p.yaw))

    # --------------------------------------------------------------- sensing
    def render(self) -> np.ndarray:
        """The seg-cam image now: (H, W, 3) uint8 in ``encoding`` (rgb8 by default)."""
        return self.renderer.render(self.pose)

    @property
    def rgb_renderer(self) -> RgbRenderer:
        """The RGB camera's renderer (built on first use: textures take a moment)."""
        if self._rgb_renderer is None:
            self._rgb_renderer = RgbRenderer(self.track.world, self.camera_params,
                                             self.rgb_camera_params, self.labels)
        return self._rgb_renderer

    def render_rgb(self) -> np.ndarray:
        """The RGB camera's image now: (H, W, 3) uint8 rgb8 at ``rgb_camera``'s size. Its
        sensor noise is keyed by the sim time (same seed, pose and time -> same bytes)."""
        return self.rgb_renderer.render(self.pose, frame=int(round(self.time * 1e3)))

    def render_labels(self) -> np.ndarray:
        """The label-index image now (see ``scene.L_*``)."""
        return self.renderer.render_labels(self.pose)

    def cone_in_base(self) -> Optional[np.ndarray]:
        """True cone centre on the ground in base_link_gt [m], or None on a track without one."""
        if self.track.world.cone_xy is None:
            return None
        return self.track.cone_in_base(self.pose)

    def ground_truth(self) -> GroundTruth:
        s = self.vehicle.state
        cte = ats = None
        if self.track.lane is not None:
            ats, cte = self.track.lane_coordinates((s.x, s.y))
        return GroundTruth(self.time, self.pose, s.speed, s.steer, self.cone_in_base(), cte, ats)
