"""Multi-person tracking: constant-velocity Kalman filters, gated Hungarian association."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from peoplepose.assignment import match

F64 = npt.NDArray[np.float64]

H = np.hstack([np.eye(3), np.zeros((3, 3))])
ACCEL_SIGMA = 2.0
"""Standard deviation of a person's acceleration (m/s^2): the constant-velocity model's noise."""
MEASURE_SIGMA_M = 0.08
"""The least standard deviation a measured position is given (m)."""
MAX_SPEED = 3.0
"""The fastest a track may move (m/s; walking is about 1.4)."""


@dataclass(frozen=True)
class TrackerConfig:
    """How tracks start and end: the gate, hits and timeout of the detector's parameters (e.g.
    fusion's ``track_gate_m``, ``confirm_hits``, ``timeout_s``)."""

    gate_m: float
    confirm_hits: int
    timeout_s: float


@dataclass
class Track:
    """One person followed over frames: Kalman state (x, y, z, vx, vy, vz) and covariance."""

    track_id: int
    state: F64
    cov: F64
    hits: int = 1
    misses: int = 0
    unseen_s: float = 0.0
    confirmed: bool = False
    score: float = 0.0

    @property
    def position(self) -> F64:
        """The estimated position, metres."""
        return self.state[:3]

    def predict(self, dt: float) -> None:
        """Advance the state by ``dt`` seconds at constant velocity."""
        f = np.eye(6)
        f[:3, 3:] = dt * np.eye(3)
        g = np.vstack([0.5 * dt**2 * np.eye(3), dt * np.eye(3)])
        self.state = f @ self.state
        self.cov = f @ self.cov @ f.T + ACCEL_SIGMA**2 * (g @ g.T)

    def correct(self, z: F64, sigma_m: float) -> None:
        """Fuse a measured position with standard deviation ``sigma_m``; cap the speed."""
        s = H @ self.cov @ H.T + sigma_m**2 * np.eye(3)
        gain = self.cov @ H.T @ np.linalg.inv(s)
        self.state = self.state + gain @ (z - H @ self.state)
        self.cov = (np.eye(6) - gain @ H) @ self.cov
        speed = float(np.linalg.norm(self.state[3:]))
        if speed > MAX_SPEED:
            self.state[3:] *= MAX_SPEED / speed


@dataclass
class Tracker:
    """Tracks of one recording; ``step`` takes one frame's measured positions."""

    config: TrackerConfig
    tracks: list[Track] = field(default_factory=list)
    next_id: int = 1

    def reset(self) -> None:
        """Forget every track (a new recording starts); ids restart at 1."""
        self.tracks.clear()
        self.next_id = 1

    def predict(self, dt: float) -> None:
        """Advance every track by ``dt`` seconds."""
        for track in self.tracks:
            track.predict(dt)
            track.unseen_s += dt

    def associate(self, positions: F64) -> dict[int, int]:
        """Measurement row -> index in ``tracks``, gated Hungarian on predicted positions."""
        if not self.tracks or len(positions) == 0:
            return {}
        predicted = np.array([t.position for t in self.tracks])
        result = match(predicted, positions, self.config.gate_m)
        return {int(m): int(t) for t, m in result.pairs}

    def update(self, positions: F64, sigmas: F64, assigned: dict[int, int]) -> list[Track]:
        """Correct assigned tracks, start tracks for the rest; the track of each measurement."""
        c = self.config
        out: list[Track] = []
        for row, z in enumerate(positions):
            index = assigned.get(row)
            if index is None:
                track = self._start(z, float(sigmas[row]))
            else:
                track = self.tracks[index]
                track.correct(z, max(float(sigmas[row]), MEASURE_SIGMA_M))
                track.hits += 1
                track.misses = 0
                track.unseen_s = 0.0
                track.confirmed |= track.hits >= c.confirm_hits
            out.append(track)
        return out

    def miss(self, track: Track, alive: bool) -> None:
        """Count a frame in which ``track`` was not measured; ``alive`` False ends it."""
        track.misses += 1
        if not alive:
            track.unseen_s = np.inf

    def prune(self) -> None:
        """Drop tentative tracks that missed a frame and tracks unseen longer than the timeout."""
        self.tracks = [
            t
            for t in self.tracks
            if (t.confirmed or t.misses == 0) and t.unseen_s <= self.config.timeout_s
        ]

    def _start(self, z: F64, sigma_m: float) -> Track:
        c = self.config
        var_p = max(sigma_m, MEASURE_SIGMA_M) ** 2
        cov = np.diag([var_p] * 3 + [1.0] * 3)
        track = Track(self.next_id, np.r_[z, np.zeros(3)], cov)
        track.confirmed = c.confirm_hits <= 1
        self.next_id += 1
        self.tracks.append(track)
        return track
