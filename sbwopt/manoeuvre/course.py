"""Course geometry: the ISO 3888-1 double lane change and a highway lane change.

A course is a sequence of lanes (straight corridors with a centre and a width)
separated by free sections.  x runs along the road from the entrance of the
first lane, y to the left (the sign of a positive handwheel angle).

ISO 3888-1 (thesis Table 3; ISO 3888-1:1999): sections of 15/30/25/25/15/15 m,
lane widths 1.1·w + 0.25 (section 1), 1.2·w + 0.25 (section 3) and
1.3·w + 0.25 (sections 5 and 6) for a vehicle of width w, and a lateral offset
of 3.5 m to the left for section 3.  The offset is read as the distance between
the right-hand (same-side) boundaries of lanes 1 and 3, so the centreline shift
is ``offset + (w₃ − w₁)/2`` (3.585 m for w = 1.694 m); lanes 5–6 share their
right-hand boundary with lane 1 (as in Project Chrono's ISO 3888 helper).
Other readings exist (a centreline shift of 3.5 m in the MathWorks example);
pass a different ``offset_m`` to reproduce them.

The highway lane change (thesis s3.1.1: the 97 km/h runs were driven on a
state highway, not on the ISO course) goes into the adjacent lane on the left
and back, with lanes 3.66 m (12 ft) wide.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ManoeuvreError

__all__ = [
    "Lane",
    "Course",
    "iso3888_1_course",
    "highway_lane_change_course",
    "ISO3888_SECTION_LENGTHS_M",
    "US_LANE_WIDTH_M",
]

#: section lengths of ISO 3888-1, m
ISO3888_SECTION_LENGTHS_M = (15.0, 30.0, 25.0, 25.0, 15.0, 15.0)
#: a 12 ft highway lane, m
US_LANE_WIDTH_M = 3.66


@dataclass(frozen=True)
class Lane:
    """A straight corridor of the course.

    Attributes
    ----------
    name : str
        Label (e.g. ``"section 3"``).
    x_start_m, x_end_m : float
        Extent along the road, m.
    centre_m : float
        Lateral position of the centreline, m (left positive).
    width_m : float
        Corridor width between its boundaries (cones), m.
    """

    name: str
    x_start_m: float
    x_end_m: float
    centre_m: float
    width_m: float

    @property
    def left_m(self) -> float:
        """Lateral position of the left boundary, m."""
        return self.centre_m + 0.5 * self.width_m

    @property
    def right_m(self) -> float:
        """Lateral position of the right boundary, m."""
        return self.centre_m - 0.5 * self.width_m


def _min_jerk(s: np.ndarray) -> np.ndarray:
    """Quintic rest-to-rest blend 10s³ − 15s⁴ + 6s⁵ on s ∈ [0, 1] (clipped outside)."""
    s = np.clip(s, 0.0, 1.0)
    return s**3 * (10.0 + s * (-15.0 + 6.0 * s))


@dataclass(frozen=True)
class Course:
    """Lanes in order along the road, with free transitions between them.

    Attributes
    ----------
    name : str
        Course name (e.g. ``"iso3888-1"``).
    lanes : tuple of Lane
        Lanes in increasing x, not overlapping.
    """

    name: str
    lanes: tuple[Lane, ...]

    def __post_init__(self) -> None:
        if not self.lanes:
            raise ManoeuvreError("a course needs at least one lane", self.name)
        for prev, nxt in zip(self.lanes[:-1], self.lanes[1:], strict=True):
            if nxt.x_start_m < prev.x_end_m:
                raise ManoeuvreError(
                    f"lane {nxt.name!r} starts before {prev.name!r} ends",
                    self.name,
                    "list lanes in order along the road",
                )

    @property
    def length_m(self) -> float:
        """Distance from the first lane's entrance to the last lane's exit, m."""
        return self.lanes[-1].x_end_m - self.lanes[0].x_start_m

    def outside_sides(self) -> tuple[int, ...]:
        """Per lane, the side away from the neighbouring lanes: +1 left, −1 right, 0 none.

        A driver who keeps to that side of a lane keeps margin for the corner
        cutting of the next lane change (a racing line).
        """
        centres = [lane.centre_m for lane in self.lanes]
        sides = []
        for i, c in enumerate(centres):
            pull = sum(centres[j] - c for j in (i - 1, i + 1) if 0 <= j < len(centres))
            sides.append(int(-np.sign(pull)))
        return tuple(sides)

    def slack_m(self, vehicle_width_m: float) -> tuple[float, ...]:
        """Per lane, the free room on each side of a centred vehicle, m."""
        return tuple(max(0.0, 0.5 * (lane.width_m - vehicle_width_m)) for lane in self.lanes)

    def reference_path(
        self,
        x_m: np.ndarray,
        aim_offsets_m: np.ndarray | None = None,
        transition_stretch_m: float = 0.0,
    ) -> np.ndarray:
        """A smooth target path through the lanes, m.

        In each lane the path holds ``centre + aim_offset``; between lanes it
        blends with a quintic (minimum-jerk) curve.  ``transition_stretch_m``
        starts each blend that far before the end of the previous lane and ends
        it that far after the entrance of the next one, the way drivers use the
        lanes' length to soften the lane change.  Before the first and after
        the last lane the path holds the first and last values.

        Parameters
        ----------
        x_m : array_like
            Positions along the road, m.
        aim_offsets_m : array_like, optional
            Lateral aim per lane, m (default: the centrelines).
        transition_stretch_m : float
            Extension of each blend into the adjacent lanes, m (≥ 0).

        Returns
        -------
        ndarray
            Lateral target position, m.
        """
        x = np.asarray(x_m, dtype=float)
        aims = (
            np.zeros(len(self.lanes))
            if aim_offsets_m is None
            else np.asarray(aim_offsets_m, dtype=float)
        )
        if aims.shape != (len(self.lanes),):
            raise ManoeuvreError(
                f"need one aim offset per lane ({len(self.lanes)}), got {aims.shape}", self.name
            )
        targets = np.array([lane.centre_m for lane in self.lanes]) + aims
        y = np.full_like(x, targets[0])
        for i in range(1, len(self.lanes)):
            prev, nxt = self.lanes[i - 1], self.lanes[i]
            if targets[i] == targets[i - 1]:
                continue
            stretch = min(
                transition_stretch_m,
                0.5 * (prev.x_end_m - prev.x_start_m),
                0.5 * (nxt.x_end_m - nxt.x_start_m),
            )
            x0, x1 = prev.x_end_m - stretch, nxt.x_start_m + stretch
            blend = _min_jerk((x - x0) / (x1 - x0)) if x1 > x0 else (x >= x0).astype(float)
            y = y + (targets[i] - targets[i - 1]) * blend
        return y

    def clearance_m(self, x_m: np.ndarray, y_m: np.ndarray, vehicle_width_m: float) -> float:
        """Smallest margin between the vehicle body and the lane boundaries, m.

        Negative when the vehicle (modelled as a width ``vehicle_width_m``
        centred on y, heading neglected) touches a boundary inside a lane.

        Parameters
        ----------
        x_m, y_m : array_like
            Path of the vehicle's centre, m.
        vehicle_width_m : float
            Body width, m.
        """
        x = np.asarray(x_m, dtype=float)
        y = np.asarray(y_m, dtype=float)
        margin = np.inf
        half = 0.5 * vehicle_width_m
        for lane in self.lanes:
            inside = (x >= lane.x_start_m) & (x <= lane.x_end_m)
            if np.any(inside):
                yy = y[inside]
                margin = min(
                    margin,
                    float(np.min(lane.left_m - (yy + half))),
                    float(np.min((yy - half) - lane.right_m)),
                )
        return margin


#: largest lateral offset of the ISO course's section 3, m (a 30 m section cannot hold more)
MAX_ISO_OFFSET_M = 10.0


def iso3888_1_course(vehicle_width_m: float, offset_m: float = 3.5) -> Course:
    """The ISO 3888-1 double lane change for a vehicle width.

    Parameters
    ----------
    vehicle_width_m : float
        Vehicle width w, m (1.694 m for the thesis Accord).
    offset_m : float
        Lateral offset of section 3 between the right-hand boundaries of lanes
        1 and 3, m (3.5 m in the standard; at most :data:`MAX_ISO_OFFSET_M` either
        way, negative to the right).

    Returns
    -------
    Course
        Three lanes: section 1, section 3 and sections 5–6 (which share centre
        and width, so they form one 30 m lane).
    """
    w = float(vehicle_width_m)
    if not 0.5 <= w <= 3.0:
        raise ManoeuvreError(
            f"vehicle width must be between 0.5 and 3 m, got {w!r}",
            "iso3888-1",
            "set width_m in the vehicle file",
        )
    try:
        offset_m = float(offset_m)
    except (TypeError, ValueError):
        offset_m = float("nan")
    if not abs(offset_m) <= MAX_ISO_OFFSET_M:
        raise ManoeuvreError(
            f"offset_m must be within ±{MAX_ISO_OFFSET_M:g} m, got {offset_m:g}",
            "iso3888-1",
            "the standard's offset is 3.5 m",
        )
    w1, w3, w5 = 1.1 * w + 0.25, 1.2 * w + 0.25, 1.3 * w + 0.25
    s1, s2, s3, s4, s5, s6 = ISO3888_SECTION_LENGTHS_M
    x = [float(v) for v in np.cumsum([0.0, s1, s2, s3, s4, s5, s6])]
    right1 = -0.5 * w1
    lanes = (
        Lane("section 1", x[0], x[1], 0.0, w1),
        Lane("section 3", x[2], x[3], right1 + offset_m + 0.5 * w3, w3),
        Lane("sections 5-6", x[4], x[6], right1 + 0.5 * w5, w5),
    )
    return Course("iso3888-1", lanes)


def highway_lane_change_course(
    lane_width_m: float = US_LANE_WIDTH_M,
    entry_m: float = 30.0,
    transition_m: float = 55.0,
    hold_m: float = 30.0,
    exit_m: float = 60.0,
) -> Course:
    """A double lane change on a highway: into the left lane and back.

    Parameters
    ----------
    lane_width_m : float
        Width of each lane and the lateral shift, m.
    entry_m : float
        Length of the initial lane section, m.
    transition_m : float
        Length of each lane change, m.
    hold_m : float
        Distance driven in the left lane, m.
    exit_m : float
        Length of the final lane section, m.
    """
    for key, val in (
        ("lane_width_m", lane_width_m),
        ("entry_m", entry_m),
        ("transition_m", transition_m),
        ("hold_m", hold_m),
        ("exit_m", exit_m),
    ):
        if not (np.isfinite(val) and val > 0):
            raise ManoeuvreError(f"{key} must be > 0, got {val!r}", "highway-lane-change")
    x1 = entry_m
    x2 = x1 + transition_m
    x3 = x2 + hold_m
    x4 = x3 + transition_m
    lanes = (
        Lane("right lane (entry)", 0.0, x1, 0.0, lane_width_m),
        Lane("left lane", x2, x3, lane_width_m, lane_width_m),
        Lane("right lane (exit)", x4, x4 + exit_m, 0.0, lane_width_m),
    )
    return Course("highway-lane-change", lanes)
