"""The safety layer between the network's predictions and the actuators.

A delayed or wrong command to a load-bearing prosthesis can injure, so every command passes
:class:`SafetyLayer`:

* **input checks** (per frame, :meth:`SafetyLayer.check_input`): a frame with NaN/inf in the model's
  input joints, or an angle beyond ``max_abs_angle_deg``, is *bad*: it is not fed to the network,
  and the layer faults (:data:`FAULT_BAD_INPUT`).
* **watchdog** (per control tick, :meth:`SafetyLayer.command`): no good frame for longer than
  ``input_timeout_s`` -> :data:`FAULT_STALE_INPUT`; a non-finite prediction -> :data:`FAULT_BAD_PREDICTION`.
  While faulted, the layer *holds* the last safe command (or moves, rate-limited, to the configured
  safe posture) and ignores new predictions; it recovers when ``recovery_frames`` consecutive good
  frames have arrived (the LSTM window refills with good data first).
* **limits** (always): the command is clamped to the joint's range of motion, and its change per tick
  to ``max_rate_deg_s`` x the control period.

Faults are bit flags (several can be raised at once); :attr:`SafetyLayer.fault_counts_` counts the
ticks that entered each fault.

Examples
--------
>>> import numpy as np
>>> s = SafetyLayer(lower_deg=np.array([0.0]), upper_deg=np.array([120.0]), max_rate_deg_s=600.0,
...                 input_timeout_s=0.1, control_period_s=0.005, initial_deg=np.array([10.0]))
>>> s.command(np.array([200.0]), now_s=0.0, last_good_input_s=0.0).tolist()   # rate limit: 3 deg per tick
[13.0]
>>> s.command(np.array([200.0]), now_s=0.5, last_good_input_s=0.0).tolist(), s.fault   # stale: hold
([13.0], 2)
"""

from __future__ import annotations

import numpy as np

#: No fault.
FAULT_NONE: int = 0
#: A frame with NaN or implausible angles arrived.
FAULT_BAD_INPUT: int = 1
#: No good frame within the input timeout.
FAULT_STALE_INPUT: int = 2
#: The network produced a non-finite value.
FAULT_BAD_PREDICTION: int = 4
#: Fault names by bit.
FAULT_NAMES: dict[int, str] = {
    FAULT_BAD_INPUT: "bad_input",
    FAULT_STALE_INPUT: "stale_input",
    FAULT_BAD_PREDICTION: "bad_prediction",
}


def fault_names(fault: int) -> list[str]:
    """Names of the bits set in ``fault``.

    Examples
    --------
    >>> fault_names(3)
    ['bad_input', 'stale_input']
    """
    return [name for bit, name in FAULT_NAMES.items() if fault & bit]


class SafetyLayer:
    """Clamp, rate-limit and watchdog the commands of the controlled joints.

    Parameters
    ----------
    lower_deg, upper_deg
        Range of motion per joint (degrees).
    max_rate_deg_s
        Largest command change per second.
    input_timeout_s
        Watchdog timeout: longer without a good frame is a fault.
    control_period_s
        Period of :meth:`command` calls (for the rate limit).
    initial_deg
        Command before the first prediction (the actuator's position at start).
    safe_posture_deg
        Where to go while faulted (rate-limited); ``None``: hold the last safe command.
    max_abs_angle_deg
        Input angles beyond +-this are implausible.
    recovery_frames
        Consecutive good frames needed to leave a fault.
    """

    def __init__(
        self,
        *,
        lower_deg: np.ndarray,
        upper_deg: np.ndarray,
        max_rate_deg_s: float,
        input_timeout_s: float,
        control_period_s: float,
        initial_deg: np.ndarray,
        safe_posture_deg: np.ndarray | None = None,
        max_abs_angle_deg: float = 180.0,
        recovery_frames: int = 1,
    ) -> None:
        self.lower_deg = np.asarray(lower_deg, dtype=np.float64)
        self.upper_deg = np.asarray(upper_deg, dtype=np.float64)
        if self.lower_deg.shape != self.upper_deg.shape or np.any(self.lower_deg >= self.upper_deg):
            raise ValueError("lower_deg must be below upper_deg, joint by joint")
        if not (max_rate_deg_s > 0 and input_timeout_s > 0 and control_period_s > 0):
            raise ValueError("max_rate_deg_s, input_timeout_s and control_period_s must be positive")
        self.max_step_deg = float(max_rate_deg_s) * float(control_period_s)
        self.input_timeout_s = float(input_timeout_s)
        self.max_abs_angle_deg = float(max_abs_angle_deg)
        self.recovery_frames = int(recovery_frames)
        self.safe_posture_deg = (
            None
            if safe_posture_deg is None
            else np.clip(np.asarray(safe_posture_deg, dtype=np.float64), self.lower_deg, self.upper_deg)
        )
        self.command_deg = np.clip(np.asarray(initial_deg, dtype=np.float64), self.lower_deg, self.upper_deg).copy()
        self._held = self.command_deg.copy()
        self._target = self.command_deg.copy()
        self.fault = FAULT_NONE
        self._good_streak = 0
        self._first_call_s: float | None = None
        self.fault_counts_: dict[str, int] = {name: 0 for name in FAULT_NAMES.values()}

    def _raise(self, bit: int) -> None:
        if not self.fault & bit:
            self.fault_counts_[FAULT_NAMES[bit]] += 1
        if self.fault == FAULT_NONE:
            self._held = self.command_deg.copy()
        self.fault |= bit
        self._good_streak = 0

    def check_input(self, frame_deg: np.ndarray) -> bool:
        """``True`` if a frame's input angles are finite and plausible; otherwise fault and return ``False``."""
        ok = bool(np.isfinite(frame_deg).all()) and float(np.abs(frame_deg).max(initial=0.0)) <= self.max_abs_angle_deg
        if not ok:
            self._raise(FAULT_BAD_INPUT)
            return False
        self._good_streak += 1
        if self.fault & FAULT_BAD_INPUT and self._good_streak >= self.recovery_frames:
            self.fault &= ~FAULT_BAD_INPUT
        return True

    def command(
        self, prediction_deg: np.ndarray | None, *, now_s: float, last_good_input_s: float | None
    ) -> np.ndarray:
        """The next safe command (degrees) from the latest prediction, at time ``now_s``.

        Parameters
        ----------
        prediction_deg
            The newest de-normalised prediction, or ``None`` before the first one.
        now_s
            Current time (same clock as ``last_good_input_s``).
        last_good_input_s
            Arrival time of the newest good frame (``None``: none yet, counted from the first call).
        """
        if self._first_call_s is None:
            self._first_call_s = now_s
        since = self._first_call_s if last_good_input_s is None else last_good_input_s
        if now_s - since > self.input_timeout_s:
            self._raise(FAULT_STALE_INPUT)
        elif self.fault & FAULT_STALE_INPUT and self._good_streak >= self.recovery_frames:
            self.fault &= ~FAULT_STALE_INPUT
        if prediction_deg is not None and not np.isfinite(prediction_deg).all():
            self._raise(FAULT_BAD_PREDICTION)
        elif (
            self.fault & FAULT_BAD_PREDICTION
            and prediction_deg is not None
            and self._good_streak >= self.recovery_frames
        ):
            self.fault &= ~FAULT_BAD_PREDICTION
        if self.fault:
            goal = self._held if self.safe_posture_deg is None else self.safe_posture_deg
        elif prediction_deg is not None:
            goal = prediction_deg
        else:
            goal = self.command_deg
        np.clip(goal, self.lower_deg, self.upper_deg, out=self._target)
        step = np.clip(self._target - self.command_deg, -self.max_step_deg, self.max_step_deg)
        self.command_deg = np.clip(self.command_deg + step, self.lower_deg, self.upper_deg)
        return self.command_deg
