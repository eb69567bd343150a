"""The gesture grader live: frame by frame, with state kept across frames.

Zheng et al. 2014 (§II.C) grade "5 sliding time windows (updated at every frame) ranging
from 1s to 5s", in real time at the Kinect's 30 fps.  Re-grading every window at every
frame (`grader.grade_one(..., latest=True)`) costs a few milliseconds per gesture; this
grader instead keeps, per hand, what each trajectory constraint needs to answer for any
window that ends now:

- a relation held for k frames (`(rel)_kf`): the length of the run ending now, and the last
  frame where a run reached k; the TC holds in a window starting at `a` iff that frame is
  at least a + k - 1;
- with an upward movement (`& Upward Movement > T`): for each frame j where a run reached
  k, the latest frame i <= j the wrist was more than T lower; the running maximum of
  min(i, j - k + 1) is the latest window start for which the TC holds;
- the wave's sideways sweeps (eq. (2)'s D, reading R5-R6 of docs/imitation_grader.md): for
  each frame inside the wave's PC region, the latest frame of the same stay from which the
  wrist moved more than T_x-dis to the right / to the left, and the latest start of a sweep
  followed by the sweep back; running maxima again;
- the PC: the last frame it held; raise's x extent: from the last 5 s of wrist positions.

A window's score then takes a few comparisons per TC.  The numbers are the batch grader's:
the same relations (`grader.SPECS`), the same Holt filter steps, the same float
operations; `tests/unit/bt_runtime/test_imitation_live.py` checks that the two agree on
random recordings, score, window and every reported field.  The frame period that sizes
the windows is fixed (default 1 / fps: a live grader cannot wait for a recording's median);
the batch grader takes the same `period` to agree.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from bt_runtime.mocks.imitation.grader import (
    GESTURES,
    HELD,
    NOT_RECOGNIZED,
    PRIORITY,
    SPECS,
    SWEEP_BOTH,
    SWEEP_ONE,
    SWEEP_PAIR,
    TC,
    TWO_HANDS,
    UP,
    X_RANGE,
    Grade,
    GradeError,
    Relation,
    Thresholds,
    _wave_pc,
    no_frames,
    recognize,
    window_grade,
    window_lengths,
)
from bt_runtime.mocks.imitation.holt import Holt, HoltParameters
from bt_runtime.mocks.imitation.skeleton import SIDES, Arm, Array, Frames, arm

NEVER = -(1 << 62)  # "no such frame": below every window start


class _Ring:
    """The last values of a stream by absolute frame index, in one numpy array."""

    def __init__(self, keep: int, shape: tuple[int, ...] = (),
                 dtype: type[np.generic] = np.float64) -> None:
        self.keep = keep
        self.data: npt.NDArray[np.generic] = np.empty((2 * keep, *shape), dtype=dtype)
        self.start = 0  # absolute index of data[0]
        self.size = 0

    def append(self, value: float | Array) -> None:
        if self.size == len(self.data):
            self.data[:self.keep] = self.data[self.size - self.keep:self.size]
            self.start += self.size - self.keep
            self.size = self.keep
        self.data[self.size] = value
        self.size += 1

    def since(self, a: int) -> npt.NDArray[np.generic]:
        """The values from absolute index `a` (kept) to the last."""
        return self.data[a - self.start:self.size]


@dataclass
class _Up:
    """(rel)_kf & Upward Movement > rise, for one hand."""

    rel: Relation
    frames: int
    rise: float
    latest_start: int = NEVER  # windows starting at or before it hold the TC


@dataclass
class _HandState:
    """One hand's state: runs of relations, PCs, wave sweeps, wrist positions."""

    runs: dict[Relation, int]
    full: dict[tuple[Relation, int], int]  # last frame a run of rel reached k
    ups: dict[tuple[Relation, int, float], _Up]
    last_pc: dict[Callable[[Arm, Thresholds], npt.NDArray[np.bool_]], int]
    wx: _Ring
    wy: _Ring
    right: _Ring  # per frame: latest start of a sweep > T_x-dis to the right ending here
    left: _Ring
    stay: int = NEVER  # first frame of the current stay in the wave's PC region
    sweep_right: int = NEVER  # running maxima of those starts
    sweep_left: int = NEVER
    sweep_pair: int = NEVER  # latest start of a sweep and the sweep back


@dataclass(frozen=True, slots=True)
class _Window:
    """One gesture's result for one window ending at the last frame."""

    score: float
    start: int
    length: int


class LiveGrader:
    """Grade a stream of raw Kinect frames as `gestures`, one frame at a time.

    `push(t, joints)` filters the frame (Holt, as `grader.grade` does) and updates every
    gesture; then `scores()` and `recognized()` answer for the windows that end at this
    frame, `latest(g)` is the full grade of that best window (as `grade_one(frames,
    latest=True)`), and `best(g)` the grade of the whole stream so far (as `grade(frames,
    g)`; `"auto"` recognizes, as the batch grader does)."""

    def __init__(self, gestures: Sequence[str] = GESTURES, th: Thresholds = Thresholds(),
                 holt: HoltParameters | None = HoltParameters(),
                 period: float | None = None) -> None:
        for g in gestures:
            if g not in SPECS:
                raise GradeError(f"unknown gesture {g!r} (one of {', '.join(GESTURES)})")
        self.gestures = tuple(dict.fromkeys(gestures))
        self.th = th
        self.period = 1.0 / th.fps if period is None else period
        if not self.period > 0:
            raise GradeError(f"the frame period must be positive, not {self.period}")
        self.holt = None if holt is None else Holt(holt)
        self.lengths = window_lengths(1 << 30, self.period, th)  # unclipped
        self.keep = max(self.lengths)
        self.n = 0
        self.last_t = -math.inf
        self.t = _Ring(self.keep)
        self.joints = _Ring(self.keep, (6, 3))
        self.specs = {g: SPECS[g] for g in self.gestures}
        self.sweeps = any(tc.kind in (SWEEP_ONE, SWEEP_BOTH, SWEEP_PAIR)
                          for _, tcs in self.specs.values() for tc in tcs)
        self.ranges = any(tc.kind == X_RANGE for _, tcs in self.specs.values() for tc in tcs)
        relations = {tc.rel for _, tcs in self.specs.values() for tc in tcs
                     if tc.rel is not None}
        self.relations: tuple[Relation, ...] = tuple(sorted(relations, key=lambda r: r.__name__))
        self.hands = [self._hand_state() for _ in SIDES]
        self._latest: dict[str, _Window] = {}
        self._best: dict[str, tuple[_Window, Frames]] = {}

    def _hand_state(self) -> _HandState:
        full: dict[tuple[Relation, int], int] = {}
        ups: dict[tuple[Relation, int, float], _Up] = {}
        for _, tcs in self.specs.values():
            for tc in tcs:
                if tc.kind == HELD and tc.rel is not None:
                    full[(tc.rel, tc.frames(self.th))] = NEVER
                elif tc.kind == UP and tc.rel is not None:
                    key = (tc.rel, tc.frames(self.th), tc.rise(self.th))
                    ups[key] = _Up(*key)
        return _HandState({r: 0 for r in self.relations}, full, ups,
                          {pc: NEVER for pc, _ in self.specs.values()},
                          _Ring(self.keep), _Ring(self.keep), _Ring(self.keep, (), np.int64),
                          _Ring(self.keep, (), np.int64))

    # ------------------------------------------------------------ frames in

    @property
    def frames(self) -> int:
        """How many frames have been pushed."""
        return self.n

    def extend(self, frames: Frames) -> None:
        """Push every frame of a recording, in order."""
        for i in range(len(frames)):
            self.push(float(frames.t[i]), frames.joints[i])

    def push(self, t: float, joints: Array) -> None:
        """One raw Kinect frame: time (s, increasing) and the (6, 3) arm joints (m)."""
        raw = np.asarray(joints, dtype=np.float64)
        if raw.shape != (6, 3):
            raise GradeError(f"a frame has 6 joints x 3 coordinates, not shape {raw.shape}")
        if not t > self.last_t:
            raise GradeError(f"frame times must increase: {t} after {self.last_t}")
        smoothed = raw if self.holt is None else self.holt.step(t, raw)
        b = self.n
        brk = b > 0 and t - self.last_t > self.th.gap
        self.t.append(t)
        self.joints.append(smoothed)
        self.n, self.last_t = b + 1, t
        frame = smoothed[None]
        arms = (arm(frame, "left"), arm(frame, "right"))
        for h, state in enumerate(self.hands):
            self._update(state, arms[h], arms[1 - h], b, brk)
        self._windows(b)

    def _update(self, s: _HandState, a: Arm, other: Arm, b: int, brk: bool) -> None:
        th = self.th
        s.wx.append(a.Wx[0])
        s.wy.append(a.Wy[0])
        for rel in self.relations:
            if rel(a, other, th)[0]:
                s.runs[rel] = 1 if brk else s.runs[rel] + 1
            else:
                s.runs[rel] = 0
        for (rel, k) in s.full:
            if s.runs[rel] >= k:
                s.full[(rel, k)] = b
        for pc in s.last_pc:
            if pc(a, th)[0]:
                s.last_pc[pc] = b
        first = max(0, b - self.keep + 1)
        for up in s.ups.values():
            if s.runs[up.rel] >= up.frames:
                wy = s.wy.since(first)
                lower = np.flatnonzero(wy[-1] - wy > up.rise)
                if lower.size:
                    up.latest_start = max(up.latest_start,
                                          min(first + int(lower[-1]), b - up.frames + 1))
        if self.sweeps:
            self._sweep(s, a, b)

    def _sweep(self, s: _HandState, a: Arm, b: int) -> None:
        """The wave's sweeps at frame b (see the module docstring)."""
        if not _wave_pc(a, self.th)[0]:
            s.stay = NEVER
            s.right.append(NEVER)
            s.left.append(NEVER)
            return
        if s.stay == NEVER:
            s.stay = b
        first = max(s.stay, b - self.keep + 1)
        x = s.wx.since(first).astype(np.float64)
        x_b, limit = x[-1], self.th.x_dis
        rightward = np.flatnonzero(x_b - x > limit)  # from x_i up to x_b
        leftward = np.flatnonzero(x - x_b > limit)
        r = first + int(rightward[-1]) if rightward.size else NEVER
        l = first + int(leftward[-1]) if leftward.size else NEVER
        s.right.append(r)
        s.left.append(l)
        s.sweep_right, s.sweep_left = max(s.sweep_right, r), max(s.sweep_left, l)
        rights = s.right.since(first).astype(np.int64)
        lefts = s.left.since(first).astype(np.int64)
        peak = rights[(x - x_b) > limit]  # a sweep right to x_j, then back down to x_b
        trough = lefts[(x_b - x) > limit]
        for starts in (peak, trough):
            if starts.size:
                s.sweep_pair = max(s.sweep_pair, int(starts.max()))

    # ------------------------------------------------------------ windows

    def _held(self, s: _HandState, tc: TC, a: int, length: int,
              extent: dict[int, float]) -> bool:
        th = self.th
        if tc.kind == HELD:
            assert tc.rel is not None
            k = tc.frames(th)
            return s.full[(tc.rel, k)] >= a + k - 1
        if tc.kind == UP:
            assert tc.rel is not None
            return s.ups[(tc.rel, tc.frames(th), tc.rise(th))].latest_start >= a
        if tc.kind == SWEEP_ONE:
            return max(s.sweep_right, s.sweep_left) >= a
        if tc.kind == SWEEP_BOTH:
            return s.sweep_right >= a and s.sweep_left >= a
        if tc.kind == SWEEP_PAIR:
            return s.sweep_pair >= a
        return extent[length] < th.x_dis and length >= th.hold  # X_RANGE

    def _extents(self, s: _HandState, b: int) -> dict[int, float]:
        """The wrist's x extent over the windows of each length ending at b."""
        if not self.ranges:
            return {}
        x = s.wx.since(max(0, b - self.keep + 1)).astype(np.float64)[::-1]
        high, low = np.maximum.accumulate(x), np.minimum.accumulate(x)
        return {min(b + 1, n): float(high[min(b + 1, n) - 1] - low[min(b + 1, n) - 1])
                for n in self.lengths}

    def _score(self, gesture: str, a: int, length: int,
               extents: list[dict[int, float]]) -> float:
        pc, tcs = self.specs[gesture]
        first_n = []
        for h, s in enumerate(self.hands):
            n = 0
            if s.last_pc[pc] >= a:
                for tc in tcs:
                    if not self._held(s, tc, a, length, extents[h]):
                        break
                    n += 1
            first_n.append(n)
        k = len(tcs)
        if gesture in TWO_HANDS:
            return (first_n[0] + first_n[1]) * 10.0 / (2 * k)
        return max(first_n) * 10.0 / k

    def _windows(self, b: int) -> None:
        """Score the windows that end at frame b: the latest per gesture, and a new best."""
        extents = [self._extents(s, b) for s in self.hands]
        lengths = sorted({min(b + 1, n) for n in self.lengths})
        for g in self.gestures:
            latest: _Window | None = None
            full: _Window | None = None
            for length in lengths:  # shortest first: ties go to the shorter window
                a = b - length + 1
                score = self._score(g, a, length, extents)
                w = _Window(score, a, length)
                if latest is None or score > latest.score + 1e-12:
                    latest = w
                if length in self.lengths and (full is None or score > full.score + 1e-12):
                    full = w
            assert latest is not None
            self._latest[g] = latest
            best = self._best.get(g)
            if full is not None and (best is None or full.score > best[0].score + 1e-12):
                self._best[g] = (full, self._frames(full))

    def _frames(self, w: _Window) -> Frames:
        """A copy of a window's smoothed frames (the ring buffer moves on)."""
        end = w.start + w.length
        t = self.t.since(w.start)[:w.length].astype(np.float64).copy()
        joints = self.joints.since(w.start)[:w.length].astype(np.float64).copy()
        assert len(t) == w.length and end <= self.n
        return Frames(t, joints)

    # ------------------------------------------------------------ answers

    def scores(self) -> dict[str, float]:
        """Each gesture's score in its best window ending at the last frame."""
        return {g: self._latest[g].score if self.n else 0.0 for g in self.gestures}

    def recognized(self) -> str:
        """`auto` over the windows ending at the last frame: the gesture graded 10 (by
        `grader.PRIORITY` when several are), else "not recognized"."""
        scores = self.scores()
        return next((g for g in PRIORITY if scores.get(g, 0.0) >= 10.0 - 1e-9),
                    NOT_RECOGNIZED)

    def latest(self, gesture: str) -> Grade:
        """The full grade of the best window ending at the last frame (or `auto`)."""
        if gesture == "auto":
            return recognize({g: self.latest(g) for g in self._all()})
        self._known(gesture)
        if not self.n:
            return no_frames(gesture)
        return window_grade(self._frames(self._latest[gesture]), gesture, self.th,
                            self.period)

    def best(self, gesture: str) -> Grade:
        """The grade of everything pushed so far, as the batch grader gives it (or `auto`)."""
        if gesture == "auto":
            return recognize({g: self.best(g) for g in self._all()})
        self._known(gesture)
        if not self.n:
            return no_frames(gesture)
        found = self._best.get(gesture)
        if self.n < self.keep:  # the batch grader's longest windows are the whole stream
            whole = self._latest_whole(gesture)
            if found is None or whole.score > found[0].score + 1e-12:
                found = (whole, self._frames(whole))
        assert found is not None
        return window_grade(found[1], gesture, self.th, self.period)

    def _latest_whole(self, gesture: str) -> _Window:
        b = self.n - 1
        extents = [self._extents(s, b) for s in self.hands]
        return _Window(self._score(gesture, 0, self.n, extents), 0, self.n)

    def _all(self) -> Iterable[str]:
        if set(self.gestures) != set(GESTURES):
            raise GradeError("auto needs a live grader of all four gestures")
        return GESTURES

    def _known(self, gesture: str) -> None:
        if gesture not in self.specs:
            raise GradeError(f"this live grader grades {', '.join(self.gestures)}, not "
                             f"{gesture!r}")
